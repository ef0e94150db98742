// The verification on the obstacle's dimensions (0.012 x 0.146 x 0.080 m, E = 1 MPa,
// nu = 0, rho = 2500 kg/m^3, base clamped), against beam theory:
//  - first bending frequency from a free vibration (Q2 within 2%; Q1 on the seed's 3 x 37 x 20
//    mesh reported, with its shear-locking error bounded);
//  - a small static tip load against P h^3 / (3 E I);
//  - large deflection (St. Venant-Kirchhoff) against the elastica, alpha = P L^2/(E I) = 1, 2;
//  - total energy over 10 periods of undamped free vibration.
// Meshes: with nu = 0 nothing varies across the width, so one cell spans it except on the
// seed's mesh; cells stay close to cubes in the x-z plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cantilever_case.hpp"
#include "fsi/case_file.hpp"
#include "structure_fem/beam_theory.hpp"
#include "structure_fem/elastic_body.hpp"
#include "structure_fem/frequency.hpp"

using fsi::CaseFile;
using fsi::fem::ElasticBody;
using namespace fem_test;

namespace {

ElasticBody make(const CaseOptions& o) {
  return ElasticBody(CaseFile::parse(cantilever_case(o), "case.toml"));
}

double EI() { return kE * kB * kS * kS * kS / 12; }

// Free vibration after the release of a small static bend; the tip's x displacement.
struct Vibration {
  double frequency = 0;
  int periods = 0;
  double max_energy_error = 0;
  long steps = 0;
};

Vibration free_vibration(const CaseOptions& o, int energy_every = 0) {
  auto b = make(o);
  std::vector<double> t, x;
  const double e0 = b.energies().balance();
  Vibration r;
  const double dt = b.stable_time_step();
  for (long k = 0; b.time() < o.end_time; ++k) {
    b.advance(dt);
    t.push_back(b.time());
    x.push_back(b.watch_displacements()[0]);
    if (energy_every > 0 && k % energy_every == 0)
      r.max_energy_error = std::max(r.max_energy_error, std::abs(b.energies().balance() - e0) / e0);
  }
  const auto est = fsi::fem::crossing_frequency(t, x);
  r.frequency = est.frequency;
  r.periods = est.periods;
  r.steps = b.steps();
  return r;
}

}  // namespace

TEST(Verification, BeamReferences) {
  const auto b = beam();
  std::printf("[ reference ] Euler-Bernoulli f1 = %.4f Hz, Timoshenko f1 = %.4f Hz\n",
              fsi::fem::euler_bernoulli_frequency(b), fsi::fem::timoshenko_frequency(b));
  EXPECT_NEAR(fsi::fem::euler_bernoulli_frequency(b), 6.058, 5e-4);
}

TEST(Verification, FirstFrequencyQ2WithinTwoPercentOfBeamTheory) {
  CaseOptions o;
  o.order = 2;
  o.nx = 2;
  o.nz = 10;
  o.preload = 0.05;  // tip bend ~0.4 mm: linear regime
  o.load_steps = 1;
  o.end_time = 0.7;
  const auto r = free_vibration(o);
  const double f_t = fsi::fem::timoshenko_frequency(beam());
  const double f_eb = fsi::fem::euler_bernoulli_frequency(beam());
  std::printf(
      "[ measured  ] Q2 2x1x10: f1 = %.4f Hz over %d periods, %+.2f%% vs Timoshenko "
      "%.4f, %+.2f%% vs Euler-Bernoulli %.4f\n",
      r.frequency, r.periods, 100 * (r.frequency / f_t - 1), f_t, 100 * (r.frequency / f_eb - 1),
      f_eb);
  ASSERT_GE(r.periods, 3);
  EXPECT_NEAR(r.frequency / f_t, 1.0, 0.02);
  EXPECT_NEAR(r.frequency / f_eb, 1.0, 0.02);
}

TEST(Verification, FirstFrequencyQ1OnTheSeedMeshReportsItsLockingError) {
  // The seed's 3 x 37 x 20 trilinear mesh: fully integrated Q1 is too stiff in bending (shear
  // locking), so it overestimates f1. Bounded here so that a regression shows.
  CaseOptions o;
  o.order = 1;
  o.nx = 3;
  o.ny = 37;
  o.nz = 20;
  o.preload = 0.05;
  o.load_steps = 1;
  o.end_time = 0.7;
  const auto r = free_vibration(o);
  const double f_t = fsi::fem::timoshenko_frequency(beam());
  std::printf(
      "[ measured  ] Q1 3x37x20 (seed): f1 = %.4f Hz over %d periods, %+.2f%% vs "
      "Timoshenko, %+.2f%% vs Euler-Bernoulli; %ld steps\n",
      r.frequency, r.periods, 100 * (r.frequency / f_t - 1),
      100 * (r.frequency / fsi::fem::euler_bernoulli_frequency(beam()) - 1), r.steps);
  ASSERT_GE(r.periods, 3);
  EXPECT_GT(r.frequency, f_t);         // locking stiffens
  EXPECT_LT(r.frequency / f_t, 1.05);  // but by a few percent only at this aspect ratio
}

