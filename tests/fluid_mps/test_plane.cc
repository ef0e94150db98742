// Plane (2D) scenes, `dimension = 2` (issue 17): the pieces of the solver that the dimension
// changes, each against what it must equal.
//  - n0 and lambda0 (Eq. 5, 8) per level against a direct sum over a square lattice, and the
//    number density the solver's own pass finds in the middle of such a lattice;
//  - the 2D virtual split (Eq. 14-15): m x m sub-squares whose weights sum to the coarse
//    particle's, and a fine particle at a 2:1 interface that sees exactly the fine lattice;
//  - 2D ghost cells (Eq. 29-36): a wall of cells, of the particles' size or split into
//    sub-squares (Eq. 31-32), gives the number density and the pressure-gradient wall terms that
//    explicit wall particles carrying the hydrostatic field would;
//  - the ideal 2D hydrostatic lattice in a voxelised tank is an equilibrium (Eq. 6, 34, 36);
//  - the enhanced scheme's operators in 2D: the corrected gradient (its 2 x 2 corrective
//    matrix) recovers a linear field on a jittered square lattice, the continuity density's
//    divergence (d = 2 in Eq. 6's form) is exact for a linear velocity field on the lattice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "lattice_helpers.hpp"
#include "mps/kernel.hpp"
#include "mps/plane_body.hpp"
#include "mps/shapes.hpp"
#include "mps/solver.hpp"

using namespace mps;

namespace {
constexpr Dimension kPlane{2};

GhostCells plane_cells() {
  GhostCells c;
  c.dim = kPlane;
  return c;
}

SolverParams plane_params() {
  SolverParams prm;
  prm.dimension = kPlane;
  prm.gravity = {0, 0, 0};
  return prm;
}

// A square lattice of spacing l in the x-z plane filling x in [x0, x1), z in [z0, z1), centred
// on the spacing (points at x0 + (i + 1/2) l + ox).
void add_square(Particles& p, double l, double x0, double x1, double z0, double z1,
                double ox = 0.0) {
  for (double z = z0 + 0.5 * l; z < z1; z += l)
    for (double x = x0 + 0.5 * l + ox; x < x1; x += l) p.add(x, 0.0, z, l);
}
void add_square_cells(GhostCells& c, double l, double x0, double x1, double z0, double z1) {
  c.dim = kPlane;
  for (double z = z0 + 0.5 * l; z < z1; z += l)
    for (double x = x0 + 0.5 * l; x < x1; x += l) c.add(x, 0.0, z, l * l, 0);
}
}  // namespace

TEST(Plane, N0AndLambda0AgainstADirectSquareLatticeSum) {
  // Eq. 5 and 8 summed by hand over the square lattice: the (2 ceil(k) + 3)^2 points around one.
  for (double k : {2.1, 2.9, 3.5}) {
    for (double l : {0.01, 0.02}) {
      double n0 = 0, sum_r2w = 0;
      for (int a = -8; a <= 8; ++a)
        for (int c = -8; c <= 8; ++c) {
          const double r = l * std::sqrt(double(a * a + c * c));
          if ((a || c) && r < k * l) {
            n0 += k * l / r - 1.0;
            sum_r2w += r * r * (k * l / r - 1.0);
          }
        }
      const auto lc = lattice_constants(l, k, kPlane);
      EXPECT_NEAR(lc.n0, n0, 1e-12 * n0) << "k " << k << " l " << l;
      EXPECT_NEAR(lc.lambda0, sum_r2w / n0, 1e-12 * lc.lambda0) << "k " << k << " l " << l;
    }
  }
  // The seed's k = 2.9: 24 neighbours (4 at l, 4 at sqrt 2 l, 4 at 2 l, 8 at sqrt 5 l, 4 at
  // sqrt 8 l), n0 = 16.08, against 43.95 of the cubic lattice.
  EXPECT_NEAR(lattice_constants(1.0, 2.9, kPlane).n0, 16.0790, 1e-3);
  EXPECT_GT(lattice_constants(1.0, 2.9).n0, 43.9);
}

