// Ghost-cell quadrature (Eq. 29-33): a particle near a flat wall must see n_fluid + n_wall = n0
// within 2 % for every combination of particle spacing and cell size, at distances 0.5 l .. r_e
// and lateral shifts of the particle lattice against the cells (GUIDE section 2). Then the wall
// force of Eq. 41 on the ideal hydrostatic lattice (issue 3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lattice_helpers.hpp"
#include "mps/shapes.hpp"
#include "mps/solver.hpp"

using namespace mps;

namespace {
double worst_wall_error(double li, double lc, const SolverParams& base) {
  double worst = 0.0;
  for (double shift : {0.0, 0.25, 0.5}) {
    Particles p;
    const double re = base.radius_factor * std::max(li, lc);
    const double w = 2.0 * re + 2 * lc;
    mps_test::add_particle_slab(p, li, 0.0, 3.5 * li + re, w, shift * lc, shift * lc);
    GhostCells c;
    const int layers = static_cast<int>(std::ceil(re / lc)) + 1;
    mps_test::add_cell_slab(c, lc, -layers * lc, 0.0, w + lc);
    SolverParams prm = base;
    prm.gravity = {0, 0, 0};
    Solver s(prm, p, {WallInfo{"floor", false, false}}, c);
    s.compute_number_density();
    const auto& q = s.particles();
    for (int layer = 0; layer < 3; ++layer) {
      const std::size_t i = mps_test::nearest(q, shift * lc, shift * lc, (layer + 0.5) * li);
      const double e = q.n[i] / s.n0(q.level[i]) - 1.0;
      if (std::fabs(e) > std::fabs(worst)) worst = e;
      if (layer == 0) {
        EXPECT_GT(s.wall_number_density()[i], 0.0);
      }
    }
  }
  return worst;
}
}  // namespace

TEST(WallDensity, FlatWallEveryParticleAndCellSize) {
  SolverParams prm;
  const double sizes_p[] = {1.0, 1.5, 2.0, 3.0};
  const double sizes_c[] = {1.0, 1.5, 2.0, 3.0};
  for (double li : sizes_p)
    for (double lc : sizes_c) {
      const double e = worst_wall_error(li, lc, prm);
      std::printf("particle %.1f cell %.1f: worst n/n0 - 1 = %+.4f\n", li, lc, e);
      EXPECT_LT(std::fabs(e), 0.02) << "particle " << li << " cell " << lc;
    }
}

TEST(WallDensity, SeedsEightWaySplitFailsAtThreeToOne) {
  // Why the split is generalised: 8 sub-cells of a 3x coarser cell misjudge the wall by > 2 %.
  SolverParams eight;
  eight.adaptive_split = false;
  const double e = worst_wall_error(1.0, 3.0, eight);
  std::printf("8-way split, particle 1 cell 3: worst n/n0 - 1 = %+.4f\n", e);
  EXPECT_GT(std::fabs(e), 0.02);
}

