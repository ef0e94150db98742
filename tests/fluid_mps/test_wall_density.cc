// Ghost-cell quadrature (Eq. 29-33): a particle near a flat wall must see n_fluid + n_wall = n0
// within 2 % for every combination of particle spacing and cell size, at distances 0.5 l .. r_e
// and lateral shifts of the particle lattice against the cells (GUIDE section 2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "lattice_helpers.hpp"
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