TEST(Plane, SolverNormalisesEachLevelByItsOwnSquareLattice) {
  // Two levels (10 and 20 mm) side by side, far apart: each level's n0 and lambda0 are its own
  // lattice's (lambda0 scales with l^2), and the solver's density pass finds n = n0 exactly in
  // the middle of each lattice (Eq. 16 in 2D: only the plane's neighbours, y = 0).
  Particles p;
  add_square(p, 0.01, 0.0, 0.2, 0.0, 0.2);
  add_square(p, 0.02, 1.0, 1.4, 0.0, 0.4);
  Solver s(plane_params(), p, {}, plane_cells());
  ASSERT_EQ(s.spacings().size(), 2u);
  for (int L = 0; L < 2; ++L) {
    const auto lc = lattice_constants(s.spacings()[L], 2.9, kPlane);
    EXPECT_DOUBLE_EQ(s.n0(L), lc.n0);
    EXPECT_DOUBLE_EQ(s.lambda0(L), lc.lambda0);
  }
  EXPECT_NEAR(s.lambda0(1) / s.lambda0(0), 4.0, 1e-12);
  s.compute_number_density();
  const auto& q = s.particles();
  const std::size_t a = mps_test::nearest(q, 0.105, 0, 0.105),
                    b = mps_test::nearest(q, 1.21, 0, 0.21);
  EXPECT_NEAR(q.n[a] / s.n0(0), 1.0, 1e-12);
  EXPECT_NEAR(q.n[b] / s.n0(1), 1.0, 1e-12);
  EXPECT_EQ(q.y[a], 0.0);
}

TEST(Plane, VirtualSplitIsMxMSubSquaresThatConserveTheWeightSum) {
  for (int m : {2, 3, 4}) {
    const auto vs = VirtualSplit::make(m, 1.0, kPlane);
    ASSERT_EQ(vs.off.size(), static_cast<std::size_t>(m * m));
    EXPECT_DOUBLE_EQ(vs.volume_fraction, 1.0 / (m * m));
    EXPECT_NEAR(vs.off.size() * vs.volume_fraction, 1.0, 1e-15);  // sum V_vir = V_j
    double sx = 0, sz = 0;
    for (const auto& o : vs.off) {
      EXPECT_EQ(o[1], 0.0);  // in the x-z plane
      sx += o[0], sz += o[2];
    }
    EXPECT_NEAR(sx, 0.0, 1e-15);  // centred on the coarse particle
    EXPECT_NEAR(sz, 0.0, 1e-15);
  }
  for (const auto& o : VirtualSplit::make(2, 1.0, kPlane).off) {
    EXPECT_DOUBLE_EQ(std::fabs(o[0]), 0.25);  // the sub-square centres, +/- l/4
    EXPECT_DOUBLE_EQ(std::fabs(o[2]), 0.25);
  }
  // The weight sum: a coarse neighbour (l_j = 2) seen by a fine particle (l_i = 1) contributes
  // sum_vir w(r_ivir) V_vir / V_i (Eq. 15) and, far inside r_e, that tends to w(r_ij) V_j / V_i;
  // the solver's pass gives the same sum for one coarse neighbour as a hand sum over the 4
  // sub-squares.
  const double li = 1.0, lj = 2.0, k = 2.9;
  for (double d : {2.0, 3.0, 4.0}) {
    Particles p;
    p.add(0.0, 0.0, 0.0, li);
    p.add(d, 0.0, 0.7, lj);
    Solver s(plane_params(), p, {}, plane_cells());
    s.compute_number_density();
    const auto& q = s.particles();
    const std::size_t i = q.l[0] == li ? 0 : 1;
    double hand = 0;
    for (const auto& o : VirtualSplit::make(2, 1.0, kPlane).off) {
      const double r = std::hypot(d + o[0] * lj, 0.7 + o[2] * lj);
      hand += kernel_weight(r, k * li) * (lj * lj) / (li * li) / 4.0;
    }
    EXPECT_NEAR(q.n[i], hand, 1e-12) << "distance " << d;
  }
  // Far from i (r_ij = 15 l_i with r_e = 20 l_i) the sub-squares are a midpoint quadrature of
  // the coarse particle's area: their weight sum is w(r_ij) V_j / V_i to within the rule's
  // error, about (l_j^2 / 24) lap w / w = 0.3 % here; asked: 1 %.
  {
    SolverParams prm = plane_params();
    prm.radius_factor = 20.0;
    Particles p;
    p.add(0.0, 0.0, 0.0, li);
    p.add(12.0, 0.0, 9.0, lj);
    Solver s(prm, p, {}, plane_cells());
    s.compute_number_density();
    const auto& q = s.particles();
    const std::size_t i = q.l[0] == li ? 0 : 1;
    const double whole = kernel_weight(15.0, 20.0) * (lj * lj) / (li * li);
    std::printf("2D split far from i: sum of 4 sub-squares / whole = %.5f\n", q.n[i] / whole);
    EXPECT_NEAR(q.n[i] / whole, 1.0, 0.01);
  }
}

