// `mpirun -n N fluid_mps CASE` (issue 21): the executable on 1, 2 and 3 ranks over localhost.
//   - the coarsened 3D dam break on 2 and 3 ranks against the run alone: the same front and
//     energy curves (to 1e-6 m and 1e-6 J: timeseries.csv has 9 digits, the runs differ by the
//     order of summation only, test_fluid_mpi_domain), the same particles and weight, and
//     summary.json's per-rank figures adding up;
//   - a rank killed mid-run ends the whole job with a non-zero exit that names the rank;
//   - what does not run on several ranks yet is refused with exit 2, naming the key.
#include <gtest/gtest.h>
#include <signal.h>

#include <dirent.h>
#include <cmath>
#include <fstream>

#include "../coupling/spawn.hpp"
#include "run_helpers.hpp"

using namespace fsi::test;

namespace {

const std::string kCase = source("cases/dam_break/dam_break.toml");

std::vector<std::string> mpirun(int n, const std::vector<std::string>& args) {
  std::vector<std::string> a = {"/usr/bin/mpirun", "-n", std::to_string(n), "--oversubscribe",
                                bin("fluid_mps")};
  a.insert(a.end(), args.begin(), args.end());
  return a;
}

std::vector<std::string> dam_break(const std::string& out, double end_time) {
  return {kCase,
          "--out",
          out,
          "--set",
          "coarsen=2",
          "--set",
          "end_time=" + std::to_string(end_time),
          "--set",
          "output.frame_interval=0.05"};
}

// fluid_mps alone (no mpirun) with `args`.
std::vector<std::string> alone_run(const std::vector<std::string>& args) {
  std::vector<std::string> a = {bin("fluid_mps")};
  a.insert(a.end(), args.begin(), args.end());
  return a;
}

// The column of timeseries.csv named `name`.
std::vector<double> column(const std::string& dir, const std::string& name) {
  const auto ls = lines(dir + "/timeseries.csv");
  std::vector<double> out;
  if (ls.empty()) return out;
  int at = -1, k = 0;
  std::stringstream h(ls[0]);
  for (std::string c; std::getline(h, c, ','); ++k)
    if (c == name) at = k;
  if (at < 0) return out;
  for (std::size_t r = 1; r < ls.size(); ++r) {
    std::stringstream row(ls[r]);
    std::string c;
    for (int q = 0; q <= at; ++q) std::getline(row, c, ',');
    out.push_back(std::stod(c));
  }
  return out;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.empty()) return INFINITY;
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

// The fluid_mps processes that mpirun `parent` started (its descendants named fluid_mps).
std::vector<pid_t> ranks_of(pid_t parent) {
  std::vector<pid_t> out;
  DIR* d = opendir("/proc");
  for (dirent* e; d && (e = readdir(d));) {
    const pid_t pid = std::atoi(e->d_name);
    if (pid <= 0) continue;
    std::ifstream st("/proc/" + std::string(e->d_name) + "/stat");
    std::string line;
    std::getline(st, line);
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    const std::string comm = line.substr(line.find('(') + 1, close - line.find('(') - 1);
    std::stringstream rest(line.substr(close + 2));
    char state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (comm == "fluid_mps" && ppid == parent) out.push_back(pid);
  }
  if (d) closedir(d);
  return out;
}

}  // namespace

