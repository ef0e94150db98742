// `mpirun -n N fluid_mps CASE` (issue 21): the executable on 1, 2 and 3 ranks over localhost.
//   - the coarsened 3D dam break on 2 and 3 ranks against the run alone: the same front and
//     energy curves (to 1e-6 m and 1e-6 J: timeseries.csv has 9 digits, the runs differ by the
//     order of summation only, test_fluid_mpi_domain), the same particles and weight, and
//     summary.json's per-rank figures adding up;
//   - one rank: `mpirun -n 1 fluid_mps` is the run alone bit for bit; and the decomposition
//     itself (MpiDomain) on a one-rank communicator steps the dam break as the solver alone does;
//   - a rank killed mid-run ends the whole job with a non-zero exit that names the rank;
//   - what does not run on several ranks yet is refused with exit 2, naming the key.
#include <gtest/gtest.h>
#include <mpi.h>
#include <signal.h>

#include <dirent.h>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include "../coupling/spawn.hpp"
#include "fsi/case_file.hpp"
#include "mps/mpi_domain.hpp"
#include "mps/scene.hpp"
#include "mps/solver.hpp"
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

TEST(FluidRanks, OneRankUnderMpirunIsTheRunAloneAndRanksTakeThreads) {
  // mpirun -n 1 fluid_mps: MPI initialised, but the executable decomposes only for two ranks or
  // more (fluid_mps/src/main.cc: `if (ranks > 1)`, no MpiDomain, no RankCrew), so this run and
  // the run alone take the same solver path and must agree bit for bit: what it checks is that
  // being started by mpirun (MPI_Init, the launcher's environment) changes nothing. The
  // decomposition's own one-rank path is OneRankDecompositionIsTheRunAlone below. 2 ranks x 2
  // OpenMP threads (hybrid): as 2 ranks x 1 thread, within the same bounds as above against the
  // run alone.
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

// The decomposition on one rank, in-process: this binary again under `mpirun -n 1`, running
// only the disabled test below (the executable does not take this path on one rank: it builds
// its MpiDomain only for two ranks or more, and no key or option asks for it, see above). A
// one-rank MpiDomain is the decomposed path with nothing to exchange: its distributions (which put
// the rows in its own bucket order, not the solver's), halo refreshes, Allreduce minima and sums of
// the step and of the Eq. 41 forces, gather and restore. So the decomposed solver must step the dam
// break as the solver alone does, up to the order of summation, within test_fluid_mpi_domain's
// bounds for 2 and 3 ranks.
TEST(FluidRanks, OneRankDecompositionIsTheRunAlone) {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  ASSERT_GT(n, 0);
  self[n] = 0;
  const std::string dir = out_dir("ranks_domain_1");
  auto p = start(
      {"/usr/bin/mpirun", "-n", "1", "--oversubscribe", self, "--gtest_also_run_disabled_tests",
       "--gtest_color=no", "--gtest_filter=FluidRanksOneRank.DISABLED_DecomposedStepsAsAlone"},
      dir + ".log");
  ASSERT_EQ(wait(p, 300), 0) << slurp(dir + ".log");
  // The filter matched and the test ran (a filter that matches nothing passes too).
  EXPECT_NE(slurp(dir + ".log").find("[  PASSED  ] 1 test"), std::string::npos)
      << slurp(dir + ".log");
}

// Run by OneRankDecompositionIsTheRunAlone under mpirun -n 1 only (MPI initialised here, once
// per process: the rest of this binary starts processes and must not be an MPI process).
TEST(FluidRanksOneRank, DISABLED_DecomposedStepsAsAlone) {
  ASSERT_NE(std::getenv("OMPI_COMM_WORLD_SIZE"), nullptr) << "run under mpirun -n 1";
  MPI_Init(nullptr, nullptr);
  int size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  EXPECT_EQ(size, 1);
  {
    const auto cf = fsi::CaseFile::load(kCase, {"coarsen=2"});
    auto alone = mps::build_scene(cf);
    auto split = mps::build_scene(cf);
    mps::Solver& a = *alone.solver;
    mps::Solver& s = *split.solver;
    const std::size_t rows = s.particles().size();
    mps::MpiDomain d(MPI_COMM_WORLD, s);
    // 200 steps, as test_fluid_mpi_domain (its bounds are for 200 steps of this scene).
    for (int step = 0; step < 200; ++step) {
      a.step();
      s.step();
      ASSERT_NEAR(s.last_dt(), a.last_dt(), 1e-9 * a.last_dt()) << "step " << step;
    }
    // The decomposed path ran: every row owned, no halo, nothing migrated.
    EXPECT_GE(d.distributions(), 1);
    EXPECT_EQ(d.owned(), rows);
    EXPECT_EQ(d.halo_rows(), 0u);
    EXPECT_EQ(d.migrated(), 0);
    for (std::size_t w = 0; w < a.walls().size(); ++w) {
      const auto fa = a.wall_force(static_cast<int>(w)), fs = s.wall_force(static_cast<int>(w));
      const double scale = std::max(1.0, std::hypot(fa[0], fa[1], fa[2]));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(fs[k], fa[k], 1e-9 * scale) << a.walls()[w].name << " component " << k;
    }
    d.gather(s);
    const auto& pa = a.particles();
    const auto& ps = s.particles();
    ASSERT_EQ(ps.size(), pa.size());
    std::map<std::int64_t, std::size_t> row;
    for (std::size_t i = 0; i < pa.size(); ++i) row[pa.id[i]] = i;
    ASSERT_EQ(row.size(), pa.size());
    double dx = 0.0, dv = 0.0, dp = 0.0, pmax = 0.0, vmax = 0.0;
    for (std::size_t k = 0; k < ps.size(); ++k) {
      const std::size_t i = row.at(ps.id[k]);
      dx = std::max({dx, std::fabs(ps.x[k] - pa.x[i]), std::fabs(ps.z[k] - pa.z[i])});
      dv = std::max({dv, std::fabs(ps.vx[k] - pa.vx[i]), std::fabs(ps.vz[k] - pa.vz[i])});
      dp = std::max(dp, std::fabs(ps.p[k] - pa.p[i]));
      pmax = std::max(pmax, std::fabs(pa.p[i]));
      vmax = std::max(vmax, std::hypot(pa.vx[i], pa.vz[i]));
    }
    std::printf(
        "one rank, 200 steps: %lld distributions, max |dx| %.3g m, |dv| %.3g m/s, "
        "|dP| %.3g Pa (of %.3g)\n",
        static_cast<long long>(d.distributions()), dx, dv, dp, pmax);
    EXPECT_LT(dx, 1e-9);
    EXPECT_LT(dv, 1e-6);
    EXPECT_LT(dp, 1e-6 * pmax);
    // Not bit for bit: the two runs sum in different row orders (measured: |dx| 1.7e-16 m,
    // |dP| 9e-10 Pa), which is what shows that the decomposed path, not the solver's own, ran.
    EXPECT_GT(dx + dv + dp, 0.0) << "bit for bit: the domain's row order was not used";
    EXPECT_GT(vmax, 0.3) << "m/s: the comparison is over a flow, not water at rest";
    d.restore(s);
  }
  MPI_Finalize();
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
