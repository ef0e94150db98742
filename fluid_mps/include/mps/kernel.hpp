// The MPS weight function and the multi-resolution virtual split (Eq. 4, 12-15, 30-32).
//
// Everything here is a pure function of distances and spacings so that it can be unit-tested and
// inlined into the pair loops of the solver.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "mps/dimension.hpp"

namespace mps {

/// Effective-radius factor k of Eq. 12 (r_e,i = k l_i); the seed uses 2.9.
constexpr double kDefaultRadiusFactor = 2.9;

/// Eq. 4: w(r) = r_e / r - 1 for r < r_e, else 0. The kernel is singular at r = 0; distances are
/// floored at `r_floor` (a small fraction of the spacing, see SolverParams::r_floor_fraction) so
/// that two points that momentarily coincide give a large but finite weight.
inline double kernel_weight(double r, double re, double r_floor = 0.0) {
  if (r >= re) return 0.0;
  const double rr = r > r_floor ? r : r_floor;
  return re / rr - 1.0;
}

/// How a coarser neighbour (particle j or ghost cell c with l_j > l_i) is split into virtual
/// points as seen by a finer particle i (Eq. 14-15 and 31-32).
///
/// The seed places 8 virtual points at x_j +/- l_j/8 per axis. Our tests
/// (tests/fluid_mps/test_kernel.cc, test_wall_density.cc) show that the sub-cube centres
/// x_j +/- l_j/4 reproduce n0 far better: a fine particle next to a 2:1 coarse half-space gets
/// n/n0 - 1 = -0.2 % with l/4 against -2.7 % with l/8. We use the sub-cube centres and generalise
/// the 8-way split to m^3 sub-cubes with m = ceil(l_j / l_i) (m = 2 for ratios up to 2:1, so the
/// seed's 8-way split, and m = 3 for 3:1, which brings a 3:1 wall from -3.1 % to within 1 %).
/// In 2D (Dimension::plane) the split is m x m sub-squares in the x-z plane (y offsets 0), each
/// 1 / m^2 of the coarse particle's area: the same sub-cell centres, +/- l/4 for m = 2.
struct VirtualSplit {
  int m = 2;                               // sub-cubes per axis
  std::vector<std::array<double, 3>> off;  // offsets in units of the coarse spacing
  double volume_fraction = 0.125;          // V_vir / V_j = 1 / m^3 (2D: 1 / m^2)

  /// Split into m^3 sub-cubes (2D: m^2 sub-squares); `offset_scale` = 1 gives the sub-cube
  /// centres (for m = 2: +/- 1/4). The seed's literal +/- l/8 is m = 2 with offset_scale = 0.5
  /// (kept for the comparison test).
  static VirtualSplit make(int m, double offset_scale = 1.0, Dimension dim = {}) {
    VirtualSplit s;
    s.m = m;
    s.volume_fraction = 1.0 / dim.split_points(m);
    const int mb = dim.plane() ? 1 : m;  // 2D: one "layer" along y, at offset 0
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < mb; ++b)
        for (int c = 0; c < m; ++c) {
          auto o = [&](int q) { return offset_scale * ((q + 0.5) / m - 0.5); };
          s.off.push_back({o(a), dim.plane() ? 0.0 : o(b), o(c)});
        }
    return s;
  }
};

/// Sub-cubes per axis for a coarse neighbour of spacing lj seen by a particle of spacing li < lj.
inline int split_order(double li, double lj) {
  const int m = static_cast<int>(std::ceil(lj / li - 1e-9));
  return m < 2 ? 2 : m;
}

/// n0 and lambda0 (Eq. 5 and 8) of a particle in a full cubic lattice of spacing l with
/// r_e = k l: the constant particle number density and the Laplacian parameter. n0 does not
/// depend on l; lambda0 scales with l^2 (it has units of length squared), so every resolution
/// level gets its own lambda0 (GUIDE section 2). In 2D the lattice is the square lattice of the
/// x-z plane (for k = 2.9: n0 = 16.08 against 43.95 in 3D).
struct LatticeConstants {
  double n0 = 0.0;
  double lambda0 = 0.0;
};
LatticeConstants lattice_constants(double spacing, double k = kDefaultRadiusFactor,
                                   Dimension dim = {});

}  // namespace mps