TEST(Plane, FineParticleAtATwoToOneInterfaceSeesTheFineLattice) {
  // A fine half-plane (z > 0, l = 1) over a coarse one (z < 0, l = 2) whose 2 x 2 sub-squares
  // are the fine lattice continued: the fine particle nearest the interface gets n = n0 to
  // round-off (the 2D counterpart of test_fluid_kernel's SubCubeCentres test); the coarse one
  // next to it within 2 % (it sees the fine particles as they are, Eq. 13).
  Particles p;
  add_square(p, 1.0, -12, 12, 0, 12);
  add_square(p, 2.0, -12, 12, -12, 0);
  Solver s(plane_params(), p, {}, plane_cells());
  s.compute_number_density();
  const auto& q = s.particles();
  for (int layer = 0; layer < 3; ++layer) {
    const std::size_t f = mps_test::nearest(q, 0.5, 0, 0.5 + layer);
    EXPECT_NEAR(q.n[f] / s.n0(q.level[f]) - 1.0, 0.0, 1e-12) << "fine layer " << layer;
    const std::size_t c = mps_test::nearest(q, 1.0, 0, -1.0 - 2 * layer);
    const double ec = q.n[c] / s.n0(q.level[c]) - 1.0;
    std::printf("2D 2:1 interface, coarse layer %d: n/n0 - 1 = %+.4f\n", layer, ec);
    EXPECT_LT(std::fabs(ec), 0.02) << "coarse layer " << layer;
  }
}

namespace {
// Fluid (l = 1) over z > 0; below it either ghost cells of size lc (split into sub-squares when
// lc > 1, Eq. 31-32) or explicit particles of spacing 1 on the same lattice continued. Every
// particle carries the hydrostatic pressure P = rho g (H - z); ghost cells take the hydrostatic
// wall pressure P_c = P_i + rho g.(x_c - x_i) (the solver's default), i.e. the same field.
struct WallTerms {
  std::vector<double> n, gx, gz;  // per fluid particle, in the order of `xs`, `zs`
};
WallTerms wall_terms(bool explicit_particles, double lc, const std::vector<double>& xs,
                     const std::vector<double>& zs) {
  const double rho = 1000.0, g = 9.8, H = 10.0;
  Particles p;
  add_square(p, 1.0, -16, 16, 0, H);
  GhostCells c = plane_cells();
  const double depth = 6.0;  // deeper than r_e = 2.9 of the particles, a whole number of cells
  if (explicit_particles)
    add_square(p, 1.0, -16, 16, -depth, 0);
  else
    add_square_cells(c, lc, -16, 16, -depth, 0);
  SolverParams prm = plane_params();
  prm.gravity = {0, 0, -g};
  prm.clamp_negative_pressure = false;
  Solver s(prm, p, {WallInfo{"floor", false, false}}, c);
  s.compute_number_density();
  auto& q = s.particles();
  WallTerms r;
  for (std::size_t k = 0; k < xs.size(); ++k)
    r.n.push_back(q.n[mps_test::nearest(q, xs[k], 0, zs[k])]);
  for (std::size_t i = 0; i < q.size(); ++i) q.p[i] = rho * g * (H - q.z[i]);
  std::vector<double> gx, gy, gz;
  s.pressure_gradient_pass(gx, gy, gz);
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const std::size_t i = mps_test::nearest(q, xs[k], 0, zs[k]);
    EXPECT_EQ(gy[i], 0.0);
    r.gx.push_back(gx[i]);
    r.gz.push_back(gz[i]);
  }
  return r;
}
}  // namespace

