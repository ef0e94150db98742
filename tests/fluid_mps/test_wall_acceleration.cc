// The wall pressure of an accelerating wall: fluid moving with a wall that accelerates at a_c is
// in equilibrium under the effective gravity g - a_c, so the extrapolated P_c (the "hydrostatic"
// and "mirror" wall pressures, SolverParams::wall_acceleration) uses g - a_c. The equivalence
// principle makes that testable exactly: a still body under gravity g and a body accelerating
// at -g without gravity give the fluid the same wall pressure gradient.
#include <gtest/gtest.h>

#include <cmath>

#include "mps/hex_body.hpp"
#include "mps/solver.hpp"

using namespace mps;

namespace {
struct Scene {
  Solver s;
  int body;
};

// A block of water, slightly compressed so that its interior pressure is positive, around a
// hexahedral body; no static walls (they would see g alone).
Scene make(const Vec3& g, bool wall_acceleration, SolverParams::WallPressure mode) {
  Particles p;
  const double l = 0.02, a = 0.99 * l;
  const std::array<double, 3> lo{0.08, 0.08, 0.08}, size{0.08, 0.06, 0.06};
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 11; ++j)
      for (int k = 0; k < 11; ++k) {
        const double x = (i + 0.5) * a, y = (j + 0.5) * a, z = (k + 0.5) * a;
        const bool inside = x > lo[0] - 0.5 * l && x < lo[0] + size[0] + 0.5 * l &&
                            y > lo[1] - 0.5 * l && y < lo[1] + size[1] + 0.5 * l &&
                            z > lo[2] - 0.5 * l && z < lo[2] + size[2] + 0.5 * l;
        if (!inside) p.add(x, y, z, l);
      }
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.gravity = g;
  prm.wall_acceleration = wall_acceleration;
  prm.wall_pressure = mode;
  Scene st{Solver(prm, p, {}, GhostCells{}), -1};
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra(lo, size, {4, 3, 3}, nodes, hexes);
  std::vector<double> normals(hexes.size() / 8 * 3, 0.0);
  for (std::size_t c = 0; c < normals.size(); c += 3) normals[c + 2] = 1.0;
  st.body = st.s.add_hex_body("block", true, nodes, hexes, normals);
  return st;
}

struct Gradient {
  std::vector<double> x, y, z;
};

Gradient wall_gradient(Scene& st, const std::vector<double>& acc) {
  auto& b = st.s.body(st.body);
  const std::vector<double> x = b.positions(), v(x.size(), 0.0);
  st.s.set_body_state(st.body, x, v, acc);
  st.s.compute_number_density();
  Gradient g;
  st.s.pressure_gradient_pass(g.x, g.y, g.z);
  return g;
}

std::vector<double> uniform(std::size_t nodes, const Vec3& a) {
  std::vector<double> v(3 * nodes);
  for (std::size_t q = 0; q < v.size(); ++q) v[q] = a[q % 3];
  return v;
}

double max_diff(const Gradient& a, const Gradient& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.z.size(); ++i)
    d = std::max(
        {d, std::fabs(a.x[i] - b.x[i]), std::fabs(a.y[i] - b.y[i]), std::fabs(a.z[i] - b.z[i])});
  return d;
}

double max_abs(const Gradient& a) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.z.size(); ++i) d = std::max(d, std::fabs(a.z[i]));
  return d;
}
}  // namespace

class WallAcceleration : public ::testing::TestWithParam<SolverParams::WallPressure> {};

TEST_P(WallAcceleration, AStillWallUnderGravityEqualsAWallAcceleratingAgainstIt) {
  const Vec3 g{0.0, 0.0, -9.8}, none{0.0, 0.0, 0.0};
  Scene still = make(g, true, GetParam());
  Scene lift = make(none, true, GetParam());
  const std::size_t nodes = still.s.body(still.body).nodes();
  const Gradient a = wall_gradient(still, uniform(nodes, none));
  const Gradient b = wall_gradient(lift, uniform(nodes, {0.0, 0.0, 9.8}));
  ASSERT_GT(max_abs(a), 0.0);
  EXPECT_LE(max_diff(a, b), 1e-12 * max_abs(a));
  // Without the term the accelerating wall looks like a still one in zero gravity: the
  // gradient near the body changes by a visible amount.
  Scene off = make(none, false, GetParam());
  const Gradient c = wall_gradient(off, uniform(nodes, {0.0, 0.0, 9.8}));
  EXPECT_GT(max_diff(a, c), 1e-3 * max_abs(a));
}

INSTANTIATE_TEST_SUITE_P(Modes, WallAcceleration,
                         ::testing::Values(SolverParams::WallPressure::Hydrostatic,
                                           SolverParams::WallPressure::Mirror));
