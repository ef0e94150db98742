// The free surface of a particle lattice, column by column: the highest particle of each column
// (bins of `bin` in x and y) gives z + l/2, the top of the water its lattice layer represents.
// Shared by the probes that read a level off the particles (draft_probe.hpp: the surface beside
// a floating body; entry_surface_probe.hpp: the surface under a falling one).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <utility>

#include "mps/particles.hpp"

namespace mps {

/// Column (x bin, y bin) -> top of its highest particle, over the particles i with keep(i).
template <class Keep>
std::map<std::pair<long, long>, double> surface_columns(const Particles& p, double bin,
                                                        Keep&& keep) {
  std::map<std::pair<long, long>, double> top;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!keep(i)) continue;
    const std::pair<long, long> key{std::lround(std::floor(p.x[i] / bin)),
                                    std::lround(std::floor(p.y[i] / bin))};
    const double z = p.z[i] + 0.5 * p.l[i];
    auto it = top.find(key);
    if (it == top.end())
      top.emplace(key, z);
    else
      it->second = std::max(it->second, z);
  }
  return top;
}

}  // namespace mps
