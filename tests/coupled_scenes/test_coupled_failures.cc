// Failures of a coupled run through `fsi run` with the real solvers: either process killed
// mid-run makes the other exit non-zero with a message naming its peer, fsi exits non-zero, and
// what the survivor wrote stays readable; a structure overlapping the water is refused.
#include <gtest/gtest.h>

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
  EXPECT_EQ(wait(p, 60), 1) << slurp(p.log);
  const std::string log = slurp(p.log);
  EXPECT_TRUE(contains(log, "[fluid] fluid_mps: error: ")) << log;
  EXPECT_TRUE(contains(log, "fluid particle(s) lie inside the structure's interface cells")) << log;
  // The structure learns why from the protocol, not from a timeout.
  EXPECT_TRUE(contains(log, "[structure] structure_rigid: error: the fluid stopped with an error"))
      << log;
}
