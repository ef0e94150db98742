// structure_fem coupled to a fluid over ZeroMQ (issue 5, structure side): real processes over
// ipc://, `fsi run` with the stand-in fluid fsi_fluid_peer (FSI_FLUID_EXE) playing fluid_mps.
// The body is a small Q1 cantilever (the seed's obstacle, 2 x 1 x 8 cells), cheap enough that
// every run takes a second or two.
//   - conservation: per exchange, the total force the fluid sent is the total structure_fem
//     applied, to round-off, over the same windows (step, time, dt);
//   - physics through the coupling: with the fluid's "zero" force and a lateral gravity the tip
//     follows the uncoupled run of the same body (variable windows, subcycling, end time);
//     with the fluid's "spring" force (-k (x - x0) per interface node) the first frequency rises
//     as sqrt(1 + K_spring / K_beam) predicts (Rayleigh, in the static tip-load shape);
//   - failures: a killed fluid stops structure_fem at once, a silent (stopped) one after
//     coupling.peer_timeout, each with a message naming the fluid; bad input for a coupled run is
//     one line and exit status 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "cantilever_case.hpp"
#include "fsi/case_file.hpp"
#include "structure_fem/elastic_body.hpp"
#include "test_support.hpp"  // tests/coupling: processes, CSV and JSON helpers

using namespace fsi::test;
using fem_test::CaseOptions;

namespace {

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// Short timeouts so that the failure tests end quickly.
constexpr double kPeerTimeout = 2.0;

CaseOptions small_beam(double end_time) {
  CaseOptions o;
  o.order = 1;
  o.nx = 2, o.ny = 1, o.nz = 8;
  o.end_time = end_time;
  o.extra = "solver = \"fem\"";  // what `fsi run` chooses the executable by
  return o;
}

// The cantilever case plus what a coupled scene has: [fluid] (so that `fsi run` starts a
// fluid), [coupling] and [output].
std::string write_case(const std::string& dir, const CaseOptions& o, int exchange_every) {
  const std::string path = dir + "/case.toml";
  std::ofstream c(path);
  c << fem_test::cantilever_case(o) << "[fluid]\n"
    << "[coupling]\nexchange_every = " << exchange_every
    << "\nheartbeat_interval = 0.2\npeer_timeout = " << kPeerTimeout
    << "\nconnect_timeout = 10.0\nstep_timeout = 30.0\n"
    << "[output]\ninterval = 0.0\ntimeseries_interval = 0.0\n";
  return path;
}

Process fsi_run(const std::string& case_path, const std::string& out, const std::string& peer_args,
                const std::vector<std::string>& sets = {}) {
  setenv("FSI_FLUID_EXE", bin("fsi_fluid_peer").c_str(), 1);
  setenv("FSI_FLUID_ARGS", peer_args.c_str(), 1);
  std::vector<std::string> a = {bin("fsi"), "run", case_path, "--out", out};
  for (const auto& s : sets) a.push_back("--set"), a.push_back(s);
  Process p = start(a, out + ".log");
  unsetenv("FSI_FLUID_EXE");
  unsetenv("FSI_FLUID_ARGS");
  return p;
}

Process structure_alone(const std::string& case_path, const std::string& out,
                        const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a = {bin("structure_fem"), case_path, "--out", out};
  for (const auto& e : extra) a.push_back(e);
  return start(a, out + ".log");
}

// Column `name` of a CSV file with a header.
std::vector<double> column(const std::string& path, const std::string& name) {
  const auto ls = lines(path);
  std::vector<double> out;
  if (ls.empty()) return out;
  const auto head = split(ls[0]);
  std::size_t k = 0;
  while (k < head.size() && head[k] != name) ++k;
  if (k == head.size()) return out;
  for (std::size_t i = 1; i < ls.size(); ++i)
    out.push_back(std::strtod(split(ls[i])[k].c_str(), nullptr));
  return out;
}

}  // namespace

