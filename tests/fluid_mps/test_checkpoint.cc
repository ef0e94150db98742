// Checkpoint and restart of fluid_mps alone (issue 18), with real processes on the coarsened dam
// break (coarsen = 3: 468 particles, about a second per run on one thread):
//   - a run that writes checkpoints gives the results of one that writes none, bit for bit;
//   - a run killed with SIGKILL at a random step between two checkpoints and restarted with
//     --restart ends with the same timeseries.csv, frames and final state as the uninterrupted
//     run (one thread: the Eq. 41 force sums are per thread);
//   - --set end_time=... with --restart extends the finished run to what a longer run gives;
//   - a half-written checkpoint (.tmp, a kill during the write) is ignored; a truncated one, one
//     of another case or another thread count is refused with one line, exit 2, and nothing in
//     the folder changes.
// Both the seed scheme (summation density) and the enhanced one (continuity density rho,
// shifting: per-particle state that a step carries over) are run.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "../checkpoint_support.hpp"

namespace {

namespace fs = std::filesystem;
using fsi::test::bin;
using fsi::test::slurp;

std::string out_dir(const std::string& name) {
  const std::string d = std::string(FSI_BINARY_DIR) + "/test_out/fluid_checkpoint/" + name;
  fs::remove_all(d);
  fs::create_directories(fs::path(d).parent_path());
  return d;
}

// The dam break at coarsen 3 with every step in the timeseries (so that rows pin down steps)
// and frames every 0.02 s; end_time 0.06 unless told otherwise.
std::vector<std::string> args(const std::string& scheme, const std::string& out,
                              std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {
      bin("fluid_mps"), fsi::test::source("cases/dam_break/dam_break.toml"),
      "--out",          out,
      "--set",          "coarsen=3",
      "--set",          "output.log_interval=0",
      "--set",          "output.frame_interval=0.02",
      "--set",          "fluid.scheme=\"" + scheme + "\""};
  bool has_end = false;
  for (const auto& e : extra) has_end = has_end || e.rfind("end_time=", 0) == 0;
  if (!has_end) a.insert(a.end(), {"--set", "end_time=0.06"});
  // Options ("--restart DIR") as they are, anything else a --set.
  for (std::size_t i = 0; i < extra.size(); ++i) {
    if (extra[i].rfind("--", 0) == 0) {
      a.push_back(extra[i]);
      if (i + 1 < extra.size()) a.push_back(extra[++i]);
    } else {
      a.insert(a.end(), {"--set", extra[i]});
    }
  }
  return a;
}

const std::vector<std::string> kCheckpoints = {"--set", "output.checkpoint_interval=0.015", "--set",
                                               "output.checkpoint_keep=0"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

int run(const std::vector<std::string>& argv, const std::string& log, double timeout = 120) {
  setenv("OMP_NUM_THREADS", "1", 1);
  auto p = fsi::test::start(argv, log);
  return fsi::test::wait(p, timeout);
}

long steps_of(const std::string& summary) {
  const auto k = summary.find("\"steps\"");
  return k == std::string::npos
             ? -1
             : std::strtol(summary.c_str() + summary.find(':', k) + 1, nullptr, 10);
}

class FluidCheckpoint : public ::testing::TestWithParam<std::string> {};

TEST_P(FluidCheckpoint, KilledAndRestartedRunEqualsTheUninterruptedOne) {
  const std::string scheme = GetParam();
  const std::string plain = out_dir(scheme + "_plain"), ckpt = out_dir(scheme + "_ckpt"),
                    killed = out_dir(scheme + "_killed"), longer = out_dir(scheme + "_long");
  // Uninterrupted, without checkpoints: 0.06 s and 0.08 s.
  ASSERT_EQ(run(args(scheme, plain), plain + ".log"), 0) << slurp(plain + ".log");
  ASSERT_EQ(run(args(scheme, longer, {"end_time=0.08"}), longer + ".log"), 0);
  // With checkpoints: the same results, bit for bit.
  ASSERT_EQ(run(with(args(scheme, ckpt), kCheckpoints), ckpt + ".log"), 0) << slurp(ckpt + ".log");
  EXPECT_EQ(slurp(plain + "/timeseries.csv"), slurp(ckpt + "/timeseries.csv"));
  EXPECT_EQ(ckpt_test::expect_same_frames(plain, ckpt, "particles"), 4);
  ckpt_test::expect_same_frames(plain, ckpt, "walls");
  const auto all = fsi::list_checkpoints(ckpt, "fluid_mps");
  ASSERT_GE(all.size(), 4u);  // 0.015, 0.03, 0.045, 0.06 and the final state

  // Killed at a random step between the second and the third checkpoint, then restarted.
  const long target = ckpt_test::random_between(all[1].index + 1, all[2].index - 1);
  {
    setenv("OMP_NUM_THREADS", "1", 1);
    auto p = fsi::test::start(with(args(scheme, killed), kCheckpoints), killed + ".log");
    const long at = ckpt_test::kill_at_step(p, killed + "/timeseries.csv", target, 60);
    ASSERT_GT(at, 0) << "the run ended before it was killed: " << slurp(killed + ".log");
    std::printf("killed at step %ld\n", at);
  }
  // A kill during a checkpoint's write leaves a .tmp beside the complete ones: ignored.
  fs::copy_file(all[2].path, fsi::checkpoint_path(killed, "fluid_mps", all[2].index) + ".tmp",
                fs::copy_options::overwrite_existing);
  fs::resize_file(fsi::checkpoint_path(killed, "fluid_mps", all[2].index) + ".tmp", 1000);
  ASSERT_EQ(
      run(with(args(scheme, killed, {"--restart", killed}), kCheckpoints), killed + "_restart.log"),
      0)
      << slurp(killed + "_restart.log");
  EXPECT_NE(slurp(killed + "_restart.log").find("restarted at"), std::string::npos);
  EXPECT_EQ(slurp(plain + "/timeseries.csv"), slurp(killed + "/timeseries.csv"));
  EXPECT_EQ(ckpt_test::expect_same_frames(plain, killed, "particles"), 4);
  ckpt_test::expect_same_frames(plain, killed, "walls");
  const auto final_ckpt = ckpt_test::newest_state(ckpt, "fluid_mps");
  const auto final_killed = ckpt_test::newest_state(killed, "fluid_mps");
  ckpt_test::expect_same_state(final_ckpt, final_killed, "fluid/");
  ckpt_test::expect_same_state(final_ckpt, final_killed, "probes/");
  const std::string summary = slurp(killed + "/summary.json");
  EXPECT_NE(summary.find("\"restarts\": 1"), std::string::npos) << summary;
  EXPECT_EQ(steps_of(summary), steps_of(slurp(plain + "/summary.json")));

  // The finished run extended to 0.08 s: what the longer run gives.
  ASSERT_EQ(run(with(args(scheme, killed, {"--restart", killed, "end_time=0.08"}), kCheckpoints),
                killed + "_extend.log"),
            0)
      << slurp(killed + "_extend.log");
  EXPECT_EQ(slurp(longer + "/timeseries.csv"), slurp(killed + "/timeseries.csv"));
  EXPECT_EQ(ckpt_test::expect_same_frames(longer, killed, "particles"), 5);
}

INSTANTIATE_TEST_SUITE_P(Schemes, FluidCheckpoint, ::testing::Values("seed", "enhanced"));

// A real kill inside a checkpoint's write (not a fabricated .tmp): SIGKILL as soon as the third
// checkpoint's .tmp appears, while HDF5 writes and syncs it. The previous checkpoints stay
// whole, the half-written file is no checkpoint, and the restart from the second one ends with
// the uninterrupted run's rows and frames. A write that finished before the kill landed (it takes
// milliseconds) is tried again, up to five runs.
TEST(FluidCheckpoint, KilledDuringACheckpointWriteRestartsFromThePreviousOne) {
  const std::string plain = out_dir("write_plain"), killed = out_dir("write_killed");
  ASSERT_EQ(run(args("seed", plain), plain + ".log"), 0) << slurp(plain + ".log");
  std::string tmp;
  for (int attempt = 0; attempt < 10 && tmp.empty(); ++attempt) {
    fs::remove_all(killed);
    fs::create_directories(killed + "/checkpoints");
    setenv("OMP_NUM_THREADS", "1", 1);
    auto p = fsi::test::start(with(args("seed", killed), kCheckpoints), killed + ".log");
    tmp = ckpt_test::kill_during_write(p, killed + "/checkpoints", 3, 60);
  }
  ASSERT_FALSE(tmp.empty()) << "ten kills all landed outside a checkpoint write";
  std::printf("killed while writing %s (%ld bytes so far)\n", tmp.c_str(),
              static_cast<long>(fs::file_size(tmp)));
  const auto whole = fsi::list_checkpoints(killed, "fluid_mps");
  ASSERT_EQ(whole.size(), 2u);  // the two before; the .tmp is not one
  ASSERT_EQ(
      run(with(args("seed", killed, {"--restart", killed}), kCheckpoints), killed + "_restart.log"),
      0)
      << slurp(killed + "_restart.log");
  EXPECT_NE(slurp(killed + "_restart.log").find(", step " + std::to_string(whole.back().index)),
            std::string::npos)
      << slurp(killed + "_restart.log");
  EXPECT_EQ(slurp(plain + "/timeseries.csv"), slurp(killed + "/timeseries.csv"));
  EXPECT_EQ(ckpt_test::expect_same_frames(plain, killed, "particles"), 4);
}

TEST(FluidCheckpoint, RefusesTruncatedForeignAndOtherThreadCheckpoints) {
  const std::string dir = out_dir("refusals");
  ASSERT_EQ(run(with(args("seed", dir, {"end_time=0.03"}), kCheckpoints), dir + ".log"), 0)
      << slurp(dir + ".log");
  const std::string ts = slurp(dir + "/timeseries.csv");
  const auto refused = [&](std::vector<std::string> extra, const std::string& what,
                           const char* threads = "1") {
    setenv("OMP_NUM_THREADS", threads, 1);
    extra.insert(extra.begin(), {"--restart", dir});
    auto p = fsi::test::start(with(args("seed", dir, extra), kCheckpoints), dir + "_refused.log");
    EXPECT_EQ(fsi::test::wait(p, 60), 2) << what;
    const std::string log = slurp(dir + "_refused.log");
    EXPECT_NE(log.find(what), std::string::npos) << log;
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << "one line: " << log;
    EXPECT_EQ(slurp(dir + "/timeseries.csv"), ts) << "a refused restart changed the folder";
    setenv("OMP_NUM_THREADS", "1", 1);
  };
  refused({"fluid.viscosity=2e-6"}, "a checkpoint of another case");
  refused({}, "written with 1 threads, this run has 2", "2");
  // A damaged newest checkpoint is refused by name (not silently replaced by an older one).
  const auto newest = fsi::list_checkpoints(dir, "fluid_mps").back().path;
  fs::resize_file(newest, fs::file_size(newest) / 2);
  refused({}, "truncated");
  refused({"--restart-at", "999999"}, "no checkpoint of fluid_mps at index 999999");
}

TEST(FluidCheckpoint, SigtermWritesAFinalCheckpointToContinueFrom) {
  // No checkpoint_interval: the one checkpoint is the one SIGTERM asks for.
  const std::string plain = out_dir("sigterm_plain"), stopped = out_dir("sigterm");
  ASSERT_EQ(run(args("seed", plain, {"end_time=0.03"}), plain + ".log"), 0);
  setenv("OMP_NUM_THREADS", "1", 1);
  auto p = fsi::test::start(args("seed", stopped, {"end_time=0.03"}), stopped + ".log");
  const double t0 = fsi::test::now_s();
  while (ckpt_test::last_step(stopped + "/timeseries.csv") < 60 && fsi::test::now_s() - t0 < 60)
    fsi::test::sleep_s(0.001);
  kill(p.pid, SIGTERM);
  EXPECT_EQ(fsi::test::wait(p, 60), 1) << slurp(stopped + ".log");
  const auto all = fsi::list_checkpoints(stopped, "fluid_mps");
  ASSERT_EQ(all.size(), 1u) << slurp(stopped + ".log");
  EXPECT_GE(all[0].index, 60);
  EXPECT_NE(slurp(stopped + "/summary.json").find("stopped by"), std::string::npos);
  ASSERT_EQ(
      run(args("seed", stopped, {"end_time=0.03", "--restart", stopped}), stopped + "_restart.log"),
      0)
      << slurp(stopped + "_restart.log");
  EXPECT_EQ(slurp(plain + "/timeseries.csv"), slurp(stopped + "/timeseries.csv"));
  ckpt_test::expect_same_frames(plain, stopped, "particles");
}

}  // namespace