TEST(Verification, StaticTipLoadWithinTwoPercentOfBeamTheory) {
  CaseOptions o;
  o.order = 2;
  o.nx = 2;
  o.nz = 10;
  o.material = "linear_elastic";
  o.analysis = "static";
  o.tip_force = 1e-3;  // tip deflection ~0.6% of h
  auto b = make(o);
  b.solve_static();
  const double d = b.watch_displacements()[0];
  const double d_eb = fsi::fem::euler_bernoulli_tip_deflection(beam(), o.tip_force);
  const double d_t = fsi::fem::timoshenko_tip_deflection(beam(), o.tip_force);
  std::printf(
      "[ measured  ] static tip load, Q2 linear: %.6e m, %+.2f%% vs P h^3/(3EI), "
      "%+.2f%% vs Timoshenko\n",
      d, 100 * (d / d_eb - 1), 100 * (d / d_t - 1));
  EXPECT_NEAR(d / d_eb, 1.0, 0.02);
  EXPECT_NEAR(d / d_t, 1.0, 0.01);
  // The same with St. Venant-Kirchhoff: at this load the two models agree.
  o.material = "saint_venant_kirchhoff";
  auto s = make(o);
  s.solve_static();
  EXPECT_NEAR(s.watch_displacements()[0] / d, 1.0, 0.005);
}

TEST(Verification, ElasticaLargeDeflectionWithStVenantKirchhoff) {
  // Bisshopp & Drucker (1945), dead transverse tip load: tip deflection / L.
  const double alphas[2] = {1.0, 2.0}, expected[2] = {0.3017, 0.4935};
  for (int k = 0; k < 2; ++k) {
    CaseOptions o;
    o.order = 2;
    o.nx = 2;
    o.nz = 12;
    o.analysis = "static";
    o.load_steps = 8;
    o.tip_force = alphas[k] * EI() / (kH * kH);
    auto svk = make(o);
    svk.solve_static();
    const double d = svk.watch_displacements()[0] / kH;
    o.material = "linear_elastic";
    auto lin = make(o);
    lin.solve_static();
    const double dl = lin.watch_displacements()[0] / kH;
    std::printf(
        "[ measured  ] elastica alpha = %.0f: SVK %.4f (%+.2f%%), linear %.4f (%+.1f%%), "
        "elastica %.4f\n",
        alphas[k], d, 100 * (d / expected[k] - 1), dl, 100 * (dl / expected[k] - 1), expected[k]);
    EXPECT_NEAR(d / expected[k], 1.0, 0.02);
    EXPECT_GT(std::abs(dl / expected[k] - 1), 0.08);  // the small-strain model visibly misses it
  }
}

TEST(Verification, ElasticaErrorIsTheStubbyBeamsShearAndShrinksWhenSlender) {
  // The elastica is an inextensible, shear-rigid line. The obstacle (h/s = 6.7) adds shear
  // deflection (+1.3% in the linear range); a beam three times slenderer comes closer.
  CaseOptions o;
  o.order = 2;
  o.nx = 1;
  o.nz = 20;
  o.analysis = "static";
  o.load_steps = 8;
  const double s = kS / 3;
  const double ei = kE * kB * s * s * s / 12;
  o.tip_force = 2.0 * ei / (kH * kH);
  auto c =
      CaseFile::parse(cantilever_case(o), "case.toml",
                      {"structure.geometry.size=[" + std::to_string(s) + ", 0.146, 0.08]",
                       "structure.watch[0].point=[" + std::to_string(s / 2) + ", 0.073, 0.08]"});
  ElasticBody b(c);
  b.solve_static();
  const double d = b.watch_displacements()[0] / kH;
  std::printf("[ measured  ] elastica alpha = 2, h/s = 20: SVK %.4f (%+.2f%% vs 0.4935)\n", d,
              100 * (d / 0.4935 - 1));
  EXPECT_NEAR(d / 0.4935, 1.0, 0.01);
}

TEST(Verification, UndampedEnergyWithinOnePercentOverTenPeriods) {
  // A large swing (tip ~8% of h) so that St. Venant-Kirchhoff is in its nonlinear range.
  CaseOptions o;
  o.order = 1;
  o.nx = 3;
  o.nz = 20;
  o.preload = 1.0;
  o.load_steps = 4;
  o.end_time = 11.5 / 6.0;
  const auto r = free_vibration(o, 10);
  std::printf("[ measured  ] energy: max |E - E0| / E0 = %.2e over %d periods (%ld steps)\n",
              r.max_energy_error, r.periods, r.steps);
  EXPECT_GE(r.periods, 10);
  EXPECT_LT(r.max_energy_error, 0.01);
  // Under gravity the balance includes the work of the weight.
  o.gravity_z = -9.8;
  o.end_time = 3.0 / 6.0;
  const auto g = free_vibration(o, 10);
  std::printf("[ measured  ] energy with gravity: max |E - E0| / E0 = %.2e\n", g.max_energy_error);
  EXPECT_LT(g.max_energy_error, 0.01);
}

TEST(Verification, RayleighDampingDissipatesAndTheBalanceHolds) {
  CaseOptions o;
  o.order = 1;
  o.nx = 2;
  o.nz = 10;
  o.preload = 0.05;
  o.rayleigh_alpha = 2.0;  // 1/s: about 2.6% of critical at f1
  auto b = make(o);
  const double e0 = b.energies().balance();
  const double a0 = std::abs(b.watch_displacements()[0]);
  const double dt = b.stable_time_step();
  while (b.time() < 1.0) b.advance(dt);
  const auto e = b.energies();
  EXPECT_LT(e.kinetic + e.strain, 0.3 * e0);
  EXPECT_GT(e.damping_work, 0.6 * e0);
  EXPECT_NEAR(e.balance() / e0, 1.0, 0.01);
  EXPECT_LT(std::abs(b.watch_displacements()[0]), a0);
}