TEST(FluidRanks, TwoAndThreeRanksRunTheDamBreakAsOneRankDoes) {
  const std::string one = out_dir("ranks_1"), two = out_dir("ranks_2"), three = out_dir("ranks_3");
  auto p1 = start(alone_run(dam_break(one, 0.2)), one + ".log");
  ASSERT_EQ(wait(p1, 600), 0) << slurp(one + ".log");
  auto p2 = start(mpirun(2, dam_break(two, 0.2)), two + ".log");
  ASSERT_EQ(wait(p2, 600), 0) << slurp(two + ".log");
  auto p3 = start(mpirun(3, dam_break(three, 0.2)), three + ".log");
  ASSERT_EQ(wait(p3, 600), 0) << slurp(three + ".log");
  const std::string s1 = slurp(one + "/summary.json");
  for (const auto& [dir, n] : {std::pair{two, 2}, std::pair{three, 3}}) {
    SCOPED_TRACE(std::to_string(n) + " ranks");
    const std::string s = slurp(dir + "/summary.json");
    EXPECT_EQ(mps_test::json_number(s, "ranks"), n);
    EXPECT_EQ(mps_test::json_number(s, "n_particles"), mps_test::json_number(s1, "n_particles"));
    EXPECT_EQ(mps_test::json_number(s, "steps"), mps_test::json_number(s1, "steps"));
    EXPECT_NEAR(mps_test::json_number(s, "water_weight_N"),
                mps_test::json_number(s1, "water_weight_N"), 1e-9);
    double owned = 0.0;
    for (int r = 0; r < n; ++r)
      owned += mps_test::json_array_item(s, "per_rank", "owned_particles", r);
    EXPECT_EQ(owned, mps_test::json_number(s1, "n_particles"));
    EXPECT_GT(mps_test::json_array_item(s, "per_rank", "halo_particles", 0), 0.0);
    EXPECT_LT(max_diff(column(dir, "front_x"), column(one, "front_x")), 1e-6);
    EXPECT_LT(max_diff(column(dir, "kinetic_energy"), column(one, "kinetic_energy")), 1e-6);
    EXPECT_LT(max_diff(column(dir, "force_tank_x"), column(one, "force_tank_x")), 1e-4);
    // The frames: ParaView's index and the last frame, as alone.
    EXPECT_TRUE(std::filesystem::exists(dir + "/particles.xdmf"));
    EXPECT_EQ(lines(dir + "/particles.xdmf").size(), lines(one + "/particles.xdmf").size());
  }
  // The front moved: the comparison is over a flow, not a tank at rest.
  const auto front = column(one, "front_x");
  ASSERT_FALSE(front.empty());
  EXPECT_GT(front.back(), front.front() + 0.1);
}

TEST(FluidRanks, OneRankIsTheRunAloneAndRanksTakeThreads) {
  // mpirun -n 1: no decomposition at all, the run alone bit for bit; 2 ranks x 2 OpenMP threads
  // (hybrid): as 2 ranks x 1 thread, within the same bounds as above against the run alone.
  const std::string alone = out_dir("ranks_alone"), one = out_dir("ranks_n1"),
                    hybrid = out_dir("ranks_hybrid");
  auto pa = start(alone_run(dam_break(alone, 0.1)), alone + ".log");
  ASSERT_EQ(wait(pa, 600), 0) << slurp(alone + ".log");
  auto p1 = start(mpirun(1, dam_break(one, 0.1)), one + ".log");
  ASSERT_EQ(wait(p1, 600), 0) << slurp(one + ".log");
  EXPECT_EQ(slurp(one + "/timeseries.csv"), slurp(alone + "/timeseries.csv"));
  EXPECT_EQ(mps_test::json_number(slurp(one + "/summary.json"), "ranks"), 1);
  setenv("OMP_NUM_THREADS", "2", 1);
  auto ph = start(mpirun(2, dam_break(hybrid, 0.1)), hybrid + ".log");
  const int rc = wait(ph, 600);
  setenv("OMP_NUM_THREADS", "1", 1);
  ASSERT_EQ(rc, 0) << slurp(hybrid + ".log");
  const std::string s = slurp(hybrid + "/summary.json");
  EXPECT_EQ(mps_test::json_number(s, "ranks"), 2);
  EXPECT_EQ(mps_test::json_number(s, "threads"), 2);
  EXPECT_LT(max_diff(column(hybrid, "front_x"), column(alone, "front_x")), 1e-6);
  EXPECT_LT(max_diff(column(hybrid, "kinetic_energy"), column(alone, "kinetic_energy")), 1e-6);
}

TEST(FluidRanks, RefinementZonesRunOnRanks) {
  // The 2D tank with a refinement zone (cases/hydrostatic_2d/tank_zone.toml, coarsen 4, 1 s):
  // on 2 and 3 ranks the same splits and merges as alone (summed over the ranks in
  // summary.json), the same particles and weight, the same bottom pressure and energy.
  const std::string zone = source("cases/hydrostatic_2d/tank_zone.toml");
  const auto args = [&](const std::string& out) {
    return std::vector<std::string>{zone,        "--out", out,           "--set",
                                    "coarsen=4", "--set", "end_time=1.0"};
  };
  const std::string alone = out_dir("ranks_zone_1");
  auto p = start(alone_run(args(alone)), alone + ".log");
  ASSERT_EQ(wait(p, 600), 0) << slurp(alone + ".log");
  const std::string s1 = slurp(alone + "/summary.json");
  ASSERT_GT(mps_test::json_number(s1, "refinement_splits"), 0) << s1;
  for (int n : {2, 3}) {
    SCOPED_TRACE(std::to_string(n) + " ranks");
    const std::string dir = out_dir("ranks_zone_" + std::to_string(n));
    auto q = start(mpirun(n, args(dir)), dir + ".log");
    ASSERT_EQ(wait(q, 600), 0) << slurp(dir + ".log");
    const std::string s = slurp(dir + "/summary.json");
    for (const char* k : {"n_particles", "refinement_splits", "refinement_merges",
                          "refinement_particles_added", "steps"})
      EXPECT_EQ(mps_test::json_number(s, k), mps_test::json_number(s1, k)) << k;
    EXPECT_NEAR(mps_test::json_number(s, "water_weight_N"),
                mps_test::json_number(s1, "water_weight_N"), 1e-9);
    EXPECT_LT(max_diff(column(dir, "bottom_pressure_rel_error"),
                       column(alone, "bottom_pressure_rel_error")),
              1e-9);
    EXPECT_LT(max_diff(column(dir, "kinetic_energy"), column(alone, "kinetic_energy")), 1e-8);
  }
}

