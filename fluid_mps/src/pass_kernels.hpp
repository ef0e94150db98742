// Small kernels shared by the solver's pair passes (solver.cc, density_pass.cc, ...): internal to
// fluid_mps, not part of its public headers.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "mps/solver.hpp"

namespace mps::detail {

// Sub-cell order for a ghost cell of size lc seen by a particle of spacing li (Eq. 31-32).
inline int wall_split_order(const SolverParams& prm, double li, double lc) {
  if (!prm.adaptive_split) return lc > li * (1.0 + 1e-9) ? 2 : 1;
  const int m = static_cast<int>(std::ceil(lc / li - 0.2));
  return m < 1 ? 1 : m;
}

// One integration point of a wall as seen by particle i (Eq. 30, or one sub-cell of Eq. 31-32:
// the solver's wall views hold cells already split for each resolution level). f(dx, dy, dz,
// 1/r^2, w) gets the vector from i to the point and the weight including V_point / V_i.
template <class F>
inline void wall_point(double dx, double dy, double dz, double rei, double rfloor, double ratio,
                       F&& f) {
  const double r2 = dx * dx + dy * dy + dz * dz;
  if (r2 >= rei * rei) return;
  const double r = std::max(std::sqrt(r2), rfloor);
  f(dx, dy, dz, 1.0 / (r * r), (rei / r - 1.0) * ratio);
}

// Particle shifting's concentration gradient, <grad C>_i = (1 / m0) sum_j s(r_ij) r_ij with
// s(r) = -w_s'(r) / r for the smooth weight w_s = (1 - r / r_e)^2 and m0 = sum w_s over the
// lattice (Solver::shift_norm_): the MPS weight r_e / r - 1 is singular, its gradient dominated
// by the nearest neighbour, so that shifting by it pushes close pairs apart instead of levelling
// the concentration.
inline double shift_weight(double r, double re) { return 2.0 * (1.0 - r / re) / (re * r); }

// SolverParams::wall_normal_terms. The axes in which particle i's wall is invariant: those in
// which no wall point within its radius has a wetted-surface normal component (a particle by a
// side wall x = 0: y and z; by the floor too: y). Bit a set = keep axis a. A particle that sees
// a cell without a normal keeps every axis.
template <class Normal>
inline unsigned wall_axes(const std::int32_t* idx, std::size_t count, const double* px,
                          const double* py, const double* pz, const std::int32_t* parent, double xi,
                          double yi, double zi, double rei2, Normal&& normal) {
  constexpr double kTiny = 1e-6;
  unsigned keep = 0;
  for (std::size_t q = 0; q < count; ++q) {
    const std::int32_t pt = idx[q];
    const double dx = px[pt] - xi, dy = py[pt] - yi, dz = pz[pt] - zi;
    if (dx * dx + dy * dy + dz * dz >= rei2) continue;
    double n[3];
    normal(parent[pt], n);
    const unsigned k = (std::fabs(n[0]) > kTiny ? 1u : 0u) | (std::fabs(n[1]) > kTiny ? 2u : 0u) |
                       (std::fabs(n[2]) > kTiny ? 4u : 0u);
    keep |= k == 0 ? 7u : k;
    if (keep == 7u) break;
  }
  return keep;
}

inline void mask_axes(unsigned keep, double& x, double& y, double& z) {
  if (!(keep & 1u)) x = 0.0;
  if (!(keep & 2u)) y = 0.0;
  if (!(keep & 4u)) z = 0.0;
}

}  // namespace mps::detail