TEST(CoupledFem, TheForceTheFluidSentIsTheForceTheStructureApplied) {
  const std::string dir = out_dir("fem_conservation");
  const double end = 0.1;
  const std::string cs = write_case(dir, small_beam(end), 3);  // 3 fluid steps per window
  Process p = fsi_run(cs, dir + "/run", "--force random --scale 0.01 --seed 7");
  ASSERT_EQ(wait(p, 60), 0) << slurp(p.log);
  EXPECT_TRUE(contains(slurp(p.log), "[structure] structure_fem: coupled with fsi_fluid_peer"))
      << slurp(p.log);
  const auto sent = csv(dir + "/run/fluid/forces_sent.csv");  // step,t,dt,fluid_steps,Fx,Fy,Fz
  const auto applied =
      csv(dir + "/run/structure/coupling_forces.csv");  // step,t,dt,fluid_steps,substeps,F
  ASSERT_GT(sent.size(), 20u);
  ASSERT_EQ(sent.size(), applied.size());
  const std::string s = slurp(dir + "/run/structure/summary.json");
  const double nodes = json_number(s, "interface_nodes");
  ASSERT_GT(nodes, 8);
  const double round_off = 1e-14 * 0.01 * nodes;  // |F| <= scale x nodes
  double sum_dt = 0, largest = 0;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(sent[i][0], applied[i][0]);  // step
    EXPECT_EQ(sent[i][1], applied[i][1]);  // T^n, bit for bit
    EXPECT_EQ(sent[i][2], applied[i][2]);  // window length
    EXPECT_EQ(sent[i][3], applied[i][3]);  // fluid steps in it
    EXPECT_GE(applied[i][4], 1);           // structure substeps
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(sent[i][4 + d], applied[i][5 + d], round_off) << "exchange " << i;
      largest = std::max(largest, std::abs(applied[i][5 + d]));
    }
    sum_dt += applied[i][2];
  }
  EXPECT_GT(largest, 1e-3);  // the forces were not all zero
  EXPECT_NEAR(sum_dt, end, 1e-12);
  EXPECT_DOUBLE_EQ(json_number(s, "end_time_reached"), end);
  EXPECT_EQ(json_number(s, "exchanges"), double(applied.size()));
  // The window is longer than the structure's stable step: it subcycled.
  EXPECT_GT(json_number(s, "steps"), double(applied.size()));
  // timeseries.csv: the initial state and one row per exchange.
  EXPECT_EQ(csv(dir + "/run/structure/timeseries.csv").size(), applied.size() + 1);
}

TEST(CoupledFem, ZeroFluidForceUnderGravityFollowsTheUncoupledRun) {
  const std::string dir = out_dir("fem_gravity");
  const double end = 0.2;  // about one period of the first mode of this mesh
  const std::string cs = write_case(dir, small_beam(end), 2);
  const std::vector<std::string> g = {"gravity=[-2.0,0.0,0.0]"};  // sideways: it bends
  // Variable windows (jitter 0.3), two fluid steps each, 1 ms nominal: 5 to 7 substeps each.
  Process coupled = fsi_run(cs, dir + "/coupled", "--force zero --dt 1e-3 --jitter 0.3", g);
  ASSERT_EQ(wait(coupled, 60), 0) << slurp(coupled.log);
  Process alone = structure_alone(cs, dir + "/alone", {"--set", g[0]});
  ASSERT_EQ(wait(alone, 60), 0) << slurp(alone.log);

  const auto tc = column(dir + "/coupled/structure/timeseries.csv", "t");
  const auto uc = column(dir + "/coupled/structure/timeseries.csv", "tip_ux");
  const auto ta = column(dir + "/alone/timeseries.csv", "t");
  const auto ua = column(dir + "/alone/timeseries.csv", "tip_ux");
  ASSERT_GT(tc.size(), 50u);
  ASSERT_GT(ta.size(), 50u);
  EXPECT_NEAR(tc.back(), end, 1e-9);
  EXPECT_NEAR(ta.back(), end, 1e-9);
  // The uncoupled history, linearly interpolated at the coupled run's exchange times.
  double swing = 0, worst = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < tc.size(); ++i) {
    while (j + 2 < ta.size() && ta[j + 1] < tc[i]) ++j;
    const double w = (tc[i] - ta[j]) / (ta[j + 1] - ta[j]);
    const double u = ua[j] + std::clamp(w, 0.0, 1.0) * (ua[j + 1] - ua[j]);
    worst = std::max(worst, std::abs(uc[i] - u));
    swing = std::max(swing, std::abs(u));
  }
  std::printf(
      "zero fluid force, lateral gravity: max |tip_ux| %.6e m, max coupled - uncoupled "
      "%.3e m (%.2e of it), final %.9e vs %.9e m\n",
      swing, worst, worst / swing, uc.back(), ua.back());
  EXPECT_GT(swing, 1e-4);  // the load bent it (about twice the static sag at the peak)
  EXPECT_LT(worst, 2e-3 * swing);
  EXPECT_NEAR(uc.back(), ua.back(), 2e-3 * swing);
}

