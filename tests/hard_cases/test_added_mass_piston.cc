// The added-mass piston (cases/added_mass_piston, issue 32): a piston of mass m on a spring under
// a water column of mass rho A L, run by `fsi run` as real processes, reported by
// scripts/piston_report.py (which finds the exact root of k - m w^2 = rho A c w tan(w L / c) by
// bisection). At 10 mm particles, cfl 0.2 (dt about 1e-4 s):
//  - mu = m / (rho A L) = 1: every scheme is stable; measured -0.27 % against the exact root.
//  - mu = 0.01: the staggered scheme is thrown apart within a tenth of a second (measured: a
//    particle leaves the domain at 0.054 s), the implicit scheme with IQN-ILS holds, measured
//    -0.51 % against the exact root with 1.14 passes per window.
// The bounds are issue 32's targets (1 % of the exact root, at most 5 passes per window on
// average at mu = 0.01), applied here at the coarser of the study's two spacings.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../coupling/test_support.hpp"

using namespace fsi::test;

namespace {

std::string piston_case() { return source("cases/added_mass_piston/piston_2d.toml"); }

// The piston's density and spring for mass ratio mu (m = rho_s 0.1 x 0.04 per metre of depth;
// k = (2 pi 2 Hz)^2 (m + 40 kg/m)), as scripts/piston_study.py sets them.
std::vector<std::string> mass_ratio(double mu) {
  const double m = 40.0 * mu, k = 157.91367041742973 * (m + 40.0);
  return {"structure.density=" + std::to_string(m / 0.004),
          "structure.stiffness=[0,0," + std::to_string(k) + "]"};
}

struct PistonRun {
  Process p;
  std::string dir;
};

PistonRun start_run(const std::string& name, std::vector<std::string> sets) {
  setenv("OMP_NUM_THREADS", "1", 0);
  const std::string dir = out_dir("hard_cases/" + name);
  std::vector<std::string> a = {bin("fsi"), "run", piston_case(), "--out", dir};
  for (const auto& s : sets) a.push_back("--set"), a.push_back(s);
  return {start(a, dir + ".log"), dir};
}

// The report's piston.json of a finished run (its exit status checked by the caller).
std::string report(const PistonRun& r) {
  const int rc = std::system(("/usr/bin/python3 " + source("scripts/piston_report.py") + " " +
                              r.dir + " > " + r.dir + ".report 2>&1")
                                 .c_str());
  EXPECT_EQ(rc, 0) << slurp(r.dir + ".report");
  return slurp(r.dir + "/piston.json");
}

bool is_true(const std::string& json, const std::string& key) {
  return json.find("\"" + key + "\": true") != std::string::npos;
}

TEST(AddedMassPiston, StaggeredBreaksAtMassRatioOneHundredthAndImplicitIqnIlsHolds) {
  auto stag_sets = mass_ratio(0.01);
  PistonRun stag = start_run("staggered_mu0.01", stag_sets);
  auto imp_sets = mass_ratio(0.01);
  imp_sets.push_back("coupling.scheme=implicit");
  imp_sets.push_back("coupling.acceleration=iqn-ils");
  PistonRun imp = start_run("iqn_mu0.01", imp_sets);

  // Staggered: a run-time failure (exit 1) long before the end, the summary saying why.
  EXPECT_EQ(wait(stag.p, 300), 1) << slurp(stag.dir + ".log");
  const std::string sj = report(stag);
  EXPECT_FALSE(is_true(sj, "stable")) << sj;
  EXPECT_LT(json_number(sj, "t_reached"), 0.3) << sj;  // measured 0.054 s
  EXPECT_NE(slurp(stag.dir + "/fluid/summary.json").find("failed"), std::string::npos);

  // Implicit, IQN-ILS: to the end, within 1 % of the exact root, at most 5 passes per window.
  EXPECT_EQ(wait(imp.p, 300), 0) << slurp(imp.dir + ".log");
  const std::string ij = report(imp);
  EXPECT_TRUE(is_true(ij, "stable")) << ij;
  EXPECT_NEAR(json_number(ij, "mu"), 0.01, 1e-9);
  EXPECT_LT(std::abs(json_number(ij, "frequency_error")), 0.01) << ij;  // measured -0.51 %
  EXPECT_LE(json_number(ij, "iterations_mean"), 5.0) << ij;             // measured 1.14
  EXPECT_EQ(json_number(ij, "windows_not_converged"), 0) << ij;
  EXPECT_LT(json_number(ij, "energy_growth"), 1.1) << ij;  // measured 0.92 (viscous decay)
}

TEST(AddedMassPiston, StaggeredAndAitkenMatchTheExactRootAtMassRatioOne) {
  PistonRun stag = start_run("staggered_mu1", mass_ratio(1.0));
  auto a_sets = mass_ratio(1.0);
  a_sets.push_back("coupling.scheme=implicit");
  a_sets.push_back("coupling.acceleration=aitken");
  PistonRun ait = start_run("aitken_mu1", a_sets);
  for (PistonRun* r : {&stag, &ait}) {
    EXPECT_EQ(wait(r->p, 300), 0) << slurp(r->dir + ".log");
    const std::string j = report(*r);
    EXPECT_TRUE(is_true(j, "stable")) << j;
    EXPECT_LT(std::abs(json_number(j, "frequency_error")), 0.01)
        << j;  // measured -0.27 % (staggered)
  }
  // The staggered run's summary says which scheme ran; the implicit one's iterations.
  EXPECT_NE(slurp(stag.dir + "/fluid/summary.json").find("\"scheme\": \"staggered\""),
            std::string::npos);
  EXPECT_GE(json_number(slurp(ait.dir + "/fluid/summary.json"), "iterations_mean"), 1.0);
}

}  // namespace

namespace {

TEST(AddedMassPiston, AWindowThatDoesNotConvergeStopsTheRunWhenAskedAndBadKeysAreInput) {
  // Constant relaxation (omega 0.5) diverges at mu = 0.001 (measured: the contraction factor
  // |1 - omega (1 + m_a / m)| > 1); with on_divergence = "stop" the first window that does not
  // converge in its 5 passes ends the run: exit 1, one line, summary.json saying why.
  auto sets = mass_ratio(0.001);
  for (const char* s : {"coupling.scheme=implicit", "coupling.acceleration=constant",
                        "coupling.max_iterations=5", "coupling.on_divergence=stop"})
    sets.push_back(s);
  PistonRun r = start_run("constant_mu0.001_stop", sets);
  EXPECT_EQ(wait(r.p, 120), 1) << slurp(r.dir + ".log");
  const std::string log = slurp(r.dir + ".log");
  EXPECT_NE(log.find("coupling window 0 (t = 0 s) did not converge in 5 passes"), std::string::npos)
      << log;
  EXPECT_NE(log.find("(coupling.on_divergence = \"stop\")"), std::string::npos) << log;
  const std::string summary = slurp(r.dir + "/fluid/summary.json");
  EXPECT_NE(summary.find("did not converge"), std::string::npos) << summary;

  // A bad implicit key: exit 2 before anything runs, the key named.
  PistonRun bad = start_run("bad_tolerance", {"coupling.scheme=implicit", "coupling.tolerance=0"});
  EXPECT_EQ(wait(bad.p, 60), 2) << slurp(bad.dir + ".log");
  EXPECT_NE(slurp(bad.dir + ".log").find("coupling.tolerance"), std::string::npos)
      << slurp(bad.dir + ".log");
}

}  // namespace