TEST(Plane, GhostCellsGiveTheWallTermsOfAnExplicitParticleWall) {
  // The particles of the first three layers over the wall, on a cell centre and between two.
  const std::vector<double> xs{0.5, 1.5, 0.5, -0.5, 0.5, 2.5}, zs{0.5, 0.5, 1.5, 1.5, 2.5, 2.5};
  const auto ref = wall_terms(true, 1.0, xs, zs);
  const double rho_g = 9800.0;
  for (double lc : {1.0, 2.0}) {
    // Cells of the particles' size sit where the wall particles would; cells of twice that
    // size are split into 2 x 2 sub-squares at +/- l_c/4, which again sit on the particle
    // lattice: both must give the explicit wall's sums to round-off.
    const auto t = wall_terms(false, lc, xs, zs);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      EXPECT_NEAR(t.n[k], ref.n[k], 1e-12 * ref.n[k]) << "cell " << lc << " particle " << k;
      EXPECT_NEAR(t.gx[k], ref.gx[k], 1e-9 * rho_g) << "cell " << lc << " particle " << k;
      EXPECT_NEAR(t.gz[k], ref.gz[k], 1e-9 * rho_g) << "cell " << lc << " particle " << k;
    }
  }
  // And the field they balance: grad P = -rho g e_z at every particle near the wall (Eq. 6 is
  // exact for a linear field on the lattice).
  for (std::size_t k = 0; k < xs.size(); ++k) {
    EXPECT_NEAR(ref.gz[k], -rho_g, 1e-9 * rho_g);
    EXPECT_NEAR(ref.gx[k], 0.0, 1e-9 * rho_g);
  }
}

TEST(Plane, GhostCellQuadratureWithinTwoPercentOfN0ForEveryParticleAndCellSize) {
  // The 2D counterpart of test_fluid_wall_density's sweep: particle sizes 1, 2 against cell
  // sizes 1, 1.5, 2, 3, the first three layers over a flat floor, lateral shifts 0, 1/4, 1/2.
  for (double li : {1.0, 2.0})
    for (double lc : {1.0, 1.5, 2.0, 3.0}) {
      double worst = 0;
      for (double shift : {0.0, 0.25, 0.5}) {
        Particles p;
        add_square(p, li, -24, 24, 0, 12, shift * lc);
        GhostCells c = plane_cells();
        add_square_cells(c, lc, -27, 27, -std::ceil(6.0 / lc) * lc, 0);  // deeper than r_e
        Solver s(plane_params(), p, {WallInfo{"floor", false, false}}, c);
        s.compute_number_density();
        const auto& q = s.particles();
        for (int layer = 0; layer < 3; ++layer) {
          const std::size_t i = mps_test::nearest(q, shift * lc + 0.5 * li, 0, (layer + 0.5) * li);
          const double e = q.n[i] / s.n0(q.level[i]) - 1.0;
          if (std::fabs(e) > std::fabs(worst)) worst = e;
        }
      }
      std::printf("2D particle %.1f cell %.1f: worst n/n0 - 1 = %+.4f\n", li, lc, worst);
      EXPECT_LT(std::fabs(worst), 0.02) << "particle " << li << " cell " << lc;
    }
}