TEST(FluidRanks, AKilledRankEndsTheRun) {
  const std::string dir = out_dir("ranks_killed");
  auto p = start(mpirun(2, dam_break(dir, 5.0)), dir + ".log");
  // Wait for both ranks and for the run to be stepping (the timeseries has rows).
  std::vector<pid_t> ranks;
  for (int k = 0; k < 600 && (ranks.size() < 2 || lines(dir + "/timeseries.csv").size() < 5); ++k) {
    sleep_s(0.1);
    ranks = ranks_of(p.pid);
  }
  ASSERT_EQ(ranks.size(), 2u) << slurp(dir + ".log");
  kill(ranks.back(), SIGKILL);
  const int rc = wait(p, 120);
  EXPECT_NE(rc, 0);
  EXPECT_NE(rc, -1) << "mpirun did not end after a rank died";
  const std::string log = slurp(dir + ".log");
  EXPECT_NE(log.find("rank"), std::string::npos) << log;
  EXPECT_NE(log.find("signal 9"), std::string::npos) << log;
  // No rank is left behind.
  sleep_s(0.5);
  EXPECT_TRUE(ranks_of(p.pid).empty());
}

TEST(FluidRanks, SigtermStopsEveryRankAndKeepsTheSummary) {
  // mpirun passes SIGTERM to every rank: rank 0 stops between two steps and writes the summary
  // and a last frame, the others follow it to the end.
  const std::string dir = out_dir("ranks_sigterm");
  auto p = start(mpirun(2, dam_break(dir, 5.0)), dir + ".log");
  for (int k = 0; k < 600 && lines(dir + "/timeseries.csv").size() < 5; ++k) sleep_s(0.1);
  ASSERT_GE(lines(dir + "/timeseries.csv").size(), 5u) << slurp(dir + ".log");
  kill(p.pid, SIGTERM);
  const int rc = wait(p, 120);
  EXPECT_NE(rc, 0);
  EXPECT_NE(rc, -1) << "the ranks did not stop: " << slurp(dir + ".log");
  const std::string s = slurp(dir + "/summary.json");
  EXPECT_NE(s.find("stopped by"), std::string::npos) << s;
  EXPECT_EQ(mps_test::json_number(s, "ranks"), 2);
}

TEST(FluidRanks, WhatDoesNotRunOnSeveralRanksYetIsRefused) {
  const std::string dir = out_dir("ranks_refused");
  auto args = dam_break(dir, 0.1);
  args.insert(args.end(), {"--set", "output.checkpoint_interval=0.05"});
  auto p = start(mpirun(2, args), dir + ".log");
  EXPECT_EQ(wait(p, 120), 2);
  const std::string log = slurp(dir + ".log");
  EXPECT_NE(log.find("output.checkpoint_interval"), std::string::npos) << log;
  EXPECT_NE(log.find("several ranks"), std::string::npos) << log;
  // The Antuono diffusion reads its neighbours' density gradient, which the halo does not carry.
  auto args2 = dam_break(dir + "_antuono", 0.1);
  args2.insert(args2.end(), {"--set", "fluid.density_model=continuity", "--set",
                             "fluid.density_diffusion=antuono"});
  auto p2 = start(mpirun(2, args2), dir + "_antuono.log");
  EXPECT_EQ(wait(p2, 120), 2);
  const std::string log2 = slurp(dir + "_antuono.log");
  EXPECT_NE(log2.find("fluid.density_diffusion"), std::string::npos) << log2;
  EXPECT_NE(log2.find("several ranks"), std::string::npos) << log2;
}
