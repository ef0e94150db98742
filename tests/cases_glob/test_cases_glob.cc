// Every shipped case file runs (issue 33). The files are found by a glob of cases/**/*.toml, not
// listed, so that a case added tomorrow is covered the day it is added. Each file is run by the
// program a user would start for it, as shipped (no coarsening: the shipped resolution is what
// a user gets), for a few time steps:
//   [fluid] and [structure]      fsi run CASE --out DIR      (fluid_mps + structure_fem/_rigid)
//   [fluid] only                 fluid_mps CASE --out DIR
//   [structure] only             structure_fem CASE --out DIR
// and must exit 0 with every summary.json it writes saying "status": "ok" and having stepped.
// Exit 0 means the program read the whole file (every solver refuses unused keys:
// CaseFile::check_all_used) and its scene set up: particles, walls, meshes, the handshake.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "../coupling/spawn.hpp"
#include "fsi/case_file.hpp"

using namespace fsi::test;
namespace fs = std::filesystem;

namespace {

// A few time steps. The fluid's step is 0.03-0.25 ms in the shipped cases (CFL on the sound
// speed), so 2 ms is 8-60 fluid steps (measured: hydrostatic/box_interface 8, the elastic dam
// breaks 60). No shipped case needs a longer run to be valid: the gravity ramps and settle
// times (water entry, floating block, box interfaces) scale gravity and damp velocities while t
// is below them and ask nothing of end_time, and the analyses (water entry, draft, hydrostatic)
// end with status "ok" before their figures exist.
constexpr double kEndTime = 0.002;
// structure_fem alone (the plate and cantilever tests of free vibration): its explicit step is
// 0.09-0.18 ms on the shipped meshes, so 1 ms is 6-11 steps (2 ms would be as cheap, but the
// step is the structure's own and this keeps the count "a few").
constexpr double kStructureEndTime = 0.001;
// The fewest steps (or exchanges) a run must report: "a few", not a start that stopped at once.
constexpr double kMinSteps = 3;
// One run's wait. The slowest runs, dam_break_elastic/single (93,312 particles and the plate) and
// water_entry/fine (180,000 particles), took 22 s and 16 s, mostly setting up; the bound is for
// a loaded 2-core machine and stays below the ctest TIMEOUT (CMakeLists.txt), so that a hang is
// reported here with its log.
constexpr double kRunTimeout = 240;
// Two runs at a time (ctest: PROCESSORS 2). A coupled run is two processes, but its fluid and
// structure take turns (the staggered exchange), so it keeps about one core busy.
constexpr std::size_t kSlots = 2;

struct CaseRun {
  std::string rel;   // relative to cases/, e.g. "water_entry/fine.toml"
  std::string kind;  // "coupled", "fluid" or "structure"
  std::string out;
  std::vector<std::string> argv;
  std::vector<std::string> summaries;  // the summary.json files that must say "ok"
  Process p;
  double t0 = 0;
  int rc = -1;
  double seconds = 0;
};

std::vector<std::string> shipped_cases() {
  std::vector<std::string> out;
  const fs::path root = source("cases");
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".toml")
      out.push_back(fs::relative(e.path(), root).string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string out_for(const std::string& rel) {
  std::string name = rel.substr(0, rel.size() - 5);
  std::replace(name.begin(), name.end(), '/', '_');
  const std::string d = std::string(FSI_BINARY_DIR) + "/test_out/cases_glob/" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// What to run for a case file: decided by its sections, as fsi run decides (fsi.cc).
CaseRun plan(const std::string& rel) {
  CaseRun r;
  r.rel = rel;
  r.out = out_for(rel);
  const std::string path = source("cases/" + rel);
  const auto c = fsi::CaseFile::load(path);
  const bool fluid = c.has("fluid"), structure = c.has("structure");
  if (fluid && structure) {
    r.kind = "coupled";
    r.argv = {bin("fsi"), "run", path, "--out", r.out + "/run"};
    r.summaries = {r.out + "/run/fluid/summary.json", r.out + "/run/structure/summary.json"};
  } else if (fluid) {
    r.kind = "fluid";
    r.argv = {bin("fluid_mps"), path, "--out", r.out + "/run"};
    r.summaries = {r.out + "/run/summary.json"};
  } else if (structure) {
    r.kind = "structure";
    // A structure alone runs only in structure_fem (structure_rigid needs a fluid to couple to).
    r.argv = {bin("structure_fem"), path, "--out", r.out + "/run"};
    r.summaries = {r.out + "/run/summary.json"};
  }
  const double end = r.kind == "structure" ? kStructureEndTime : kEndTime;
  r.argv.insert(r.argv.end(), {"--set", "end_time=" + std::to_string(end)});
  return r;
}

// The value of "key" in a summary.json as text ("" when absent): a string without its quotes,
// a number as written.
std::string json_value(const std::string& text, const std::string& key) {
  std::smatch m;
  const std::regex re("\"" + key + "\"\\s*:\\s*(\"([^\"]*)\"|[-+0-9.eE]+)");
  if (!std::regex_search(text, m, re)) return "";
  return m[2].matched ? m[2].str() : m[1].str();
}

}  // namespace

TEST(ShippedCases, EveryCaseFileRunsAFewSteps) {
  // One thread per process: the runs share two cores two at a time, and the scenes are timed.
  setenv("OMP_NUM_THREADS", "1", 1);
  const auto files = shipped_cases();
  // The glob found the tree's cases (33 when this was written): an empty or truncated list
  // would pass everything below.
  ASSERT_GE(files.size(), 30u);

  std::vector<CaseRun> runs;
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    try {
      runs.push_back(plan(f));
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": the case file does not load: " << e.what();
      continue;
    }
    if (runs.back().kind.empty()) {
      ADD_FAILURE() << f << ": neither [fluid] nor [structure]: nothing runs it";
      runs.pop_back();
    }
  }

  // Two at a time: start the next as soon as a slot frees.
  std::size_t next = 0, running = 0, done = 0;
  std::vector<CaseRun*> active;
  while (done < runs.size()) {
    while (running < kSlots && next < runs.size()) {
      CaseRun& r = runs[next++];
      r.p = start(r.argv, r.out + "/log.txt");
      r.t0 = now_s();
      active.push_back(&r);
      ++running;
    }
    for (auto it = active.begin(); it != active.end();) {
      CaseRun& r = **it;
      int status = 0;
      const pid_t w = waitpid(r.p.pid, &status, WNOHANG);
      const bool over = now_s() - r.t0 > kRunTimeout;
      if (w == r.p.pid || over) {
        if (w == r.p.pid)
          r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        else
          r.rc = wait(r.p, 0);  // SIGKILL; fsi's solvers then get SIGTERM (fsi.cc)
        r.seconds = now_s() - r.t0;
        it = active.erase(it);
        --running, ++done;
      } else {
        ++it;
      }
    }
    sleep_s(0.05);
  }

  for (const auto& r : runs) {
    SCOPED_TRACE(r.rel + " (" + r.kind + ")");
    std::printf("%-40s %-9s %6.1f s  exit %d\n", r.rel.c_str(), r.kind.c_str(), r.seconds, r.rc);
    const std::string log = slurp(r.out + "/log.txt");
    const std::string tail = log.size() > 3000 ? log.substr(log.size() - 3000) : log;
    if (r.rc != 0) {
      ADD_FAILURE() << (r.seconds > kRunTimeout ? "did not finish in "
                                                : "exit " + std::to_string(r.rc) + " after ")
                    << r.seconds << " s: " << tail;
      continue;
    }
    for (const auto& s : r.summaries) {
      const std::string text = slurp(s);
      ASSERT_FALSE(text.empty()) << s << ": no summary.json\n" << tail;
      EXPECT_EQ(json_value(text, "status"), "ok") << s;
      // It stepped: fluid_mps's and structure_fem's "steps", structure_rigid's "exchanges" (it
      // steps once per exchange).
      const std::string steps = json_value(text, "steps"),
                        exchanges = json_value(text, "exchanges");
      const double n = std::max(steps.empty() ? 0.0 : std::atof(steps.c_str()),
                                exchanges.empty() ? 0.0 : std::atof(exchanges.c_str()));
      EXPECT_GE(n, kMinSteps) << s << ": steps " << steps << ", exchanges " << exchanges;
    }
  }
}
