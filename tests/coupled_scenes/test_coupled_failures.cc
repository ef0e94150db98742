// Failures of a coupled run through `fsi run` with the real solvers: either process killed
// mid-run makes the other exit non-zero with a message naming its peer, fsi exits non-zero, and
// what the survivor wrote stays readable; a structure overlapping the water, or placed where the
// tank cannot hold it, is refused with exit status 2 and the cause as fsi's last line.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>

#include "scene_support.hpp"

using namespace fsi::scene_test;

namespace {

// Starts the flap scene for a long run, waits until both solvers exchange, kills one of them.
struct KilledRun {
  Process fsi;
  std::string dir, log;
  double stopped_after = 0;  // s from the kill to fsi's exit
};

KilledRun kill_mid_run(const std::string& name, const std::string& victim) {
  KilledRun k;
  k.dir = scene_dir(name);
  k.fsi = fsi_run(source("cases/flap/flap.toml"), k.dir,
                  {"coarsen=2", "end_time=100", "coupling.peer_timeout=3"});
  // Running: the structure has written a few exchanges (50 rows after the header).
  const double t0 = now_s();
  while (now_s() - t0 < 60 && lines(k.dir + "/structure/timeseries.csv").size() < 51) sleep_s(0.05);
  EXPECT_GE(lines(k.dir + "/structure/timeseries.csv").size(), 51u) << slurp(k.fsi.log);
  const pid_t pid = child_named(k.fsi.pid, victim);
  EXPECT_GT(pid, 0) << "no child " << victim;
  if (pid > 0) kill(pid, SIGKILL);
  const double t_kill = now_s();
  wait(k.fsi, 30);
  k.stopped_after = k.fsi.exited_at - t_kill;
  k.log = slurp(k.fsi.log);
  return k;
}

// The last line of a log.
std::string last_line(const std::string& log) {
  const auto end = log.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const auto start = log.rfind('\n', end);
  return log.substr(start == std::string::npos ? 0 : start + 1, end + 1 - (start + 1));
}

// cases/floating_block with the block's centre moved; returns the case file's path.
std::string moved_block(const std::string& name, const std::string& center) {
  std::string text = slurp(source("cases/floating_block/floating_block.toml"));
  const std::string from = "center = [0.5, 0.05, 0.24]";
  EXPECT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "center = " + center);
  const std::string path = scene_dir(name + "_case") + ".toml";
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(CoupledFailures, KillingTheFluidStopsTheStructure) {
  const KilledRun k = kill_mid_run("kill_fluid", "fluid_mps");
  EXPECT_EQ(k.fsi.code, 1) << k.log;
  EXPECT_LT(k.stopped_after, 5.0) << k.log;  // ZeroMQ reports the closed connection at once
  EXPECT_TRUE(contains(k.log, "[structure] structure_rigid: error: ")) << k.log;
  EXPECT_TRUE(contains(k.log.substr(k.log.find("[structure] structure_rigid: error: ")), "fluid"))
      << k.log;
  EXPECT_TRUE(contains(k.log, "fsi: error: fluid (")) << k.log;
  // The structure's output up to the failure is readable.
  EXPECT_GE(csv(k.dir + "/structure/timeseries.csv").size(), 50u);
}

TEST(CoupledFailures, KillingTheStructureStopsTheFluidAndKeepsItsOutput) {
  const KilledRun k = kill_mid_run("kill_structure", "structure_rigid");
  EXPECT_EQ(k.fsi.code, 1) << k.log;
  EXPECT_LT(k.stopped_after, 5.0) << k.log;
  EXPECT_TRUE(contains(k.log, "[fluid] fluid_mps: error: ")) << k.log;
  EXPECT_TRUE(contains(k.log.substr(k.log.find("[fluid] fluid_mps: error: ")), "structure"))
      << k.log;
  // The fluid wrote its summary (saying why it stopped), its last frame and its time series.
  const std::string s = slurp(k.dir + "/fluid/summary.json");
  EXPECT_TRUE(contains(s, "\"status\": \"failed: ")) << s;
  EXPECT_TRUE(std::filesystem::exists(k.dir + "/fluid/particles.xdmf"));
  EXPECT_GE(csv(k.dir + "/fluid/timeseries.csv").size(), 2u);
}

TEST(CoupledFailures, AStructureInsideTheWaterIsRefused) {
  // The floating block moved 0.04 m down: its lowest cells overlap the water below it.
  std::string text = slurp(source("cases/floating_block/floating_block.toml"));
  const std::string from = "center = [0.5, 0.05, 0.24]";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "center = [0.5, 0.05, 0.20]");
  const std::string dir = scene_dir("overlap");
  const std::string path = dir + ".toml";
  std::ofstream(path) << text;
  Process p = fsi_run(path, dir, {"coarsen=2"});
  EXPECT_EQ(wait(p, 60), 2) << slurp(p.log);  // bad input: fsi passes on the fluid's status 2
  const std::string log = slurp(p.log);
  EXPECT_TRUE(contains(log, "[fluid] fluid_mps: error: ")) << log;
  EXPECT_TRUE(contains(log, "fluid particle(s) lie inside the structure's interface cells")) << log;
  // The structure learns why from the protocol, not from a timeout.
  EXPECT_TRUE(contains(log, "[structure] structure_rigid: error: the fluid stopped with an error"))
      << log;
  // fsi's own last line repeats the cause; both solvers' summaries say why they stopped.
  EXPECT_TRUE(contains(last_line(log), "fsi: error: fluid (")) << log;
  EXPECT_TRUE(contains(last_line(log), "exited with status 2")) << log;
  EXPECT_TRUE(contains(last_line(log), ": fluid_mps: error: ")) << log;
  EXPECT_TRUE(contains(last_line(log), "lie inside the structure's interface cells")) << log;
  for (const char* side : {"/fluid/summary.json", "/structure/summary.json"}) {
    const std::string summary = slurp(dir + side);
    EXPECT_TRUE(contains(summary, "\"status\": \"failed: ")) << side << ": " << summary;
    EXPECT_TRUE(contains(summary, "lie inside the structure's interface cells")) << summary;
  }
}