TEST(Plane, HydrostaticLatticeInATankIsAnEquilibrium) {
  // The ideal 2D state: particles on the square lattice with P_i = rho g (H - z_i), the tank
  // voxelised as a case file's (TankShape in 2D: floor and two side walls, no y walls). Every
  // particle below the surface band gets grad P = -rho g e_z (Eq. 6 with Eq. 34, 36 and the
  // hydrostatic wall pressure), and nothing leaves the x-z plane.
  const double l = 0.02, W = 0.4, H = 0.3, rho = 1000.0, g = 9.8;
  Particles p;
  add_square(p, l, 0, W, 0, H);
  GhostCells cells = plane_cells();
  TankShape({0, 0, 0}, {W, 0, 0.4}, 2.9 * l, kPlane).voxelise(l, 0, cells);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    ASSERT_EQ(cells.y[c], 0.0);
    ASSERT_NEAR(cells.volume[c], l * l, 1e-15);
    ASSERT_NEAR(cells.l[c], l, 1e-15);
  }
  SolverParams prm = plane_params();
  prm.gravity = {0, 0, -g};
  Solver s(prm, p, {WallInfo{"tank", false, false}}, cells);
  auto& q = s.particles();
  for (std::size_t i = 0; i < q.size(); ++i) q.p[i] = rho * g * (H - q.z[i]);
  s.build_lists();
  std::vector<double> gx, gy, gz;
  s.pressure_gradient_pass(gx, gy, gz);
  double worst = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    EXPECT_EQ(gy[i], 0.0);
    if (q.z[i] < H - 2.9 * l)
      worst = std::max(worst, std::hypot(gx[i], gz[i] + rho * g) / (rho * g));
  }
  std::printf("2D hydrostatic lattice, 20 mm: worst |grad P / rho g - e_z| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(s.wall_force(0)[1], 0.0);
  // The mass is per metre of depth: rho l^2 per particle.
  EXPECT_NEAR(s.total_mass(), rho * W * H, 1e-9 * rho * W * H);
}

TEST(Plane, MovingBoxOfUnitDepthHexahedraActsAsItsStaticSection) {
  // A 2D moving wall is a body of hexahedra one metre deep about y = 0 (scene.cc): each
  // hexahedron's volume is its section's area and its centroid lies in the plane, so the body's
  // cells are the static 2D box's cells, and the particles see the same wall (Eq. 29-33).
  const double l = 0.01;
  const Vec3 lo{0.1, 0.0, 0.12}, size{0.06, 0.0, 0.04};
  Particles p;
  add_square(p, l, 0, 0.3, 0, 0.11);
  GhostCells still = plane_cells();
  BoxShape(lo, size, kPlane).voxelise(l, 1, still);
  Solver a(plane_params(), p, {WallInfo{"floor", false, false}, WallInfo{"box", false, false}},
           still);
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra({lo[0], -0.5, lo[2]}, {size[0], 1.0, size[2]}, {6, 1, 4}, nodes, hexes);
  Solver b(plane_params(), p, {WallInfo{"floor", false, false}}, plane_cells());
  b.add_hex_body("box", false, nodes, hexes);
  a.compute_number_density();
  b.compute_number_density();
  ASSERT_EQ(a.cells().size(), b.cells().size());
  for (std::size_t c = 0; c < b.cells().size(); ++c) {
    EXPECT_EQ(b.cells().y[c], 0.0);
    EXPECT_NEAR(b.cells().volume[c], l * l, 1e-15);
    EXPECT_NEAR(b.cells().l[c], l, 1e-12);
  }
  int near = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    const auto& qa = a.particles();
    const std::size_t j = mps_test::nearest(b.particles(), qa.x[i], 0, qa.z[i]);
    EXPECT_NEAR(b.particles().n[j], qa.n[i], 1e-12 * qa.n[i]);
    near += a.wall_number_density()[i] > 0;
  }
  EXPECT_GE(near, 6);  // the top layer under the box (6 particles under it, more beside) sees it
}

