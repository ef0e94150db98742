// The free surface a falling body meets (output.analysis = "water_entry"): the level of the
// water under the body just before it arrives, measured from the particles.
//
// Why: a water-entry depth is measured from "the undisturbed free surface", and the references
// (BEM, delta+SPH) are incompressible, so theirs is the filled level. A weakly compressible
// column (Eq. 10) settles lower than the lattice it was filled with, by about g H^2 / (2 c^2)
// (9 mm for 1.32 m of water at c = 30 m/s), and a multi-resolution tank moves water between its
// levels while it settles (the 10 mm region of cases/water_entry_2d/multi.toml sank 3-4 cm below
// its 30 mm sides in 0.3 s: cases/water_entry_2d/README.md). Measured from the case's nominal
// surface, the depth then carries that offset, 0.1-0.3 D. This probe gives the level the body
// actually meets, so that the depth can be measured from it (scripts/water_entry_report.py).
//
//   level          median over the particle columns under the body (bins of the largest spacing
//                  among them, within the body's horizontal extent) of the top particle's
//                  z + l/2, the top of the water its lattice layer represents;
//   undisturbed    the level at the last sample at which the body's lowest node was farther
//                  above it than `reach` (the finest kernel radius r_e: closer, the body's wall
//                  cells enter the particles' sums, Eq. 33-36, and the surface feels the body);
//   contact        the time at which the lowest node reaches the undisturbed level,
//                  interpolated between the samples on each side.
// After the contact the level is no longer sampled (the body is in the water): the columns keep
// the undisturbed level.
#pragma once

#include <string>
#include <vector>

#include "fsi/output.hpp"
#include "fsi/state.hpp"
#include "mps/particles.hpp"

namespace mps {

class EntrySurfaceProbe {
 public:
  /// `reach` (m): the distance within which the body's cells act on the particles.
  explicit EntrySurfaceProbe(double reach) : reach_(reach) {}
  /// Samples at time t: particles and the body's node positions (3N, x y z).
  /// Returns {level under the body, lowest node's z}.
  std::vector<double> sample(const Particles& p, const std::vector<double>& nodes, double t);
  std::vector<std::string> columns() const { return {"surface_under_body_z", "body_bottom_z"}; }
  /// The block "water_entry_surface": surface_z_m (undisturbed level), sampled_at_s,
  /// contacted, contact_time_s, reach_m, columns.
  void summarise(fsi::Json& j) const;
  /// Checkpoint (checkpoint.cc): the samples the contact is found from, under `key`/.
  void save(fsi::State& st, const std::string& key) const;
  void load(const fsi::State& st, const std::string& key);

  bool contacted() const { return t_contact_ >= 0.0; }
  double undisturbed_level() const { return level_; }
  double contact_time() const { return t_contact_; }

 private:
  double reach_;
  double level_ = 0.0;     // undisturbed level (or the latest, before the body is within reach)
  double level_t_ = -1.0;  // the time it was sampled (-1: none yet)
  double t_prev_ = -1.0, bottom_prev_ = 0.0;  // the previous sample's time and lowest node
  double t_contact_ = -1.0;                   // -1: not yet
  long columns_ = 0;  // particle columns the undisturbed level is the median of
};

}  // namespace mps
