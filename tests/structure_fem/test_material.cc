// Materials: stress is the derivative of the stored energy, the tangent the derivative of the
// stress (so Newton converges quadratically), and St. Venant-Kirchhoff is frame-indifferent
// where the small-strain model is not.
#include "structure_fem/material.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fsi/error.hpp"

using namespace fsi::fem;

namespace {
const double kH[9] = {0.03, -0.12, 0.05, 0.20, -0.04, 0.07, -0.06, 0.11, 0.09};

void expect_stress_is_energy_gradient(const Material& m) {
  double P[9];
  m.first_piola(kH, P);
  for (int k = 0; k < 9; ++k) {
    double hp[9], hm[9];
    std::copy(kH, kH + 9, hp);
    std::copy(kH, kH + 9, hm);
    const double e = 1e-6;
    hp[k] += e;
    hm[k] -= e;
    const double fd = (m.energy_density(hp) - m.energy_density(hm)) / (2 * e);
    EXPECT_NEAR(P[k], fd, 1e-6 * m.youngs_modulus()) << m.name() << " component " << k;
  }
}

void expect_tangent_is_stress_derivative(const Material& m) {
  double A[81];
  m.tangent(kH, A);
  for (int l = 0; l < 9; ++l) {
    double hp[9], hm[9], Pp[9], Pm[9];
    std::copy(kH, kH + 9, hp);
    std::copy(kH, kH + 9, hm);
    const double e = 1e-6;
    hp[l] += e;
    hm[l] -= e;
    m.first_piola(hp, Pp);
    m.first_piola(hm, Pm);
    for (int k = 0; k < 9; ++k)
      EXPECT_NEAR(A[k * 9 + l], (Pp[k] - Pm[k]) / (2 * e), 1e-6 * m.youngs_modulus())
          << m.name() << " dP" << k << "/dH" << l;
  }
}
}  // namespace

TEST(Material, StressIsTheEnergyGradient) {
  expect_stress_is_energy_gradient(LinearElastic(2e6, 0.3));
  expect_stress_is_energy_gradient(SaintVenantKirchhoff(2e6, 0.3));
}

TEST(Material, TangentIsTheStressDerivative) {
  expect_tangent_is_stress_derivative(LinearElastic(2e6, 0.3));
  expect_tangent_is_stress_derivative(SaintVenantKirchhoff(2e6, 0.3));
}

TEST(Material, UniaxialStressWithZeroPoissonRatioIsHooke) {
  SaintVenantKirchhoff svk(1e6, 0.0);
  LinearElastic lin(1e6, 0.0);
  const double eps = 1e-5;
  const double H[9] = {eps, 0, 0, 0, 0, 0, 0, 0, 0};
  double P[9];
  lin.first_piola(H, P);
  EXPECT_DOUBLE_EQ(P[0], 1e6 * eps);
  svk.first_piola(H, P);
  EXPECT_NEAR(P[0], 1e6 * eps, 1e6 * eps * 2e-5);  // S = E (eps + eps^2/2), P = (1+eps) S
}

TEST(Material, RigidRotationIsStressFreeOnlyForStVenantKirchhoff) {
  // 60 degrees about z: H = R - I.
  const double c = std::cos(M_PI / 3), s = std::sin(M_PI / 3);
  const double H[9] = {c - 1, -s, 0, s, c - 1, 0, 0, 0, 0};
  SaintVenantKirchhoff svk(1e6, 0.3);
  LinearElastic lin(1e6, 0.3);
  double P[9];
  svk.first_piola(H, P);
  for (double p : P) EXPECT_NEAR(p, 0.0, 1e-9);
  EXPECT_NEAR(svk.energy_density(H), 0.0, 1e-9);
  lin.first_piola(H, P);
  EXPECT_GT(std::abs(P[0]), 0.1 * 1e6);  // spurious stress of the small-strain model
}

TEST(Material, SelectedByNameAndRejectsNonPhysicalConstants) {
  EXPECT_EQ(make_material("linear_elastic", 1e6, 0.2)->name(), "linear_elastic");
  EXPECT_EQ(make_material("saint_venant_kirchhoff", 1e6, 0.2)->name(), "saint_venant_kirchhoff");
  EXPECT_THROW(make_material("neo_hooke", 1e6, 0.2), fsi::InputError);
  EXPECT_THROW(make_material("linear_elastic", 0.0, 0.2), fsi::InputError);
  EXPECT_THROW(make_material("linear_elastic", 1e6, 0.5), fsi::InputError);
  const auto m = make_material("linear_elastic", 1e6, 0.25);
  EXPECT_NEAR(m->lambda(), 4e5, 1e-6);
  EXPECT_NEAR(m->mu(), 4e5, 1e-6);
}
