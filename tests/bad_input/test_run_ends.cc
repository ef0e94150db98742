// Issue 34: a run always ends, and ends with its summary. An output interval far below the time
// step (1e-20 s, 1e-300 s: adding it to t changes nothing) once spun for ever in fluid_mps's
// output clock, deaf to SIGTERM, with no summary.json; and a solver outlived a killed `fsi run`
// at 100 % CPU. Real processes: fluid_mps alone, and `fsi run` with the stand-in fluid or
// fluid_mps and structure_rigid.
#include <sys/prctl.h>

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
)";

Process fluid(const std::string& dir, const std::vector<std::string>& sets) {
  setenv("OMP_NUM_THREADS", "1", 0);
  write(dir + "/tank.toml", kTank);
  std::vector<std::string> a = {bin("fluid_mps"), dir + "/tank.toml", "--out", dir + "/out"};
  for (const auto& s : sets) a.push_back("--set"), a.push_back(s);
  return start(a, dir + "/fluid.log");
}

long json_int(const std::string& json, const std::string& key) {
  const auto k = json.find("\"" + key + "\":");
  return k == std::string::npos ? -1 : std::strtol(json.c_str() + k + key.size() + 3, nullptr, 10);
}

// An interval below the step means every step: a row and a frame per step, and the run ends.
TEST(OutputClock, AnIntervalFarBelowTheStepGivesEveryStep) {
  for (const std::string dt : {"1e-20", "1e-300"}) {
    const std::string dir = fresh_dir("clock_" + dt);
    Process p = fluid(dir, {"output.log_interval=" + dt, "output.frame_interval=" + dt});
    ASSERT_EQ(wait(p, 30), 0) << slurp(p.log);
    const std::string summary = slurp(dir + "/out/summary.json");
    EXPECT_TRUE(contains(summary, "\"status\": \"ok\"")) << summary;
    const long steps = json_int(summary, "steps");
    ASSERT_GT(steps, 5) << summary;
    // The header, the initial state, one row per step.
    EXPECT_EQ(static_cast<long>(lines(dir + "/out/timeseries.csv").size()), steps + 2) << dt;
    long frames = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir + "/out/particles"))
      frames += e.path().extension() == ".h5";
    EXPECT_EQ(frames, steps + 1) << dt;
  }
}

// SIGTERM ends such a run between two steps, with the summary saying why.
TEST(OutputClock, SigtermEndsARunWithATinyIntervalWithItsSummary) {
  const std::string dir = fresh_dir("clock_sigterm");
  Process p =
      fluid(dir, {"end_time=1000", "output.log_interval=1e-300", "output.frame_interval=0"});
  // Stepping: the first rows are there.
  for (double t0 = now_s(); now_s() - t0 < 20 && lines(dir + "/out/timeseries.csv").size() < 10;)
    sleep_s(0.05);
  ASSERT_GE(lines(dir + "/out/timeseries.csv").size(), 10u) << slurp(p.log);
  const double t0 = now_s();
  kill(p.pid, SIGTERM);
  EXPECT_EQ(wait(p, 20), 1) << slurp(p.log);
  EXPECT_LT(p.exited_at - t0, 5.0);
  EXPECT_EQ(last_line(p.log), "fluid_mps: error: stopped by Terminated");
  const std::string summary = slurp(dir + "/out/summary.json");
  EXPECT_TRUE(contains(summary, "\"status\": \"failed: stopped by Terminated\"")) << summary;
}

