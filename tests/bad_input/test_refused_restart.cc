// Issue 34: a refused --restart changes nothing in the run's folder (docs/running.md). It once
// replaced the finished run's summary.json (36 keys) with fsi's 4-key record of the refusal, and
// its case.resolved.toml with the refused case's. Refused here: through `fsi run --restart`
// (coupled, the fluid alone, on two MPI ranks: another case, another thread count, checkpoints
// on several ranks) and by hand after the handshake (checkpoints of different exchanges).
// Every file the finished run wrote is compared byte for byte; an accepted restart, the
// control, does write them.
#include <unistd.h>

#include <algorithm>
#include <map>

#include "bad_input_support.hpp"

namespace {

using namespace fsi::bad_input;

const std::string kTank = R"(end_time = 0.01
[fluid]
sound_speed = 10.0
artificial_viscosity = 0.05
[[fluid.region]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.06, 0.1]
spacing = 0.02
[[fluid.wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0, 0.0]
max = [0.1, 0.06, 0.2]
[output]
frame_interval = 0.005
checkpoint_interval = 0.005
)";

using Snapshot = std::map<std::string, std::string>;

// The bytes of each file (every one must be there).
Snapshot snapshot(const std::string& dir, const std::vector<std::string>& files) {
  Snapshot s;
  for (const auto& f : files) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/" + f)) << dir + "/" + f;
    s[f] = slurp(dir + "/" + f);
  }
  return s;
}

void expect_unchanged(const Snapshot& before, const std::string& dir, const std::string& what) {
  for (const auto& [f, bytes] : before) EXPECT_EQ(slurp(dir + "/" + f), bytes) << what << ": " << f;
}

// The newest checkpoint file of `program` in `dir`/checkpoints.
std::string newest_checkpoint(const std::string& dir, const std::string& program) {
  std::string newest;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/checkpoints")) {
    const std::string n = e.path().filename().string();
    if (n.rfind(program + "_", 0) == 0 && n.size() > 3 && n.substr(n.size() - 3) == ".h5" &&
        n > newest)
      newest = n;
  }
  return dir + "/checkpoints/" + newest;
}

Process fsi_run(const std::string& case_file, const std::string& out,
                const std::vector<std::string>& extra, const std::string& log) {
  std::vector<std::string> a = {bin("fsi"), "run", case_file, "--out", out};
  a.insert(a.end(), extra.begin(), extra.end());
  return start(a, log);
}

bool have_mpirun() { return access("/usr/bin/mpirun", X_OK) == 0; }

class RefusedRestart : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("OMP_NUM_THREADS", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
    setenv("FSI_MPIRUN_ARGS", "--oversubscribe", 0);
  }
  void TearDown() override { setenv("OMP_NUM_THREADS", "1", 1); }
};

