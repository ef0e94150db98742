// Kernel (Eq. 4, 13-15), n0 and lambda0 per level, and the multi-resolution number density at an
// interface between resolutions (ratios 2:1 and 1.5:1, and 3:1 for the generalised split).
#include "mps/kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "lattice_helpers.hpp"
#include "mps/solver.hpp"

using namespace mps;

TEST(Kernel, WeightOfEq4) {
  EXPECT_DOUBLE_EQ(kernel_weight(1.0, 2.9), 1.9);
  EXPECT_DOUBLE_EQ(kernel_weight(2.0, 2.9), 0.45);
  EXPECT_DOUBLE_EQ(kernel_weight(2.9, 2.9), 0.0);
  EXPECT_DOUBLE_EQ(kernel_weight(3.5, 2.9), 0.0);
  // The distance floor keeps a coincident pair finite.
  EXPECT_DOUBLE_EQ(kernel_weight(0.0, 2.9, 0.1), 28.0);
}

TEST(Kernel, N0IsScaleFreeAndLambda0ScalesWithSpacingSquared) {
  const auto a = lattice_constants(0.01), b = lattice_constants(0.015), c = lattice_constants(0.02);
  // n0 of a cubic lattice with k = 2.9 (sum of Eq. 4 over the 122 neighbours within 2.9 l).
  EXPECT_NEAR(a.n0, 43.9456, 1e-3);
  EXPECT_NEAR(b.n0, a.n0, 1e-9 * a.n0);
  EXPECT_NEAR(c.n0, a.n0, 1e-9 * a.n0);
  EXPECT_NEAR(a.lambda0 / (0.01 * 0.01), 2.91593, 1e-4);
  EXPECT_NEAR(b.lambda0 / a.lambda0, 2.25, 1e-9);
  EXPECT_NEAR(c.lambda0 / a.lambda0, 4.0, 1e-9);
}

TEST(Kernel, VirtualSplitOffsets) {
  const auto s = VirtualSplit::make(2);
  ASSERT_EQ(s.off.size(), 8u);
  for (const auto& o : s.off)
    for (double v : o) EXPECT_DOUBLE_EQ(std::fabs(v), 0.25);
  const auto seed = VirtualSplit::make(2, 0.5);
  for (const auto& o : seed.off)
    for (double v : o) EXPECT_DOUBLE_EQ(std::fabs(v), 0.125);
  EXPECT_EQ(VirtualSplit::make(3).off.size(), 27u);
  EXPECT_EQ(split_order(1.0, 2.0), 2);
  EXPECT_EQ(split_order(1.0, 1.5), 2);
  EXPECT_EQ(split_order(1.0, 3.0), 3);
}

namespace {
// n/n0 - 1 of the particle nearest to the interface on each side of a fine half-space (z > 0,
// spacing lf) over a coarse one (z < 0, spacing lc), for a lateral shift of the fine lattice.
struct InterfaceError {
  double fine, coarse;
};
InterfaceError interface_error(double lf, double lc, double shift, SolverParams prm,
                               int layer_f = 0, int layer_c = 0) {
  Particles p;
  const double w = 3.2 * lc * 2;
  mps_test::add_particle_slab(p, lf, 0.0, 3.5 * lc * 2, w, shift * lf, shift * lf);
  const int mc = static_cast<int>(std::ceil(3.5 * 2 * lc / lc));
  mps_test::add_particle_slab(p, lc, -mc * lc, 0.0, w);
  prm.gravity = {0, 0, 0};
  Solver s(prm, p, {}, GhostCells{});
  s.compute_number_density();
  const auto& q = s.particles();
  const std::size_t f = mps_test::nearest(q, shift * lf, shift * lf, (layer_f + 0.5) * lf);
  const std::size_t c = mps_test::nearest(q, 0, 0, -(layer_c + 0.5) * lc);
  return {q.n[f] / s.n0(q.level[f]) - 1.0, q.n[c] / s.n0(q.level[c]) - 1.0};
}
}  // namespace

TEST(MultiResolution, InterfaceNumberDensity2to1And1p5to1) {
  // The figures: a fine particle within 1 % and a coarse one within 2 % of n0.
  SolverParams prm;
  for (double ratio : {2.0, 1.5}) {
    for (double shift : {0.0, 0.5}) {
      for (int layer = 0; layer < 3; ++layer) {
        const auto e = interface_error(1.0, ratio, shift, prm, layer, layer);
        EXPECT_LT(std::fabs(e.fine), 0.01) << "ratio " << ratio << " layer " << layer;
        EXPECT_LT(std::fabs(e.coarse), 0.02) << "ratio " << ratio << " layer " << layer;
      }
    }
  }
}

TEST(MultiResolution, SubCubeCentresBeatTheSeedsEighthOffset) {
  // GUIDE open question: virtual points at +/- l/4 (sub-cube centres) or +/- l/8 (as printed).
  SolverParams quarter, eighth;
  eighth.adaptive_split = false;
  eighth.split_offset_scale = 0.5;
  quarter.adaptive_split = false;
  // Shift 0.5: the fine lattice is the one the coarse cubes split into.
  const auto q = interface_error(1.0, 2.0, 0.5, quarter);
  const auto e = interface_error(1.0, 2.0, 0.5, eighth);
  EXPECT_LT(std::fabs(q.fine), 1e-9);  // l/4 reproduces the fine lattice exactly at 2:1
  EXPECT_GT(std::fabs(e.fine), 0.01);  // l/8 misses it by more than 1 %
  RecordProperty("fine_error_quarter", std::to_string(q.fine));
  RecordProperty("fine_error_eighth", std::to_string(e.fine));
  std::printf("2:1 interface, fine particle n/n0-1: l/4 %+.4f, l/8 %+.4f\n", q.fine, e.fine);
}

TEST(MultiResolution, ThreeToOneNeedsTheGeneralisedSplit) {
  SolverParams adaptive, eight;
  eight.adaptive_split = false;
  const auto a = interface_error(1.0, 3.0, 0.0, adaptive);
  const auto b = interface_error(1.0, 3.0, 0.0, eight);
  std::printf("3:1 interface, fine particle n/n0-1: 27-way %+.4f, 8-way %+.4f\n", a.fine, b.fine);
  EXPECT_LT(std::fabs(a.fine), 0.01);
  EXPECT_LT(std::fabs(a.coarse), 0.02);
  EXPECT_GT(std::fabs(b.fine), std::fabs(a.fine));
}
