// The moving-wall API a coupling loop uses: hexahedra -> ghost cells, state updates, nodal forces.
#include "mps/hex_body.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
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

namespace {
// Sorted rows of a candidate list.
std::vector<std::vector<std::int32_t>> sorted_rows(const NeighborList& nl) {
  std::vector<std::vector<std::int32_t>> r(nl.start.size() - 1);
  for (std::size_t i = 0; i + 1 < nl.start.size(); ++i) {
    r[i].assign(nl.idx.begin() + nl.start[i], nl.idx.begin() + nl.start[i + 1]);
    std::sort(r[i].begin(), r[i].end());
  }
  return r;
}

// The wall candidates by brute force: every wall point of particle i's level within
// k max(l_i, l_point) + skin (Eq. 24-25 with the skin), from the solver's own wall points.
std::vector<std::vector<std::int32_t>> brute_force_wall_rows(const Solver& s) {
  const auto& p = s.particles();
  const auto& w = s.wall_view_points();
  const double k = s.params().radius_factor;
  const double skin = s.params().skin_fraction * s.spacings().front();
  std::vector<std::vector<std::int32_t>> r(p.size());
  for (std::size_t q = 0; q < w.size(); ++q) {
    const int level = s.wall_point_level(q);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.level[i] != level) continue;
      const double dx = w.x[q] - p.x[i], dy = w.y[q] - p.y[i], dz = w.z[q] - p.z[i];
      const double rc = k * std::max(p.l[i], w.l[q]) + skin;
      if (dx * dx + dy * dy + dz * dz < rc * rc) r[i].push_back(static_cast<std::int32_t>(q));
    }
  }
  return r;
}

// Two-level water (fine 10 mm below, coarse 20 mm above) in a static tank of 20 mm cells (the
// fine level sees them split), with a hexahedral body of 12 mm cells standing in the water.
Solver make_tank_with_body(int* body, const std::vector<double>* body_nodes = nullptr) {
  Particles p;
  for (double x = 0.005; x < 0.3; x += 0.01)
    for (double y = 0.005; y < 0.04; y += 0.01)
      for (double z = 0.005; z < 0.1; z += 0.01)
        if (x < 0.12 || x > 0.17) p.add(x, y, z, 0.01);
  for (double x = 0.01; x < 0.3; x += 0.02)
    for (double y = 0.01; y < 0.04; y += 0.02) p.add(x, y, 0.11, 0.02);
  GhostCells cells;
  TankShape({0.0, 0.0, 0.0}, {0.3, 0.04, 0.3}, 0.06).voxelise(0.02, 0, cells);
  SolverParams prm;
  prm.sound_speed = 10.0;
  prm.reorder_interval = 1;  // re-sort at every fluid-list rebuild inside step()
  Solver s(prm, p, {{"tank", false, false}}, cells);
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra({0.12, 0.0, 0.0}, {0.048, 0.036, 0.096}, {4, 3, 8}, nodes, hexes);
  *body = s.add_hex_body("plate", true, nodes, hexes);
  if (body_nodes) {
    const std::vector<double> v(body_nodes->size(), 0.0);
    s.set_body_state(*body, *body_nodes, v);
  }
  return s;
}
}  // namespace

