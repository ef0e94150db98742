// The moving-wall API a coupling loop uses: hexahedra -> ghost cells, state updates, nodal forces.
#include "mps/hex_body.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "lattice_helpers.hpp"
#include "mps/shapes.hpp"
#include "mps/solver.hpp"

using namespace mps;

TEST(HexBody, CellsAreCentroidsVolumesAndMeanVelocities) {
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra({0.0, 0.0, 0.0}, {0.2, 0.1, 0.3}, {2, 1, 3}, nodes, hexes);
  HexBody b(nodes, hexes);
  ASSERT_EQ(b.cells(), 6u);
  ASSERT_EQ(b.nodes(), 3u * 2u * 4u);
  GhostCells c;
  for (int q = 0; q < 6; ++q) c.add(0, 0, 0, 1, 0);
  // Shear the body: x += 0.5 z (volume preserved), velocity (1, 0, 2 z).
  std::vector<double> x = nodes, v(nodes.size(), 0.0);
  for (std::size_t q = 0; q < x.size(); q += 3) {
    x[q] += 0.5 * nodes[q + 2];
    v[q] = 1.0;
    v[q + 2] = 2.0 * nodes[q + 2];
  }
  b.set_state(x, v);
  b.fill_cells(c, 0, 0);
  double vol = 0;
  for (std::size_t q = 0; q < c.size(); ++q) {
    vol += c.volume[q];
    EXPECT_NEAR(c.vx[q], 1.0, 1e-12);
    EXPECT_NEAR(c.vz[q], 2.0 * (c.z[q]), 1e-12);  // mean of the nodes' velocities
    EXPECT_NEAR(c.x[q], 0.05 + 0.1 * ((q % 2)) + 0.5 * c.z[q], 1e-12);
  }
  EXPECT_NEAR(vol, 0.2 * 0.1 * 0.3, 1e-12);
  // Nodal forces: 1/8 of each cell's force to each of its nodes; the sum is kept.
  std::vector<double> cf(3 * 6), nf;
  for (int q = 0; q < 18; ++q) cf[q] = 0.1 * q;
  b.node_forces(cf.data(), nf);
  double s[3] = {0, 0, 0}, t[3] = {0, 0, 0};
  for (std::size_t q = 0; q < nf.size(); ++q) s[q % 3] += nf[q];
  for (int q = 0; q < 18; ++q) t[q % 3] += cf[q];
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(s[a], t[a], 1e-12);
}

TEST(HexBody, RejectsBadConnectivityAndInvertedCells) {
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra({0, 0, 0}, {1, 1, 1}, {1, 1, 1}, nodes, hexes);
  auto bad = hexes;
  bad[3] = 99;
  EXPECT_THROW(HexBody(nodes, bad), std::invalid_argument);
  auto inverted = hexes;
  std::swap(inverted[0], inverted[4]);
  std::swap(inverted[1], inverted[5]);
  std::swap(inverted[2], inverted[6]);
  std::swap(inverted[3], inverted[7]);
  EXPECT_THROW(HexBody(nodes, inverted), std::invalid_argument);
}

namespace {
// A tiny tank of still water with a block given either as static cells or as a hex body.
Solver make_solver(bool as_body, int* body) {
  Particles p;
  const double l = 0.02;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 6; ++k) p.add((i + 0.5) * l, (j + 0.5) * l, (k + 0.5) * l + 0.1, l);
  GhostCells cells;
  std::vector<WallInfo> walls = {{"floor", false, false}};
  BoxShape floor({-0.06, -0.06, 0.04}, {0.32, 0.18, 0.06});
  floor.voxelise(l, 0, cells);
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.artificial_viscosity = 0.05;
  const std::array<double, 3> lo{0.06, 0.0, 0.24}, size{0.08, 0.06, 0.04};
  if (!as_body) {
    walls.push_back({"block", true, false});
    BoxShape(lo, size).voxelise(l, 1, cells);
  }
  Solver s(prm, p, walls, cells);
  if (as_body) {
    std::vector<double> nodes;
    std::vector<std::uint32_t> hexes;
    box_hexahedra(lo, size, {4, 3, 2}, nodes, hexes);
    *body = s.add_hex_body("block", true, nodes, hexes);
  }
  return s;
}
}  // namespace

TEST(HexBody, BodyAndStaticCellsGiveTheSameForcesAndNodalForcesSumToTheTotal) {
  int body = -1, unused = -1;
  Solver a = make_solver(true, &body);
  Solver b = make_solver(false, &unused);
  ASSERT_EQ(body, 0);
  EXPECT_EQ(a.cells().size(), b.cells().size());
  for (int step = 0; step < 20; ++step) {
    a.step();
    b.step();
  }
  const auto fa = a.body_force(body), fb = b.wall_force(1);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(fa[c], fb[c], 1e-9 * (1 + std::fabs(fb[c])));
  EXPECT_GT(std::fabs(fa[2]), 0.0);  // the water pushes on the block
  const auto& nf = a.body_node_forces(body);
  double s[3] = {0, 0, 0};
  for (std::size_t q = 0; q < nf.size(); ++q) s[q % 3] += nf[q];
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s[c], fa[c], 1e-9 * (1 + std::fabs(fa[c])));
}

TEST(HexBody, MovingBodyMovesItsCellsAndEntersTheTimeStep) {
  int body = -1;
  Solver a = make_solver(true, &body);
  const auto& hb = a.body(body);
  std::vector<double> x = hb.positions(), v(x.size(), 0.0);
  const double z0 = a.cells().z[a.cells().size() - 1];
  for (std::size_t q = 0; q < x.size(); q += 3) {
    x[q + 2] += 0.01;
    v[q + 2] = 5.0;
  }
  const double dt_still = a.stable_dt();
  a.set_body_state(body, x, v);
  EXPECT_NEAR(a.cells().z[a.cells().size() - 1], z0 + 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(a.cells().vz[a.cells().size() - 1], 5.0);
  EXPECT_LT(a.stable_dt(), dt_still);  // the wall's speed counts in the CFL limit
  a.step();
  EXPECT_EQ(a.steps(), 1);
}

TEST(HexBody, MovedBodyIsSeenWhereItIsWhileTheListsAreKept) {
  // A body moved by much less than the list skin keeps the lists valid; the passes must still
  // see its cells (and their sub-cell points) at the new place: the same forces as a solver
  // whose lists were rebuilt there.
  int body = -1, body_b = -1;
  Solver a = make_solver(true, &body);
  Solver b = make_solver(true, &body_b);
  a.step();
  b.step();
  std::vector<double> x = a.body(body).positions(), v(x.size(), 0.0);
  for (std::size_t q = 0; q < x.size(); q += 3) x[q + 2] -= 5e-4;  // 0.5 mm down, skin 3 mm
  a.set_body_state(body, x, v);
  b.set_body_state(body_b, x, v);
  b.build_lists();
  const auto builds = a.list_builds();
  a.step();
  b.step();
  EXPECT_EQ(a.list_builds(), builds);  // a kept its lists
  const auto fa = a.body_force(body), fb = b.body_force(body_b);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(fa[c], fb[c], 1e-9 * (1 + std::fabs(fb[c])));
  EXPECT_GT(std::fabs(fa[2]), 0.0);
}