TEST(CoupledFem, FluidSpringsOnTheTipRaiseTheFrequencyAsRayleighPredicts) {
  // The fluid's "spring" model puts -k (x - x0) on every interface node (the cells under the
  // top face z+). Rayleigh quotient in the static tip-load shape phi (phi_tip = 1):
  //   omega^2 = (K_tip + k sum |phi_i|^2) / m_eff,
  // so f_coupled / f_alone = sqrt(1 + k sum |phi_i|^2 / K_tip), with K_tip and phi from a
  // static solve of the same mesh (in process) and f_alone from the uncoupled free vibration.
  CaseOptions o = small_beam(0.5);
  o.material = "linear_elastic";
  o.wetted = "[\"z+\"]";
  CaseOptions st = o;
  st.analysis = "static";
  st.tip_force = 0.01;  // N
  st.load_steps = 1;
  fsi::fem::ElasticBody stat(fsi::CaseFile::parse(fem_test::cantilever_case(st), "static.toml"));
  stat.solve_static();
  const double u_tip = stat.watch_displacements()[0];
  ASSERT_GT(u_tip, 0);
  const double k_tip = st.tip_force / u_tip;
  double phi2 = 0;
  for (std::uint32_t n : stat.interface_fe_nodes())
    for (int d = 0; d < 3; ++d) phi2 += std::pow(stat.displacement()[3 * n + d] / u_tip, 2);
  ASSERT_GT(phi2, 1.0);
  const double ratio = 0.5;  // springs half as stiff as the beam at its tip
  const double k = ratio * k_tip / phi2;

  const std::string dir = out_dir("fem_spring");
  o.preload = 0.01;  // bent at t = 0, then free
  const std::string cs = write_case(dir, o, 1);
  Process alone = structure_alone(cs, dir + "/alone");
  char args[128];
  std::snprintf(args, sizeof args, "--force spring --scale %.17g --dt 5e-4 --jitter 0.2", k);
  Process coupled = fsi_run(cs, dir + "/coupled", args);
  ASSERT_EQ(wait(alone, 60), 0) << slurp(alone.log);
  ASSERT_EQ(wait(coupled, 60), 0) << slurp(coupled.log);
  const std::string sa = slurp(dir + "/alone/summary.json");
  const std::string sc = slurp(dir + "/coupled/structure/summary.json");
  const double f0 = json_number(sa, "first_frequency_hz");
  const double f1 = json_number(sc, "first_frequency_hz");
  ASSERT_TRUE(f0 > 0 && f1 > 0) << sa << sc;
  const double predicted = f0 * std::sqrt(1 + ratio);
  std::printf(
      "fluid springs k = %.4g N/m per node (%g nodes, sum|phi|^2 = %.4f, K_tip = %.4g "
      "N/m): f alone %.4f Hz, coupled %.4f Hz, Rayleigh %.4f Hz (%+.2f%%)\n",
      k, json_number(sc, "interface_nodes"), phi2, k_tip, f0, f1, predicted,
      100 * (f1 / predicted - 1));
  EXPECT_GE(json_number(sc, "frequency_periods"), 3);
  EXPECT_NEAR(f1 / predicted, 1.0, 0.01);
}

