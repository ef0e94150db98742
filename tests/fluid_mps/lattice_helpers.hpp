// Lattices of particles and ghost cells for the fluid_mps tests.
#pragma once

#include <cmath>
#include <cstdint>

#include "mps/ghost_cells.hpp"
#include "mps/particles.hpp"
#include "mps/solver.hpp"

namespace mps_test {

/// Adds a cubic lattice of spacing l filling the slab zlo < z < zhi, |x|, |y| < half_width,
/// shifted laterally by (ox, oy); layers at zlo + l/2, zlo + 3l/2, ...
inline void add_particle_slab(mps::Particles& p, double l, double zlo, double zhi,
                              double half_width, double ox = 0.0, double oy = 0.0) {
  const int m = static_cast<int>(std::ceil(half_width / l));
  for (double z = zlo + 0.5 * l; z < zhi; z += l)
    for (int i = -m; i <= m; ++i)
      for (int j = -m; j <= m; ++j) p.add(ox + i * l, oy + j * l, z, l);
}

inline void add_cell_slab(mps::GhostCells& c, double l, double zlo, double zhi, double half_width,
                          double ox = 0.0, double oy = 0.0) {
  const int m = static_cast<int>(std::ceil(half_width / l));
  for (double z = zhi - 0.5 * l; z > zlo; z -= l)
    for (int i = -m; i <= m; ++i)
      for (int j = -m; j <= m; ++j) c.add(ox + (i + 0.5) * l, oy + (j + 0.5) * l, z, l * l * l, 0);
}

/// Index (after the solver's reordering) of the particle nearest to (x, y, z).
inline std::size_t nearest(const mps::Particles& p, double x, double y, double z) {
  std::size_t best = 0;
  double bd = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d =
        (p.x[i] - x) * (p.x[i] - x) + (p.y[i] - y) * (p.y[i] - y) + (p.z[i] - z) * (p.z[i] - z);
    if (d < bd) bd = d, best = i;
  }
  return best;
}

}  // namespace mps_test