TEST(CoupledFailures, WaterOnTheFacesBetweenVoxelsIsFoundInsideTheBody) {
  // The floating block moved by half a particle spacing in x and 0.02 m down (coarsen 2: 20 mm
  // particles and voxels): 45 particles of the water below lie inside it, each exactly on a face
  // shared by two voxels, which a test against each voxel's open interior let through.
  const std::string dir = scene_dir("faces");
  Process p = fsi_run(moved_block("faces", "[0.51, 0.05, 0.22]"), dir, {"coarsen=2"});
  EXPECT_EQ(wait(p, 60), 2) << slurp(p.log);
  const std::string log = slurp(p.log);
  EXPECT_TRUE(contains(last_line(log),
                       "45 fluid particle(s) lie inside the structure's "
                       "interface cells (the first at (0.43, 0.01, 0.15))"))
      << log;
  // Touching is not inside: the block resting on the water (its bottom face on the particles'
  // top faces, its sides against their cubes) starts.
  const std::string ok = scene_dir("touching");
  Process q =
      fsi_run(moved_block("touching", "[0.5, 0.05, 0.24]"), ok, {"coarsen=2", "end_time=0.002"});
  EXPECT_EQ(wait(q, 60), 0) << slurp(q.log);
}

TEST(CoupledFailures, AStructureTheTankCannotHoldIsRefused) {
  // Far away, below the floor, in the side wall: each named by the fluid, which knows the tank
  // and receives the interface at the handshake; fsi exits 2 with that line last.
  const struct {
    const char* name;
    const char* center;
    const char* expect;
  } cases[] = {
      {"far", "[5.0, 5.0, 5.0]",
       "the structure's interface node at (4.9, 4.95, 4.92) lies outside"},
      {"floor", "[0.5, 0.05, -0.2]", "lies outside the water box of the tank fluid.wall[0]"},
      {"wall", "[1.05, 0.05, 0.3]", "lies outside the water box of the tank fluid.wall[0]"},
  };
  for (const auto& c : cases) {
    const std::string dir = scene_dir(std::string("placed_") + c.name);
    Process p = fsi_run(moved_block(std::string("placed_") + c.name, c.center), dir, {"coarsen=2"});
    EXPECT_EQ(wait(p, 60), 2) << c.name << "\n" << slurp(p.log);
    const std::string last = last_line(slurp(p.log));
    EXPECT_TRUE(contains(last, "fluid_mps: error: ")) << c.name << ": " << last;
    EXPECT_TRUE(contains(last, c.expect)) << c.name << ": " << last;
  }
}