TEST(CoupledFem, KillingTheFluidStopsStructureFemWithinTheTimeout) {
  const std::string dir = out_dir("fem_kill");
  const std::string cs = write_case(dir, small_beam(1000.0), 1);
  const std::string ep = ipc_endpoint("femkill");
  Process fluid = start({bin("fsi_fluid_peer"), cs, "--out", dir + "/fluid", "--endpoint", ep,
                         "--force", "random", "--scale", "0.01", "--work", "0.002"},
                        dir + "/fluid.log");
  Process structure = structure_alone(cs, dir + "/structure", {"--endpoint", ep});
  // Running and exchanging: wait for rows to appear.
  const double t_start = now_s();
  while (csv(dir + "/structure/coupling_forces.csv").size() < 20 && now_s() - t_start < 20)
    sleep_s(0.1);
  ASSERT_EQ(waitpid(structure.pid, nullptr, WNOHANG), 0) << slurp(structure.log);
  ASSERT_GE(csv(dir + "/structure/coupling_forces.csv").size(), 20u) << slurp(structure.log);
  const double t0 = now_s();
  kill(fluid.pid, SIGKILL);
  wait(fluid, 5);
  EXPECT_EQ(wait(structure, 15), 1) << slurp(structure.log);
  EXPECT_LT(structure.exited_at - t0, kPeerTimeout + 1.5);
  const std::string log = slurp(structure.log);
  EXPECT_TRUE(contains(log, "structure_fem: error: connection to fluid closed without a goodbye") ||
              contains(log, "structure_fem: error: fluid silent"))
      << log;
  // What was written so far stays readable.
  EXPECT_GE(csv(dir + "/structure/timeseries.csv").size(), 20u);
  EXPECT_GE(csv(dir + "/structure/coupling_forces.csv").size(), 20u);
}

TEST(CoupledFem, ASilentFluidStopsStructureFemAfterThePeerTimeout) {
  // SIGSTOP: the fluid lives but sends nothing, not even heartbeats; only the timeout tells.
  const std::string dir = out_dir("fem_silent");
  const std::string cs = write_case(dir, small_beam(1000.0), 1);
  const std::string ep = ipc_endpoint("femsilent");
  Process fluid = start({bin("fsi_fluid_peer"), cs, "--out", dir + "/fluid", "--endpoint", ep,
                         "--force", "zero", "--work", "0.002"},
                        dir + "/fluid.log");
  Process structure = structure_alone(cs, dir + "/structure", {"--endpoint", ep});
  const double t_start = now_s();
  while (csv(dir + "/structure/coupling_forces.csv").size() < 20 && now_s() - t_start < 20)
    sleep_s(0.1);
  ASSERT_GE(csv(dir + "/structure/coupling_forces.csv").size(), 20u) << slurp(structure.log);
  const double t0 = now_s();
  kill(fluid.pid, SIGSTOP);
  EXPECT_EQ(wait(structure, 15), 1) << slurp(structure.log);
  kill(fluid.pid, SIGKILL);
  wait(fluid, 5);
  const double took = structure.exited_at - t0;
  EXPECT_GT(took, kPeerTimeout - 0.3);  // not before the timeout: a live peer is not dropped
  EXPECT_LT(took, kPeerTimeout + 1.5);
  const std::string log = slurp(structure.log);
  EXPECT_TRUE(contains(log, "structure_fem: error: fluid silent for")) << log;
  EXPECT_TRUE(contains(log, "coupling.peer_timeout = 2 s")) << log;
}

TEST(CoupledFem, BadInputForACoupledRunIsOneLineAndStatus2) {
  const std::string dir = out_dir("fem_bad");
  const std::string cs = write_case(dir, small_beam(0.1), 1);
  struct Bad {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Bad> bad = {
      {{"--endpoint", ipc_endpoint("fembad"), "--set", "structure.analysis=\"static\""},
       "structure.analysis"},
      {{"--endpoint", ipc_endpoint("fembad"), "--set", "structure.wetted=[]"}, "structure.wetted"},
      {{"--endpoint", "udp://x:1"}, "--endpoint"},
      {{"--endpoint", ipc_endpoint("fembad"), "--set", "coupling.peer_timeout=-1.0"},
       "coupling.peer_timeout"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    Process p = structure_alone(cs, dir + "/out" + std::to_string(i), bad[i].args);
    EXPECT_EQ(wait(p, 30), 2) << slurp(p.log);
    const std::string log = slurp(p.log);
    EXPECT_TRUE(contains(log, "structure_fem: error: ")) << log;
    EXPECT_TRUE(contains(log, bad[i].says)) << log;
  }
}
