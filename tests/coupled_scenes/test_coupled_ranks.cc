// Coupled runs with the fluid on several MPI ranks (issue 21): `fsi run CASE --ranks N` starts
// `mpirun -n N fluid_mps` and the structure; the fluid's rank 0 speaks the protocol.
//   - the 2D elastic-plate dam break (structure_fem, coarsen 2, to 0.3 s: the surge, the first
//     peak) on 2 and 3 ranks against 1. Not bit for bit: each rank visits its particles'
//     neighbours in another order, and each cell's Eq. 41 force is a sum over the ranks. Until
//     the surge reaches the plate (t < 0.15 s) that is round-off: the tips agree within
//     1e-9 m. The impact (2,430 wall collisions, each a threshold) then amplifies it as it
//     amplifies any change of summation order: the run alone with the candidate lists' skin
//     0.16 l instead of 0.15 l (exact lists either way, another order) differs from the run
//     alone by 0.0013 m RMS over the 0.3 s and 2 % in the peak; 2 and 3 ranks differ by
//     0.0014 m RMS and 0.08 % (measured, fluid_mps/README.md "Several ranks"). Bounds: the peak
//     within 3 % and 2 ms, the RMS difference within 0.003 m;
//   - a fluid rank killed mid-run ends the structure and fsi with a non-zero exit;
//   - a rank count that is not a whole number from 1 is refused (exit 2, naming it).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>

#include "scene_support.hpp"

using namespace fsi::scene_test;

namespace {

Process fsi_run_ranks(const std::string& case_file, const std::string& dir,
                      const std::vector<std::string>& sets, int ranks) {
  setenv("OMP_NUM_THREADS", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  setenv("FSI_MPIRUN_ARGS", "--oversubscribe", 0);  // 3 ranks and a structure on 2 cores
  std::vector<std::string> a = {bin("fsi"),           "run", case_file, "--out", dir, "--ranks",
                                std::to_string(ranks)};
  for (const auto& s : sets) a.push_back("--set"), a.push_back(s);
  return start(a, dir + ".log");
}

}  // namespace

TEST(CoupledRanks, ElasticPlateOnTwoAndThreeRanksFollowsOneRank) {
  const std::string plate = source("cases/dam_break_elastic_2d/multi.toml");
  const std::vector<std::string> sets = {"coarsen=2", "end_time=0.3"};
  std::vector<std::string> dirs;
  for (int n : {1, 2, 3}) {
    dirs.push_back(scene_dir("ranks_plate_" + std::to_string(n)));
    Process p = fsi_run_ranks(plate, dirs.back(), sets, n);
    ASSERT_EQ(wait(p, 600), 0) << slurp(p.log);
  }
  const std::string sts0 = dirs[0] + "/structure/timeseries.csv";
  const int tip = column(sts0, "tip_ux");
  ASSERT_GE(tip, 0);
  const auto ref = csv(sts0);
  const auto peak = column_peak(ref, tip);
  std::printf("1 rank: tip peak %.5f m at %.4f s\n", peak.value, peak.t);
  ASSERT_GT(peak.value, 0.01) << "the surge did not bend the plate: nothing was compared";
  for (int k = 1; k < 3; ++k) {
    SCOPED_TRACE(std::to_string(k + 1) + " ranks");
    const std::string fs = slurp(dirs[k] + "/fluid/summary.json");
    EXPECT_TRUE(contains(fs, "\"ranks\": " + std::to_string(k + 1))) << fs;
    const auto run = csv(dirs[k] + "/structure/timeseries.csv");
    ASSERT_GT(run.size(), 10u);
    // At the reference's rows' times (the rows are the exchanges after each log interval; after
    // the impact the CFL step follows the velocities' round-off, and so do the exchange times).
    double early = 0.0, sum2 = 0.0;
    std::size_t q = 1;
    for (std::size_t r = 0; r < ref.size(); ++r) {
      const double t = ref[r][0];
      while (q + 1 < run.size() && run[q][0] < t) ++q;
      const double t0 = run[q - 1][0], t1 = run[q][0];
      const double f = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
      const double d = run[q - 1][tip] + f * (run[q][tip] - run[q - 1][tip]) - ref[r][tip];
      if (t < 0.15) early = std::max(early, std::fabs(d));
      sum2 += d * d;
    }
    const double rms = std::sqrt(sum2 / ref.size());
    const auto pk = column_peak(run, tip);
    std::printf("%d ranks: tip within %.3g m before 0.15 s, %.3g m RMS; peak %.5f m at %.4f s\n",
                k + 1, early, rms, pk.value, pk.t);
    EXPECT_LT(early, 1e-9);
    EXPECT_LT(rms, 0.003);
    EXPECT_NEAR(pk.value, peak.value, 0.03 * peak.value);
    EXPECT_NEAR(pk.t, peak.t, 0.002);
  }
}

TEST(CoupledRanks, AKilledFluidRankEndsTheRun) {
  const std::string dir = scene_dir("ranks_plate_killed");
  Process p = fsi_run_ranks(source("cases/dam_break_elastic_2d/multi.toml"), dir,
                            {"coarsen=2", "end_time=3"}, 2);
  // fsi -> mpirun -> fluid_mps (x2); kill one rank once the structure has its first states.
  pid_t mpirun = -1, rank = -1;
  for (int k = 0; k < 600 && rank < 0; ++k) {
    sleep_s(0.1);
    if (mpirun < 0) mpirun = child_named(p.pid, "mpirun");
    if (mpirun > 0 && lines(dir + "/structure/timeseries.csv").size() > 5)
      rank = child_named(mpirun, "fluid_mps");
  }
  ASSERT_GT(rank, 0) << slurp(p.log);
  kill(rank, SIGKILL);
  const int rc = wait(p, 120);
  EXPECT_NE(rc, 0) << slurp(p.log);
  EXPECT_NE(rc, -1) << "fsi did not end after a fluid rank died: " << slurp(p.log);
  EXPECT_TRUE(contains(slurp(p.log), "signal 9")) << slurp(p.log);
}

TEST(CoupledRanks, ABadRankCountIsRefused) {
  for (const std::string bad : {"0", "two", "-3"}) {
    const std::string dir = scene_dir("ranks_bad_" + bad);
    Process p = start({bin("fsi"), "run", source("cases/dam_break_elastic_2d/multi.toml"), "--out",
                       dir, "--ranks", bad},
                      dir + ".log");
    EXPECT_EQ(wait(p, 60), 2) << slurp(p.log);
    EXPECT_TRUE(contains(slurp(p.log), "--ranks " + bad)) << slurp(p.log);
  }
}
