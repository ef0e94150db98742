// Fluid particles, structure of arrays: one contiguous array per quantity, so that every pass of
// the solver streams only what it needs and each particle writes only its own entries.
#pragma once

#include <cstdint>
#include <vector>

namespace mps {

struct Particles {
  std::vector<double> x, y, z;     // position (m)
  std::vector<double> vx, vy, vz;  // velocity (m/s)
  std::vector<double> p;           // pressure (Pa), Eq. 10
  std::vector<double> n;           // particle number density n* (Eq. 16 + Eq. 33)
  /// Density (kg/m^3) evolved by the continuity equation (SolverParams::DensityModel::
  /// Continuity); 0 until the solver sets it to the reference density. Unused by the seed's
  /// summation (Eq. 16), where n*/n0 plays its part.
  std::vector<double> rho;
  std::vector<double> l;              // spacing l_i (m), fixed for each particle (Eq. 11-12)
  std::vector<std::int32_t> level;    // index into the solver's list of distinct spacings
  std::vector<std::int32_t> home;     // start level; zones merge fine particles back to it
  std::vector<std::uint8_t> surface;  // 1 where n* < beta n0 (Eq. 9)
  std::vector<std::int64_t> id;       // original index, kept through reordering

  std::size_t size() const { return x.size(); }
  void add(double px, double py, double pz, double spacing) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    vx.push_back(0.0);
    vy.push_back(0.0);
    vz.push_back(0.0);
    p.push_back(0.0);
    n.push_back(0.0);
    rho.push_back(0.0);
    l.push_back(spacing);
    level.push_back(0);
    home.push_back(0);
    surface.push_back(0);
    id.push_back(static_cast<std::int64_t>(id.size()));
  }
  /// Applies a permutation: new[k] = old[perm[k]] for every array. A perm with fewer entries
  /// than particles selects (and orders) those it names: the others are dropped.
  void permute(const std::vector<std::int32_t>& perm);
};

}  // namespace mps
