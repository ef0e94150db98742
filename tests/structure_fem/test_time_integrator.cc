// Central difference on small systems with known answers.
#include "structure_fem/time_integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fsi/error.hpp"

using namespace fsi::fem;

namespace {
// A chain of n unit masses and springs k, fixed at one end.
struct Chain : DynamicSystem {
  std::vector<double> minv;
  double k;
  Chain(int n, double k_) : minv(n, 1.0), k(k_) {}
  const std::vector<double>& inverse_mass() const override { return minv; }
  void apply_k(const double* u, double* f) const {
    const int n = int(minv.size());
    for (int i = 0; i < n; ++i) {
      const double left = i == 0 ? 0.0 : u[i - 1];
      const double right = i + 1 < n ? u[i + 1] : u[i];
      f[i] = k * (2 * u[i] - left - right);
    }
  }
  void net_force(const double* u, const double*, double* f) override {
    apply_k(u, f);
    for (std::size_t i = 0; i < minv.size(); ++i) f[i] = -f[i];
  }
};
}  // namespace

TEST(CentralDifference, OscillatorPeriodAndEnergyAreSecondOrderAccurate) {
  Chain one(1, 4.0);  // single mass between fixed end and free end: omega = 2 (k = 4, m = 1)
  CentralDifference cd;
  DynamicState s{{1.0}, {0.0}, {}};
  cd.initialize(one, s);
  const double omega = 2.0, dt = 0.01;
  double t = 0, e_max_err = 0;
  int crossings = 0;
  double prev = s.u[0], t_first = 0, t_last = 0;
  while (t < 20) {
    cd.step(one, s, dt);
    t += dt;
    const double e = 0.5 * s.v[0] * s.v[0] + 0.5 * 4.0 * s.u[0] * s.u[0];
    e_max_err = std::max(e_max_err, std::abs(e - 2.0) / 2.0);
    if (prev < 0 && s.u[0] >= 0) {
      const double tc = t - dt * s.u[0] / (s.u[0] - prev);
      if (crossings == 0) t_first = tc;
      t_last = tc;
      ++crossings;
    }
    prev = s.u[0];
  }
  const double period = (t_last - t_first) / (crossings - 1);
  EXPECT_NEAR(period, 2 * M_PI / omega, 2 * M_PI / omega * 1e-4);  // error (omega dt)^2 / 24
  EXPECT_LT(e_max_err, 1e-3);                                      // bounded, no drift
}

TEST(CentralDifference, PowerIterationFindsTheLargestFrequencyOfAChain) {
  const int n = 40;
  Chain chain(n, 1.0);
  const double omega =
      estimate_max_omega([&](const double* x, double* y) { chain.apply_k(x, y); }, chain.minv, 400);
  // Fixed-free chain: omega_j = 2 sin((2j-1) pi / (2(2n+1))), largest j = n.
  const double exact = 2 * std::sin((2 * n - 1) * M_PI / (2 * (2 * n + 1)));
  EXPECT_LE(omega, exact * (1 + 1e-12));
  EXPECT_GT(omega, 0.99 * exact);
}

TEST(CentralDifference, UnstableAboveTheCriticalStepStableBelow) {
  Chain one(1, 4.0);
  const double dt_crit = critical_time_step(2.0, 0.0);
  EXPECT_DOUBLE_EQ(dt_crit, 1.0);
  for (double factor : {0.98, 1.02}) {
    CentralDifference cd;
    DynamicState s{{1.0}, {0.0}, {}};
    cd.initialize(one, s);
    for (int i = 0; i < 2000; ++i) cd.step(one, s, factor * dt_crit);
    if (factor < 1)
      EXPECT_LT(std::abs(s.u[0]), 10.0);
    else
      EXPECT_FALSE(std::abs(s.u[0]) < 1e6);  // grows without bound (or overflows)
  }
  // Stiffness-proportional damping shortens the critical step.
  EXPECT_LT(critical_time_step(2.0, 0.1), dt_crit);
}

TEST(CentralDifference, SelectedByName) {
  EXPECT_EQ(make_time_integrator("central_difference")->name(), "central_difference");
  EXPECT_THROW(make_time_integrator("leapfrogg"), fsi::InputError);
}