TEST(Plane, CorrectedGradientRecoversALinearFieldOnAJitteredSquareLattice) {
  // fluid.pressure_gradient = "corrected" in 2D: M_i has no y row (every r_ij lies in x-z), so
  // the solver inverts its x-z block (M_yy = 1). On a square lattice jittered by +-0.2 l the
  // corrected gradient of P = G.(x - x_i) is G at every interior particle; Eq. 6 is not.
  const double l = 0.01, G[2] = {1500.0, -2500.0};
  const int n = 24;
  for (bool corrected : {false, true}) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.2 * l, 0.2 * l);
    Particles p;
    for (int a = 0; a < n; ++a)
      for (int c = 0; c < n; ++c) p.add(a * l + u(rng), 0.0, c * l + u(rng), l);
    SolverParams prm = plane_params();
    prm.gradient_correction = corrected;
    prm.clamp_negative_pressure = false;
    Solver s(prm, p, {}, plane_cells());
    s.compute_number_density();
    auto& q = s.particles();
    const double lo = 3.5 * l, hi = (n - 1) * l - 3.5 * l;
    double worst = 0, mean = 0;
    int count = 0;
    std::vector<double> gx, gy, gz;
    for (std::size_t i = 0; i < q.size(); i += 7) {
      if (q.x[i] < lo || q.x[i] > hi || q.z[i] < lo || q.z[i] > hi || q.surface[i]) continue;
      for (std::size_t j = 0; j < q.size(); ++j)
        q.p[j] = G[0] * (q.x[j] - q.x[i]) + G[1] * (q.z[j] - q.z[i]);
      s.pressure_gradient_pass(gx, gy, gz);
      EXPECT_EQ(gy[i], 0.0);
      const double e = std::hypot(gx[i] - G[0], gz[i] - G[1]) / std::hypot(G[0], G[1]);
      worst = std::max(worst, e), mean += e, ++count;
    }
    ASSERT_GT(count, 10);
    mean /= count;
    std::printf("2D linear field, jitter 0.2 l, %s: mean %.2e worst %.2e (%d particles)\n",
                corrected ? "corrected" : "Eq. 6", mean, worst, count);
    if (corrected)
      EXPECT_LT(worst, 1e-9);  // C_i M_i G = G
    else
      EXPECT_GT(mean, 0.02);  // only exact on the lattice
  }
}

TEST(Plane, ContinuityDivergenceIsExactForALinearFlowOnTheSquareLattice) {
  // fluid.density_model = "continuity": D rho / Dt = -rho <div u>, <div u>_i = (d / n0)
  // sum (u_j - u_i).r_ij w / r^2. For u = (a x, 0, b z) on the square lattice the sum gives
  // (a + b) n0 / d, so d = 2 (not 3) makes it a + b.
  const double l = 0.01, a = 3.0, b = -1.0, dt = 1e-6, rho0 = 1000.0;
  Particles p;
  add_square(p, l, 0, 0.3, 0, 0.3);
  for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = a * p.x[i], p.vz[i] = b * p.z[i];
  SolverParams prm = plane_params();
  prm.density_model = SolverParams::DensityModel::Continuity;
  Solver s(prm, p, {}, plane_cells());
  s.compute_number_density(dt);
  const auto& q = s.particles();
  const std::size_t i = mps_test::nearest(q, 0.155, 0, 0.155);
  const double div = (rho0 - q.rho[i]) / (dt * rho0);
  EXPECT_NEAR(div, a + b, 1e-9 * std::fabs(a + b)) << div;
}