// The floating block coarsened, checkpointed twice: fsi run, then three refused restarts.
TEST_F(RefusedRestart, CoupledThroughFsiRunLeavesTheFolderAsItWas) {
  const std::string dir = fresh_dir("restart_coupled"), out = dir + "/out";
  const std::string c = source("cases/floating_block/floating_block.toml");
  const std::vector<std::string> sets = {
      "--set", "coarsen=3", "--set", "end_time=0.02", "--set", "output.checkpoint_interval=0.01"};
  {
    Process p = fsi_run(c, out, sets, dir + "/first.log");
    ASSERT_EQ(wait(p, 120), 0) << slurp(p.log);
  }
  const Snapshot before =
      snapshot(out, {"summary.json", "case.resolved.toml", "scene.xdmf", "fluid/summary.json",
                     "fluid/case.resolved.toml", "fluid/timeseries.csv", "fluid/forces_sent.csv",
                     "fluid/particles.xdmf", "fluid/walls.xdmf", "structure/timeseries.csv"});
  ASSERT_TRUE(contains(before.at("fluid/summary.json"), "\"status\": \"ok\""));
  const std::string ckpt = newest_checkpoint(out + "/fluid", "fluid_mps");
  const std::string fluid = "fsi: error: fluid (" + bin("fluid_mps") + ") exited with status 2";
  const std::string refused = "fsi: the restart was refused: " + out + " left as it was";

  // Another case (both solvers refuse their checkpoints).
  auto another = sets;
  another.insert(another.end(), {"--set", "fluid.sound_speed=25", "--restart"});
  Process a = fsi_run(c, out, another, dir + "/another_case.log");
  EXPECT_EQ(wait(a, 60), 2) << slurp(a.log);
  EXPECT_TRUE(contains(slurp(a.log), refused)) << slurp(a.log);
  // Either solver may be the first to refuse.
  EXPECT_EQ(last_line(a.log).rfind("fsi: error: ", 0), 0u) << last_line(a.log);
  EXPECT_TRUE(contains(last_line(a.log), "exited with status 2 (then ")) << last_line(a.log);
  EXPECT_TRUE(contains(last_line(a.log), ": a checkpoint of another case (restart hash "));
  expect_unchanged(before, out, "another case");

  // Another thread count (the fluid refuses; the structure is stopped).
  setenv("OMP_NUM_THREADS", "2", 1);
  auto restart = sets;
  restart.push_back("--restart");
  Process t = fsi_run(c, out, restart, dir + "/threads.log");
  EXPECT_EQ(wait(t, 60), 2) << slurp(t.log);
  setenv("OMP_NUM_THREADS", "1", 1);
  EXPECT_TRUE(contains(slurp(t.log), refused)) << slurp(t.log);
  EXPECT_EQ(last_line(t.log), fluid + ": fluid_mps: error: " + ckpt +
                                  ": written with 1 threads, this run has 2 (results depend on "
                                  "the thread count: set OMP_NUM_THREADS=1)");
  expect_unchanged(before, out, "thread count");

  // Two ranks: --restart is not on several ranks yet.
  if (have_mpirun()) {
    Process r = fsi_run(
        c, out, {"--set", "coarsen=3", "--set", "end_time=0.02", "--restart", "--ranks", "2"},
        dir + "/ranks.log");
    EXPECT_EQ(wait(r, 60), 2) << slurp(r.log);
    EXPECT_TRUE(contains(slurp(r.log), refused)) << slurp(r.log);
    EXPECT_EQ(last_line(r.log), fluid +
                                    ": fluid_mps: error: --restart: not on several ranks yet "
                                    "(run without mpirun, or with mpirun -n 1)");
    expect_unchanged(before, out, "two ranks");
  }

  // The control: an accepted restart (a later end_time) writes the folder's files.
  auto longer = sets;
  longer.insert(longer.end(), {"--set", "end_time=0.03", "--restart"});
  Process ok = fsi_run(c, out, longer, dir + "/longer.log");
  EXPECT_EQ(wait(ok, 120), 0) << slurp(ok.log);
  EXPECT_NE(slurp(out + "/summary.json"), before.at("summary.json"));
  EXPECT_NE(slurp(out + "/fluid/summary.json"), before.at("fluid/summary.json"));
  EXPECT_NE(slurp(out + "/case.resolved.toml"), before.at("case.resolved.toml"));
  EXPECT_EQ(slurp(out + "/case.resolved.toml"), slurp(out + "/fluid/case.resolved.toml"));
}

// The fluid alone: fsi run writes into the fluid's own folder, and merges its figures into the
// fluid's summary.json.
TEST_F(RefusedRestart, TheFluidAloneThroughFsiRunLeavesTheFolderAsItWas) {
  const std::string dir = fresh_dir("restart_alone"), out = dir + "/out";
  write(dir + "/tank.toml", kTank);
  const std::string c = dir + "/tank.toml";
  {
    Process p = fsi_run(c, out, {}, dir + "/first.log");
    ASSERT_EQ(wait(p, 60), 0) << slurp(p.log);
  }
  const Snapshot before = snapshot(out, {"summary.json", "case.resolved.toml", "timeseries.csv",
                                         "particles.xdmf", "walls.xdmf", "scene.xdmf"});
  ASSERT_TRUE(contains(before.at("summary.json"), "\"fsi\": {")) << before.at("summary.json");
  const std::string fluid = "fsi: error: fluid (" + bin("fluid_mps") + ") exited with status 2";
  const std::string refused = "fsi: the restart was refused: " + out + " left as it was";

  Process a = fsi_run(c, out, {"--set", "fluid.sound_speed=25", "--restart"}, dir + "/a.log");
  EXPECT_EQ(wait(a, 60), 2) << slurp(a.log);
  EXPECT_TRUE(contains(slurp(a.log), refused)) << slurp(a.log);
  EXPECT_EQ(
      last_line(a.log).rfind(fluid + ": fluid_mps: error: " + newest_checkpoint(out, "fluid_mps") +
                                 ": a checkpoint of another case (restart hash ",
                             0),
      0u)
      << last_line(a.log);
  expect_unchanged(before, out, "another case");

  if (have_mpirun()) {
    Process r =
        fsi_run(c, out, {"--set", "output.checkpoint_interval=0", "--restart", "--ranks", "2"},
                dir + "/ranks.log");
    EXPECT_EQ(wait(r, 60), 2) << slurp(r.log);
    EXPECT_TRUE(contains(slurp(r.log), refused)) << slurp(r.log);
    EXPECT_EQ(last_line(r.log), fluid +
                                    ": fluid_mps: error: --restart: not on several ranks yet "
                                    "(run without mpirun, or with mpirun -n 1)");
    expect_unchanged(before, out, "two ranks");
  }
}