// The launcher killed with SIGKILL (nothing passes a signal on): its children must not run on.
// This test adopts the orphans (a child subreaper), so that it sees them exit and reaps them.
class Orphans : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0); }
  void TearDown() override {
    for (pid_t c : kids)
      if (alive(c)) kill(c, SIGKILL);
    for (pid_t c : kids) waitpid(c, nullptr, 0);
    prctl(PR_SET_CHILD_SUBREAPER, 0);
  }
  // Waits until `launcher` has `n` children, returns them.
  void children(pid_t launcher, std::size_t n, const std::string& log) {
    for (double t0 = now_s(); now_s() - t0 < 20 && kids.size() < n; sleep_s(0.05))
      kids = children_of(launcher);
    ASSERT_EQ(kids.size(), n) << slurp(log);
  }
  // Seconds until every child has exited (they are ours now), or -1 after `limit`.
  double reap(double limit) {
    const double t0 = now_s();
    std::vector<bool> gone(kids.size(), false);
    for (;;) {
      bool all = true;
      for (std::size_t i = 0; i < kids.size(); ++i) {
        int st = 0;
        if (!gone[i] && waitpid(kids[i], &st, WNOHANG) == kids[i]) {
          gone[i] = true;
          status[kids[i]] = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        }
        all = all && gone[i];
      }
      if (all) return now_s() - t0;
      if (now_s() - t0 > limit) return -1;
      sleep_s(0.02);
    }
  }
  // The command name of a child (before it exits).
  static std::string comm(pid_t pid) {
    std::string name = slurp("/proc/" + std::to_string(pid) + "/comm");
    return name.substr(0, name.find('\n'));
  }
  std::vector<pid_t> kids;
  std::map<pid_t, int> status;  // exit status (128 + signal) of each reaped child
};

TEST_F(Orphans, KillingTheLauncherStopsBothSolvers) {
  const std::string dir = fresh_dir("orphans_peer");
  setenv("FSI_FLUID_EXE", bin("fsi_fluid_peer").c_str(), 1);
  setenv("FSI_FLUID_ARGS", "--work 0.002", 1);
  Process p = start({bin("fsi"), "run", source("tests/coupling/cases/oscillating_plate.toml"),
                     "--out", dir + "/out", "--set", "end_time=1000.0"},
                    dir + "/fsi.log");
  unsetenv("FSI_FLUID_EXE");
  unsetenv("FSI_FLUID_ARGS");
  children(p.pid, 2, p.log);
  sleep_s(1.0);  // coupled and exchanging
  pid_t fluid = -1;
  for (pid_t c : kids)
    if (comm(c) == "fsi_fluid_peer") fluid = c;
  ASSERT_GT(fluid, 0);
  kill(p.pid, SIGKILL);
  EXPECT_EQ(wait(p, 5), 128 + SIGKILL);
  const double took = reap(10);
  EXPECT_GE(took, 0) << "a solver outlived the killed launcher";
  EXPECT_LT(took, 3.0);
  // Stopped by the launcher's death itself (SIGTERM; the stand-in keeps the default action), not
  // by chance: a write to the closed log pipe (SIGPIPE), or the structure's peer_timeout.
  EXPECT_EQ(status[fluid], 128 + SIGTERM);
}

// The issue's case: fluid_mps coupled to structure_rigid with an interval of 1e-300 s. Killed
// launcher: the fluid stops within seconds, with its summary saying why.
TEST_F(Orphans, KillingTheLauncherOfATinyIntervalRunEndsItWithItsSummary) {
  const std::string dir = fresh_dir("orphans_fluid");
  setenv("OMP_NUM_THREADS", "1", 0);
  Process p = start({bin("fsi"), "run", source("cases/floating_block/floating_block.toml"), "--out",
                     dir + "/out", "--set", "coarsen=3", "--set", "end_time=1000", "--set",
                     "output.log_interval=1e-300", "--set", "output.frame_interval=10"},
                    dir + "/fsi.log");
  children(p.pid, 2, p.log);
  for (double t0 = now_s();
       now_s() - t0 < 30 && lines(dir + "/out/fluid/timeseries.csv").size() < 20;)
    sleep_s(0.05);
  ASSERT_GE(lines(dir + "/out/fluid/timeseries.csv").size(), 20u) << slurp(p.log);
  kill(p.pid, SIGKILL);
  EXPECT_EQ(wait(p, 5), 128 + SIGKILL);
  const double took = reap(20);
  EXPECT_GE(took, 0) << "a solver outlived the killed launcher";
  EXPECT_LT(took, 8.0);
  // Stopped through its error path, at a step ("stopped by Terminated") or while waiting for
  // the structure's state (which the structure, stopped as well, did not send).
  const std::string summary = slurp(dir + "/out/fluid/summary.json");
  EXPECT_TRUE(contains(summary, "\"status\": \"failed: ")) << summary;
  EXPECT_GT(json_int(summary, "steps"), 10) << summary;
}

}  // namespace