TEST(Plane, NeighbourGridsOfThePlaneGiveTheBruteForcePairs) {
  // 2D neighbour grids: the bucket grid over points at y = 0 has a single row of buckets along
  // y, so each search visits the plane's buckets only. The solver's fluid and wall candidate
  // lists of a random three-level cloud over a 2D floor equal an O(n^2) search's.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.3), pick(0.0, 3.0);
  const double spacings[3] = {0.005, 0.0075, 0.015};
  Particles p;
  for (int i = 0; i < 2000; ++i)
    p.add(u(rng), 0.0, 0.005 + u(rng), spacings[std::min(2, static_cast<int>(pick(rng)))]);
  GhostCells c = plane_cells();
  BoxShape({-0.05, 0.0, -0.045}, {0.4, 0.0, 0.045}, kPlane).voxelise(0.015, 0, c);
  Solver s(plane_params(), p, {WallInfo{"floor", false, false}}, c);
  s.build_lists();
  const auto& q = s.particles();
  const double k = 2.9, skin = 0.15 * 0.005;
  NeighborList bf;
  brute_force_candidates(q.x.data(), q.y.data(), q.z.data(), q.l.data(), q.size(), q.x.data(),
                         q.y.data(), q.z.data(), q.l.data(), q.size(), k, skin, true, bf);
  const auto sorted = [](const NeighborList& nl, std::size_t i) {
    std::vector<std::int32_t> r(nl.idx.begin() + nl.start[i], nl.idx.begin() + nl.start[i + 1]);
    std::sort(r.begin(), r.end());
    return r;
  };
  ASSERT_EQ(s.fluid_list().pairs(), bf.pairs());
  for (std::size_t i = 0; i < q.size(); ++i) ASSERT_EQ(sorted(s.fluid_list(), i), sorted(bf, i));
  // Wall list: each particle against the wall points of its own level (split per level).
  const auto& w = s.wall_view_points();
  std::size_t wall_pairs = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    std::vector<std::int32_t> expect;
    for (std::size_t pt = 0; pt < w.size(); ++pt) {
      if (s.wall_point_level(pt) != q.level[i]) continue;
      const double dx = w.x[pt] - q.x[i], dz = w.z[pt] - q.z[i];
      const double rc = k * std::max(q.l[i], w.l[pt]) + skin;
      if (dx * dx + dz * dz < rc * rc) expect.push_back(static_cast<std::int32_t>(pt));
    }
    ASSERT_EQ(sorted(s.wall_list(), i), expect) << "particle " << i;
    wall_pairs += expect.size();
  }
  EXPECT_GT(wall_pairs, 100u);  // the floor is seen (668 pairs)
}

TEST(Plane, CylinderIsACircleOfSquareCellsInThePlane) {
  // A 2D cylinder (axis y): one layer of square cells inside the circle, each its area, with
  // radial normals in x-z; the staircase's area is pi r^2 within the cells along the rim.
  const double r = 0.05, cell = 0.005;
  GhostCells c = plane_cells();
  const CylinderShape cyl({0.2, 0.0, 0.1}, 1, r, 1.0, kPlane);
  cyl.voxelise(cell, 0, c);
  double area = 0;
  for (std::size_t q = 0; q < c.size(); ++q) {
    EXPECT_EQ(c.y[q], 0.0);
    EXPECT_EQ(c.ny[q], 0.0);
    EXPECT_NEAR(std::hypot(c.nx[q], c.nz[q]), 1.0, 1e-12);
    EXPECT_NEAR(c.l[q], cell, 1e-15);
    area += c.volume[q];
  }
  EXPECT_NEAR(area, M_PI * r * r, 2 * M_PI * r * cell);  // at most one rim cell per rim length
  EXPECT_TRUE(cyl.overlaps_cube({0.2, 0.0, 0.1}, 0.5 * cell));
  EXPECT_TRUE(cyl.overlaps_cube({0.2 + r, 0.0, 0.1}, 0.5 * cell));
  EXPECT_FALSE(cyl.overlaps_cube({0.2 + r + cell, 0.0, 0.1}, 0.5 * cell));
}

