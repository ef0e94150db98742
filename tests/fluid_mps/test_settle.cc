// Settling (SolverParams::settle_time, settle_damping): before settle_time the velocities decay
// as dv/dt = -zeta(t) v, zeta(t) = zeta_0 (1 + cos(pi t / T)) / 2, so a particle with nothing
// else acting on it keeps v_0 exp(-zeta_0 T / 2) after T, and nothing changes after T.
#include <gtest/gtest.h>

#include <cmath>

#include "mps/solver.hpp"

using namespace mps;

namespace {
Solver lone_particles(double settle_time, double settle_damping) {
  Particles p;
  p.add(0.0, 0.0, 0.0, 0.01);
  p.add(1.0, 0.0, 0.0, 0.01);  // far beyond r_e: no neighbours, no walls
  p.vx = {0.3, -0.1};
  p.vy = {0.0, 0.2};
  p.vz = {-0.4, 0.0};
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.viscosity = 0.0;
  prm.gravity = {0.0, 0.0, 0.0};
  prm.settle_time = settle_time;
  prm.settle_damping = settle_damping;
  return Solver(prm, p, {}, GhostCells{});
}

double speed(const Solver& s, std::size_t i) {
  const auto& p = s.particles();
  return std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
}
}  // namespace

TEST(Settle, VelocitiesDecayByTheIntegralOfTheDampingAndStayAfterwards) {
  const double T = 0.02, zeta0 = 100.0;
  Solver s = lone_particles(T, zeta0);
  const double v0 = speed(s, 0), v1 = speed(s, 1);
  while (s.time() < T) s.step(T - s.time());
  const double expected = std::exp(-0.5 * zeta0 * T);  // integral of zeta over [0, T]
  // One left-point factor per step: the error is O(zeta0 dt), dt ~ 1.9e-4 s here.
  EXPECT_NEAR(speed(s, 0) / v0, expected, 0.02 * expected);
  EXPECT_NEAR(speed(s, 1) / v1, expected, 0.02 * expected);
  EXPECT_DOUBLE_EQ(s.particles().vy[0], 0.0);  // the direction is kept
  const double after = speed(s, 0);
  for (int k = 0; k < 20; ++k) s.step();
  EXPECT_DOUBLE_EQ(speed(s, 0), after);  // off after T
}

TEST(Settle, OffByDefault) {
  Solver s = lone_particles(0.0, 0.0);
  const double v0 = speed(s, 0);
  for (int k = 0; k < 20; ++k) s.step();
  EXPECT_DOUBLE_EQ(speed(s, 0), v0);
}
