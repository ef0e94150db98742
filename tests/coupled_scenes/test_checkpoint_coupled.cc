// Checkpoint and restart of coupled runs (issue 18) through `fsi run`, real processes over
// ipc://: the floating block (fluid_mps + structure_rigid) and the elastic plate (fluid_mps +
// structure_fem), coarsened. Both solvers are killed with SIGKILL at a random fluid step between
// two checkpoints (a crash of the machine: either may have written a checkpoint the other has
// not), then `fsi run --restart` resumes from the newest exchange both have: every file the
// uninterrupted run wrote (timeseries, forces sent, frames) comes out the same, bit for bit.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../checkpoint_support.hpp"
#include "scene_support.hpp"

namespace {

using namespace fsi::scene_test;

struct Scene {
  std::string name, case_file, structure;
  std::vector<std::string> sets;    // the coarsened scene
  std::string interval;             // checkpoint_interval: four in the run
  std::vector<std::string> csv;     // files compared byte for byte
  std::vector<std::string> frames;  // frame series compared dataset by dataset
};

std::ostream& operator<<(std::ostream& o, const Scene& s) { return o << s.name; }

std::vector<std::string> plus(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

long steps_of(const std::string& summary) {
  const auto k = summary.find("\"steps\"");
  return k == std::string::npos
             ? -1
             : std::strtol(summary.c_str() + summary.find(':', k) + 1, nullptr, 10);
}

class CoupledCheckpoint : public ::testing::TestWithParam<Scene> {};

TEST_P(CoupledCheckpoint, KilledAndRestartedRunEqualsTheUninterruptedOne) {
  const Scene& sc = GetParam();
  setenv("OMP_NUM_THREADS", "1", 1);
  const std::string plain = scene_dir("checkpoint_" + sc.name + "_plain"),
                    run = scene_dir("checkpoint_" + sc.name + "_killed");
  const std::vector<std::string> ckpt = {"output.checkpoint_interval=" + sc.interval,
                                         "output.checkpoint_keep=0"};
  {
    Process p = fsi_run(sc.case_file, plain, sc.sets);
    ASSERT_EQ(wait(p, 300), 0) << slurp(p.log);
  }
  const long total = steps_of(slurp(plain + "/fluid/summary.json"));
  ASSERT_GT(total, 20);
  // Killed at a random fluid step between the second and the third checkpoint (of four).
  const long target = ckpt_test::random_between(total * 11 / 20, total * 14 / 20);
  {
    Process p = fsi_run(sc.case_file, run, plus(sc.sets, ckpt));
    const double t0 = now_s();
    pid_t fluid = -1, structure = -1;
    while ((fluid < 0 || structure < 0) && now_s() - t0 < 60) {
      fluid = child_named(p.pid, "fluid_mps");
      structure = child_named(p.pid, sc.structure.substr(0, 15));
      sleep_s(0.01);
    }
    ASSERT_GT(fluid, 0);
    ASSERT_GT(structure, 0);
    while (ckpt_test::last_step(run + "/fluid/timeseries.csv") < target && now_s() - t0 < 300 &&
           kill(fluid, 0) == 0)
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    kill(fluid, SIGKILL);
    kill(structure, SIGKILL);
    const long at = ckpt_test::last_step(run + "/fluid/timeseries.csv");
    std::printf("killed at fluid step %ld of %ld\n", at, total);
    EXPECT_NE(wait(p, 60), 0);
    ASSERT_LT(at, total) << "the run ended before it was killed";
  }
  ASSERT_FALSE(fsi::list_checkpoints(run + "/fluid", "fluid_mps").empty());
  {
    Process p = start(plus({bin("fsi"), "run", sc.case_file, "--out", run, "--restart"},
                           [&] {
                             std::vector<std::string> a;
                             for (const auto& s : plus(sc.sets, ckpt))
                               a.push_back("--set"), a.push_back(s);
                             return a;
                           }()),
                      run + "_restart.log");
    ASSERT_EQ(wait(p, 300), 0) << slurp(p.log);
    EXPECT_TRUE(contains(slurp(p.log), "restarted at")) << slurp(p.log);
  }
  for (const auto& f : sc.csv)
    EXPECT_EQ(slurp(plain + "/" + f), slurp(run + "/" + f)) << f << " differs";
  for (const auto& f : sc.frames) {
    // "side/name" or "side/name:stem" (structure_fem's frames are frames/structure_NNNNNN.h5).
    const std::string side = f.substr(0, f.find('/')), rest = f.substr(f.find('/') + 1);
    const auto colon = rest.find(':');
    const std::string name = rest.substr(0, colon),
                      stem = colon == std::string::npos ? "" : rest.substr(colon + 1);
    EXPECT_GT(ckpt_test::expect_same_frames(plain + "/" + side, run + "/" + side, name, stem), 1)
        << f;
  }
  EXPECT_EQ(steps_of(slurp(run + "/fluid/summary.json")), total);
}

const std::string kBlock = fsi::test::source("cases/floating_block/floating_block.toml");
const std::string kPlate = fsi::test::source("cases/dam_break_elastic/multi.toml");
const std::string kEntry = fsi::test::source("cases/water_entry/multi.toml");

INSTANTIATE_TEST_SUITE_P(
    Scenes, CoupledCheckpoint,
    ::testing::Values(
        Scene{"floating_block",
              kBlock,
              "structure_rigid",
              {"coarsen=3", "end_time=0.1", "output.log_interval=0", "output.frame_interval=0.02"},
              "0.025",
              {"fluid/timeseries.csv", "fluid/forces_sent.csv", "structure/timeseries.csv"},
              {"fluid/particles", "fluid/walls", "structure/nodes", "structure/cells"}},
        // The cylinder reaches the surface at 0.079 s: the second checkpoint (0.085 s) holds the
        // impact and the [structure.water_entry] probe's samples, which water_entry.csv (written
        // from them) must carry over the restart.
        Scene{"water_entry",
              kEntry,
              "structure_rigid",
              {"coarsen=4", "end_time=0.17", "output.log_interval=0", "output.frame_interval=0.02"},
              "0.0425",
              {"fluid/timeseries.csv", "fluid/forces_sent.csv", "structure/timeseries.csv",
               "structure/water_entry.csv"},
              {"fluid/particles", "structure/nodes"}}
#ifdef FSI_WITH_FEM
        ,
        Scene{
            "elastic_plate",
            kPlate,
            "structure_fem",
            {"coarsen=4", "end_time=0.008", "output.log_interval=0", "output.frame_interval=0.002"},
            "0.002",
            {"fluid/timeseries.csv", "fluid/forces_sent.csv", "structure/timeseries.csv",
             "structure/coupling_forces.csv"},
            {"fluid/particles", "fluid/walls", "structure/structure:frames/structure_"}}
#endif
        ),
    [](const ::testing::TestParamInfo<Scene>& i) { return i.param.name; });

TEST(CoupledCheckpoint, SigtermCheckpointsBothSidesAtOneExchange) {
  // fsi passes SIGTERM to the fluid alone; the fluid asks the structure for a checkpoint with
  // the window's forces and stops the run once both have it.
  setenv("OMP_NUM_THREADS", "1", 1);
  const std::string plain = scene_dir("checkpoint_sigterm_plain"),
                    run = scene_dir("checkpoint_sigterm");
  const std::vector<std::string> sets = {"coarsen=3", "end_time=0.06", "output.log_interval=0",
                                         "output.checkpoint_interval=1"};
  {
    Process p = fsi_run(kBlock, plain, sets);
    ASSERT_EQ(wait(p, 300), 0) << slurp(p.log);
  }
  {
    Process p = fsi_run(kBlock, run, sets);
    const double t0 = now_s();
    while (ckpt_test::last_step(run + "/fluid/timeseries.csv") < 60 && now_s() - t0 < 120)
      sleep_s(0.002);
    kill(p.pid, SIGTERM);
    EXPECT_EQ(wait(p, 60), 1) << slurp(p.log);  // stopped: a run-time failure (issue 34)
  }
  const auto f = fsi::list_checkpoints(run + "/fluid", "fluid_mps");
  const auto s = fsi::list_checkpoints(run + "/structure", "structure_rigid");
  ASSERT_EQ(f.size(), 1u);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(f[0].index, s[0].index);
  {
    std::vector<std::string> a = {bin("fsi"), "run", kBlock, "--out", run, "--restart"};
    for (const auto& x : sets) a.push_back("--set"), a.push_back(x);
    Process p = start(a, run + "_restart.log");
    ASSERT_EQ(wait(p, 300), 0) << slurp(p.log);
  }
  for (const auto& file :
       {"fluid/timeseries.csv", "fluid/forces_sent.csv", "structure/timeseries.csv"})
    EXPECT_EQ(slurp(plain + "/" + file), slurp(run + "/" + file)) << file;
  // The finished pair extended with a later end_time: its final checkpoints (asked for with the
  // last window's forces) continue; the rows so far stay as they are.
  {
    std::vector<std::string> a = {bin("fsi"), "run", kBlock, "--out", run, "--restart"};
    for (const auto& x : sets) a.push_back("--set"), a.push_back(x);
    a.insert(a.end(), {"--set", "end_time=0.08"});
    Process p = start(a, run + "_extend.log");
    ASSERT_EQ(wait(p, 300), 0) << slurp(p.log);
  }
  const std::string before = slurp(plain + "/fluid/timeseries.csv"),
                    after = slurp(run + "/fluid/timeseries.csv");
  EXPECT_EQ(after.substr(0, before.size()), before);
  EXPECT_GT(after.size(), before.size());
  EXPECT_NE(slurp(run + "/fluid/summary.json").find("\"t_end\": 0.08"), std::string::npos);
}

TEST(CoupledCheckpoint, CheckpointsOfDifferentExchangesAreRefused) {
  setenv("OMP_NUM_THREADS", "1", 1);
  const std::string dir = scene_dir("checkpoint_pairs");
  const std::vector<std::string> sets = {
      "coarsen=3", "end_time=0.06", "output.checkpoint_interval=0.015", "output.checkpoint_keep=0"};
  {
    Process p = fsi_run(kBlock, dir, sets);
    ASSERT_EQ(wait(p, 300), 0) << slurp(p.log);
  }
  const auto f = fsi::list_checkpoints(dir + "/fluid", "fluid_mps");
  ASSERT_GE(f.size(), 2u);
  // The fluid from the first checkpoint, the structure from the second: refused at the
  // handshake, exit 2, one line naming both exchanges.
  const std::string ep = ipc_endpoint("ckpt_pairs");
  std::vector<std::string> common = {kBlock, "--endpoint", ep};
  for (const auto& s : sets) common.push_back("--set"), common.push_back(s);
  Process fl = start(
      plus({bin("fluid_mps")},
           plus(common, {"--restart", dir + "/fluid", "--restart-at", std::to_string(f[0].index)})),
      dir + "_fluid.log");
  Process st = start(
      plus({bin("structure_rigid")}, plus(common, {"--restart", dir + "/structure", "--restart-at",
                                                   std::to_string(f[1].index)})),
      dir + "_structure.log");
  EXPECT_EQ(wait(fl, 60), 2) << slurp(fl.log);
  EXPECT_NE(wait(st, 60), 0) << slurp(st.log);
  EXPECT_TRUE(contains(slurp(fl.log), "checkpoints of different exchanges")) << slurp(fl.log);
  EXPECT_TRUE(contains(slurp(st.log), "checkpoints of different exchanges")) << slurp(st.log);
  // A structure checkpoint of another case is refused before it connects.
  Process other =
      start(plus({bin("structure_rigid")},
                 plus(common, {"--set", "structure.density=400", "--restart", dir + "/structure"})),
            dir + "_other.log");
  EXPECT_EQ(wait(other, 60), 2) << slurp(other.log);
  EXPECT_TRUE(contains(slurp(other.log), "a checkpoint of another case")) << slurp(other.log);
}

}  // namespace