TEST(Plane, QuadrilateralBodyIsExtrudedToUnitDepthHexahedraAndItsForcesFolded) {
  // A 2D structure's interface (quadrilaterals in x-z, plane_body.hpp) as the solver's moving
  // wall: the same cells and number densities as the static 2D box, whichever way the quads
  // turn, and the folded node forces sum to the body's Eq. 41 force, all in the plane.
  const double l = 0.01;
  const Vec3 lo{0.1, 0.0, 0.12};
  std::vector<double> nodes;
  std::vector<std::uint32_t> quads, reversed;
  for (int k = 0; k <= 4; ++k)
    for (int i = 0; i <= 6; ++i) nodes.insert(nodes.end(), {lo[0] + i * l, 0.0, lo[2] + k * l});
  for (std::uint32_t k = 0; k < 4; ++k)
    for (std::uint32_t i = 0; i < 6; ++i) {
      const std::uint32_t a = k * 7 + i;
      quads.insert(quads.end(), {a, a + 1, a + 8, a + 7});
      reversed.insert(reversed.end(), {a, a + 7, a + 8, a + 1});
    }
  Particles p;
  add_square(p, l, 0, 0.3, 0, 0.11);
  GhostCells still = plane_cells();
  BoxShape(lo, {0.06, 0.0, 0.04}, kPlane).voxelise(l, 1, still);
  Solver a(plane_params(), p, {WallInfo{"floor", false, false}, WallInfo{"box", false, false}},
           still);
  a.compute_number_density();
  for (const auto* q : {&quads, &reversed}) {
    const auto e = extrude_quads(nodes, *q);
    ASSERT_EQ(e.nodes.size(), 2 * nodes.size());
    SolverParams prm = plane_params();
    prm.gravity = {0, 0, -9.8};
    Solver b(prm, p, {WallInfo{"floor", false, false}}, plane_cells());
    const int body = b.add_hex_body("box", false, e.nodes, e.hexes);  // throws if inverted
    b.set_body_state(body, extrude_node_values(nodes, true),
                     extrude_node_values(std::vector<double>(nodes.size(), 0.0), false));
    b.compute_number_density();
    for (std::size_t c = 0; c < b.cells().size(); ++c) {
      EXPECT_EQ(b.cells().y[c], 0.0);
      EXPECT_NEAR(b.cells().volume[c], l * l, 1e-15);
    }
    for (std::size_t i = 0; i < a.particles().size(); ++i) {
      const auto& qa = a.particles();
      const std::size_t j = mps_test::nearest(b.particles(), qa.x[i], 0, qa.z[i]);
      EXPECT_NEAR(b.particles().n[j], qa.n[i], 1e-12 * qa.n[i]);
    }
    auto& qb = b.particles();
    for (std::size_t i = 0; i < qb.size(); ++i) qb.p[i] = 9800.0 * (0.2 - qb.z[i]);
    std::vector<double> gx, gy, gz;
    b.pressure_gradient_pass(gx, gy, gz);
    const auto folded = fold_node_forces(b.body_node_forces(body));
    ASSERT_EQ(folded.size(), nodes.size());
    double fx = 0, fz = 0;
    for (std::size_t q = 0; q < folded.size(); q += 3) {
      EXPECT_EQ(folded[q + 1], 0.0);
      fx += folded[q], fz += folded[q + 2];
    }
    const Vec3 total = b.body_force(body);
    EXPECT_GT(total[2], 1.0);  // the water pushes the box up from below (N/m)
    EXPECT_NEAR(fx, total[0], 1e-9 * total[2]);
    EXPECT_NEAR(fz, total[2], 1e-9 * total[2]);
  }
  EXPECT_THROW(extrude_quads({0.0, 0.1, 0.0}, {}), std::invalid_argument);  // off the plane
}