TEST(HexBody, WallCandidatesWithStaticTankAndMovingBodyEqualBruteForceAfterMoves) {
  // The static tank's points are split and gridded once, the body's on every rebuild; after
  // each move (translation, bending, swelling) the wall list must still be exactly the brute
  // force one, and the wall points and number densities those of a solver built afresh there.
  int body = -1;
  Solver s = make_tank_with_body(&body);
  s.build_lists();
  const std::size_t static_pts = s.static_wall_points();
  ASSERT_GT(static_pts, 0u);
  ASSERT_GT(s.wall_points(), static_pts);
  EXPECT_EQ(sorted_rows(s.wall_list()), brute_force_wall_rows(s));
  const std::vector<double> x0 = s.body(body).positions();
  const GhostCells static_view = s.wall_view_points();
  for (int move = 1; move <= 4; ++move) {
    // Bend the body about its foot (x += a z^2), grow it a little, and shift it.
    std::vector<double> x = x0, v(x0.size(), 0.0);
    const double a = 0.5 * move, grow = 1.0 + 0.05 * move;
    for (std::size_t q = 0; q < x.size(); q += 3) {
      x[q] = 0.12 + (x0[q] - 0.12) * grow + a * x0[q + 2] * x0[q + 2] + 0.002 * move;
      x[q + 2] = x0[q + 2] * grow;
      v[q] = 0.1;
    }
    s.set_body_state(body, x, v);
    if (move == 4) s.step();  // a step in between: the particles move too
    s.build_lists();
    const auto rows = sorted_rows(s.wall_list());
    const auto expected = brute_force_wall_rows(s);
    ASSERT_EQ(rows.size(), expected.size());
    std::size_t differing = 0, moving_pairs = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      differing += rows[i] != expected[i];
      for (auto q : rows[i]) moving_pairs += static_cast<std::size_t>(q) >= static_pts;
    }
    EXPECT_EQ(differing, 0u) << "move " << move;
    EXPECT_GT(moving_pairs, 0u) << "move " << move;  // the body is seen
    // The static points were not touched.
    ASSERT_EQ(s.static_wall_points(), static_pts);
    for (std::size_t q = 0; q < static_pts; ++q) {
      ASSERT_EQ(s.wall_view_points().x[q], static_view.x[q]);
      ASSERT_EQ(s.wall_view_points().z[q], static_view.z[q]);
    }
    // A solver built with the body already there: the same wall points and n_i, bit for bit.
    if (move != 4) {
      int body_b = -1;
      Solver b = make_tank_with_body(&body_b, &x);
      s.compute_number_density();
      b.compute_number_density();
      ASSERT_EQ(s.wall_points(), b.wall_points());
      for (std::size_t q = 0; q < s.wall_points(); ++q) {
        ASSERT_EQ(s.wall_view_points().x[q], b.wall_view_points().x[q]);
        ASSERT_EQ(s.wall_view_points().volume[q], b.wall_view_points().volume[q]);
      }
      for (std::size_t i = 0; i < s.particles().size(); ++i)
        ASSERT_EQ(s.particles().n[i], b.particles().n[i]) << "move " << move << " i " << i;
    }
  }
}

TEST(HexBody, KeptListsHoldEveryPairWithinTheCutoffThroughMovesAndReordering) {
  // The fluid-fluid list is rebuilt when 2 max shift >= skin, the wall list only when its own
  // shift (+ the body's) reaches the skin, and a kept wall list follows the particles when they
  // are re-sorted. After every move: no pair within k max(l_i, l_j) is missing from either list.
  int body = -1;
  Solver s = make_tank_with_body(&body);
  const double k = s.params().radius_factor, skin = s.params().skin_fraction * s.spacings()[0];
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x = s.body(body).positions(), v(x.size(), 0.0);
  for (int it = 0; it < 40; ++it) {
    auto& p = s.particles();
    // A drift of 0.25 skin along x (so that particles change bucket cells and the re-sorting
    // really permutes them) plus 0.1 skin in a random direction.
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double dx = u(rng), dy = u(rng), dz = u(rng),
                   r = std::sqrt(dx * dx + dy * dy + dz * dz);
      p.x[i] += skin * (0.25 + 0.1 * dx / r), p.y[i] += 0.1 * skin * dy / r;
      p.z[i] += 0.1 * skin * dz / r;
    }
    for (std::size_t q = 0; q < x.size(); q += 3) x[q] += 0.1 * skin * x[q + 2] / 0.1;  // bend
    s.set_body_state(body, x, v);
    if (it % 2 == 1) s.step();  // re-sorts the particles when the fluid list is rebuilt there
    s.update_lists();
    const auto& w = s.wall_view_points();
    const auto fw = sorted_rows(s.wall_list()), ff = sorted_rows(s.fluid_list());
    std::size_t missing = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t q = 0; q < w.size(); ++q) {
        if (s.wall_point_level(q) != p.level[i]) continue;
        const double dx = w.x[q] - p.x[i], dy = w.y[q] - p.y[i], dz = w.z[q] - p.z[i];
        const double rc = k * std::max(p.l[i], w.l[q]);
        if (dx * dx + dy * dy + dz * dz < rc * rc)
          missing += !std::binary_search(fw[i].begin(), fw[i].end(), static_cast<int>(q));
      }
      for (std::size_t j = 0; j < p.size(); ++j) {
        if (j == i) continue;
        const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
        const double rc = k * std::max(p.l[i], p.l[j]);
        if (dx * dx + dy * dy + dz * dz < rc * rc)
          missing += !std::binary_search(ff[i].begin(), ff[i].end(), static_cast<int>(j));
      }
    }
    ASSERT_EQ(missing, 0u) << "iteration " << it;
  }
  // The wall list was kept through some fluid-list rebuilds.
  EXPECT_GT(s.list_builds(), s.wall_list_builds());
  EXPECT_GT(s.wall_list_builds(), 2);
}
