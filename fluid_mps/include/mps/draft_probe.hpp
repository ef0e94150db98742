// The draft of a floating body (output.analysis = "floating"): how deep its lowest point sits
// below the undisturbed free surface, measured from the particles, against Archimedes.
//
//   surface level  mean over particle columns (bins of the largest spacing in x and y) farther
//                  than `margin` from the body's horizontal extent of the top particle's
//                  z + l/2 (the top of the water its lattice layer represents);
//   body bottom    the lowest interface node;
//   draft          surface level - body bottom, averaged over the samples after `average_from`.
// A second figure, the hydrostatic head: a least-squares line P = a + b z through the pressures
// of the non-surface particles in those columns over the averaging window; its zero, -a / b, is
// the level the pressure field (which is what carries the body, Eq. 41) sees as the surface.
// The two differ where the top particle layers pack closer than l (explicit MPS clamps the
// pressure of surface particles to 0, Eq. 9, so they settle into the layer below).
// Archimedes for an upright body with vertical sides (a box, a vertical cylinder):
// draft = (rho_body / rho_water) x height.
#pragma once

#include <string>
#include <vector>

#include "fsi/output.hpp"
#include "fsi/state.hpp"
#include "mps/particles.hpp"

namespace mps {

class DraftProbe {
 public:
  /// `margin` (m): particles closer than this (horizontally) to the body's extent are not free
  /// surface; `average_from` (s): start of the averaging window.
  DraftProbe(double margin, double average_from) : margin_(margin), from_(average_from) {}
  /// Samples at time t: particles and the body's node positions (3N).
  /// `rho_g`: density x |gravity| (for the slope check of the hydrostatic line).
  std::vector<double> sample(const Particles& p, const std::vector<double>& nodes, double t,
                             double rho_g);
  std::vector<std::string> columns() const { return {"surface_z", "body_bottom_z", "draft"}; }
  /// draft_m (the mean), draft_expected_m, draft_rel_error, surface_z_m, the hydrostatic-head
  /// figures (surface_z_from_pressure_m, draft_from_pressure_m, pressure_slope_over_rho_g),
  /// samples.
  void summarise(fsi::Json& j, double expected) const;
  /// Checkpoint (checkpoint.cc): what the probe accumulated, under `key`/.
  void save(fsi::State& st, const std::string& key) const;
  void load(const fsi::State& st, const std::string& key);
  double mean_draft() const { return n_ ? sum_ / static_cast<double>(n_) : 0.0; }

 private:
  double margin_, from_;
  double sum_ = 0.0, sum_surface_ = 0.0, sum_bottom_ = 0.0;
  long n_ = 0;
  double rho_g_ = 0.0;  // set by the caller through sample()
  // Least-squares sums of P against z (averaging window).
  double s1_ = 0.0, sz_ = 0.0, szz_ = 0.0, sp_ = 0.0, szp_ = 0.0;
};

}  // namespace mps