// ---- Eq. 41 on the ideal hydrostatic lattice: the discrete wall force without any dynamics ----
// Particles on the cubic lattice with P_i = rho g (H - z_i) exactly, ghost cells voxelised like a
// case file's tank and box. One pressure pass gives each particle's gradient and each cell's
// reaction (Eq. 41): what the scheme's wall force is in the state it should settle into.
namespace {
struct LatticeTank {
  double rel_error;   // block force / (rho g V) - 1
  double worst_grad;  // worst |grad P_i / (rho g) - e_z| over particles below the surface band
  double tank_over_weight;
};

LatticeTank lattice_tank(double l, double thickness, double block_y0, double block_y1) {
  const double H = 0.3, rho = 1000.0, g = 9.8;
  const Vec3 blo{0.09, block_y0, 0.09}, bhi{0.21, block_y1, 0.18};
  Particles p;
  const int nx = static_cast<int>(std::lround(0.3 / l)),
            ny = static_cast<int>(std::lround(thickness / l)),
            nz = static_cast<int>(std::lround(H / l));
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b)
      for (int c = 0; c < nz; ++c) {
        const double x = (a + 0.5) * l, y = (b + 0.5) * l, z = (c + 0.5) * l;
        if (x > blo[0] && x < bhi[0] && y > blo[1] && y < bhi[1] && z > blo[2] && z < bhi[2])
          continue;
        p.add(x, y, z, l);
      }
  GhostCells cells;
  // Tank height a whole number of cells, so that the side walls' cells continue the lattice.
  const double top = std::ceil(0.4 / l - 1e-9) * l;
  TankShape({0, 0, 0}, {0.3, thickness, top}, kDefaultRadiusFactor * l).voxelise(l, 0, cells);
  BoxShape(blo, {bhi[0] - blo[0], bhi[1] - blo[1], bhi[2] - blo[2]}).voxelise(l, 1, cells);
  SolverParams prm;
  prm.gravity = {0, 0, -g};
  Solver s(prm, p, {WallInfo{"tank", true, false}, WallInfo{"block", false, false}}, cells);
  auto& q = s.particles();
  for (std::size_t i = 0; i < q.size(); ++i) q.p[i] = rho * g * (H - q.z[i]);
  s.build_lists();
  std::vector<double> gx, gy, gz;
  s.pressure_gradient_pass(gx, gy, gz);
  LatticeTank r{};
  const double rgv = rho * g * (bhi[0] - blo[0]) * (bhi[1] - blo[1]) * (bhi[2] - blo[2]);
  r.rel_error = s.wall_force(1)[2] / rgv - 1.0;
  const double re = kDefaultRadiusFactor * l;
  for (std::size_t i = 0; i < q.size(); ++i)
    if (q.z[i] < H - re) {
      const double e = std::hypot(gx[i], gy[i], gz[i] + rho * g) / (rho * g);
      r.worst_grad = std::max(r.worst_grad, e);
    }
  r.tank_over_weight = -(s.wall_force(0)[2] + s.wall_force(1)[2]) / (s.total_mass() * g);
  return r;
}
}  // namespace

TEST(WallForce, HydrostaticLatticeIsAnEquilibriumAndAFreeBlockFeelsExactlyRhoGV) {
  // Block 2 layers clear of the tank's side walls: each block cell sees only fluid particles and
  // block cells within r_e, and the sum form with P_c = P_i + rho g.(x_c - x_i) gives
  // sum_c sum_i (P(z_i) + P(z_c)) (x_c - x_i) w / r^2 = rho g V_c per cell (pairs between block
  // cells cancel): the lattice value of the buoyancy is exact.
  const auto r = lattice_tank(0.015, 0.15, 0.03, 0.12);
  std::printf("free block, 15 mm: %+.2e, worst |grad P / rho g - e_z| %.2e, walls / weight %.4f\n",
              r.rel_error, r.worst_grad, r.tank_over_weight);
  EXPECT_LT(std::fabs(r.rel_error), 1e-9);
  EXPECT_LT(r.worst_grad, 1e-9);  // every particle below the surface band is in balance
}

TEST(WallForce, BlockAcrossTheTankLosesTheSideWallsShareFirstOrderInL) {
  // The block spans the tank's thickness (tests/fluid_mps/test_fluid_hydrostatic.cc): its cells
  // near the tank's y-walls miss the lattice beyond them, and the buoyancy falls short by the
  // force the y-walls' cells would exert as fluid, O(l / thickness): measured -8.13 % at 15 mm,
  // -5.42 % at 10 mm, -4.06 % at 7.5 mm. The test pins the lattice values and their order.
  const double e15 = lattice_tank(0.015, 0.09, 0.0, 0.09).rel_error;
  const double e10 = lattice_tank(0.01, 0.09, 0.0, 0.09).rel_error;
  std::printf("block across the tank: 15 mm %+.4f, 10 mm %+.4f (ratio %.3f)\n", e15, e10,
              e15 / e10);
  EXPECT_NEAR(e15, -0.0813, 0.001);
  EXPECT_NEAR(e15 / e10, 1.5, 0.02);  // first order: error proportional to l
}