// By hand, past the handshake: the fluid restarts from its newest exchange, the structure from
// the one before. fluid_mps refuses in the handshake (exit 2); both keep their folders as they
// were.
TEST_F(RefusedRestart, ARefusalInTheHandshakeLeavesTheFluidsFolderAsItWas) {
  const std::string dir = fresh_dir("restart_handshake"), out = dir + "/out";
  const std::string c = source("cases/floating_block/floating_block.toml");
  const std::vector<std::string> sets = {"--set", "coarsen=3",
                                         "--set", "end_time=0.02",
                                         "--set", "output.checkpoint_interval=0.01",
                                         "--set", "output.checkpoint_keep=0"};
  {
    Process p = fsi_run(c, out, sets, dir + "/first.log");
    ASSERT_EQ(wait(p, 120), 0) << slurp(p.log);
  }
  const Snapshot before =
      snapshot(out + "/fluid", {"summary.json", "case.resolved.toml", "timeseries.csv",
                                "forces_sent.csv", "particles.xdmf", "walls.xdmf"});
  // structure_rigid, refused by the fluid, leaves its folder as it was too.
  const Snapshot structure_before =
      snapshot(out + "/structure", {"summary.json", "case.resolved.toml", "timeseries.csv"});
  std::vector<std::int64_t> exchanges;
  for (const auto& e : std::filesystem::directory_iterator(out + "/structure/checkpoints"))
    exchanges.push_back(std::strtoll(e.path().stem().string().substr(16).c_str(), nullptr, 10));
  std::sort(exchanges.begin(), exchanges.end());
  ASSERT_GE(exchanges.size(), 2u);
  const std::string newest = std::to_string(exchanges.back()),
                    older = std::to_string(exchanges[exchanges.size() - 2]);
  const std::string endpoint = "ipc:///tmp/fsi-bad-input-" + std::to_string(getpid()) + ".ipc";
  std::vector<std::string> f = {bin("fluid_mps"), c,      "--restart",  out + "/fluid",
                                "--restart-at",   newest, "--endpoint", endpoint};
  std::vector<std::string> s = {bin("structure_rigid"), c,     "--restart",  out + "/structure",
                                "--restart-at",         older, "--endpoint", endpoint};
  f.insert(f.end(), sets.begin(), sets.end());
  s.insert(s.end(), sets.begin(), sets.end());
  Process fp = start(f, dir + "/fluid.log");
  Process sp = start(s, dir + "/structure.log");
  EXPECT_EQ(wait(fp, 60), 2) << slurp(fp.log);
  EXPECT_EQ(wait(sp, 60), 1) << slurp(sp.log);
  EXPECT_EQ(last_line(fp.log),
            "fluid_mps: error: handshake refused: fluid and structure checkpoints of different "
            "exchanges: fluid (fluid_mps) starts at exchange " +
                newest + ", structure (structure_rigid) at exchange " + older +
                " (restart both from the same exchange: --restart-at, or fsi run --restart)");
  expect_unchanged(before, out + "/fluid", "handshake");
  expect_unchanged(structure_before, out + "/structure", "handshake (structure)");
  unlink(endpoint.substr(6).c_str());
  unlink((endpoint.substr(6) + ".lock").c_str());
}

}  // namespace