TEST(CoupledFailures, BadInputToASolverIsExitStatusTwoWithItsLineLast) {
  // The fluid refuses a value; the structure a value of its own; a misspelled required key.
  const std::string block = source("cases/floating_block/floating_block.toml");
  const struct {
    const char* name;
    std::vector<std::string> sets;
    const char* who;
    const char* expect;
  } cases[] = {
      {"fluid_value", {"fluid.density=-1.0"}, "fluid_mps: error: ", "fluid.density: = -1"},
      // A key only the structure reads (fluid_mps reads structure.density too, for the draft,
      // and then either refusal may come first).
      {"structure_value",
       {"structure.motion=flyng", "coupling.connect_timeout=3"},
       "structure_rigid: error: ",
       "structure.motion = 'flyng'"},
  };
  for (const auto& c : cases) {
    const std::string dir = scene_dir(std::string("input_") + c.name);
    std::vector<std::string> sets = {"coarsen=2"};
    sets.insert(sets.end(), c.sets.begin(), c.sets.end());
    Process p = fsi_run(block, dir, sets);
    EXPECT_EQ(wait(p, 60), 2) << c.name << "\n" << slurp(p.log);
    const std::string last = last_line(slurp(p.log));
    EXPECT_EQ(last.rfind("fsi: error: ", 0), 0u) << c.name << ": " << last;
    EXPECT_TRUE(contains(last, c.who)) << c.name << ": " << last;
    EXPECT_TRUE(contains(last, c.expect)) << c.name << ": " << last;
  }
  std::string text = slurp(block);
  text.replace(text.find("end_time ="), 10, "end_tim =");
  const std::string dir = scene_dir("input_typo");
  std::ofstream(dir + ".toml") << text;
  Process p = fsi_run(dir + ".toml", dir, {"coarsen=2"});
  EXPECT_EQ(wait(p, 60), 2) << slurp(p.log);
  const std::string last = last_line(slurp(p.log));
  EXPECT_TRUE(contains(last, "missing key 'end_time' (found 'end_tim': a typo?)")) << last;
}

TEST(FsiRun, AFluidOnlyRunKeepsTheFluidsSummary) {
  // fsi run on a fluid-only case writes into the fluid's folder: summary.json keeps the fluid's
  // figures and gains fsi's under "fsi".
  const std::string dir = scene_dir("fluid_only");
  Process p =
      fsi_run(source("cases/dam_break/dam_break.toml"), dir, {"coarsen=4", "end_time=0.002"});
  ASSERT_EQ(wait(p, 120), 0) << slurp(p.log);
  const std::string s = slurp(dir + "/summary.json");
  EXPECT_TRUE(contains(s, "\"program\": \"fluid_mps\"")) << s;
  EXPECT_GT(json_number(s, "n_particles"), 0) << s;
  EXPECT_GT(json_number(s, "steps"), 0) << s;
  EXPECT_TRUE(contains(s, "\"status\": \"ok\"")) << s;
  const auto k = s.find("\"fsi\": {");
  ASSERT_NE(k, std::string::npos) << s;
  EXPECT_TRUE(contains(s.substr(k), "\"program\": \"fsi\"")) << s;
  EXPECT_TRUE(contains(s.substr(k), "\"processes\"")) << s;
  // One object: what follows fsi's block is the closing brace.
  EXPECT_EQ(s.substr(s.find_last_not_of("\n"), 1), "}") << s;
  EXPECT_EQ(std::count(s.begin(), s.end(), '{'), std::count(s.begin(), s.end(), '}')) << s;
}
