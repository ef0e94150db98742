// What a scene measures while it runs (chosen by [output] analysis = "..."): the hydrostatic
// tank's pressure and energy figures, the dam break's surge front. Each probe adds columns to
// timeseries.csv and figures to summary.json.
#pragma once

#include <string>
#include <vector>

#include "fsi/output.hpp"
#include "mps/solver.hpp"

namespace mps {

/// Hydrostatic tank: p = rho g (H - z) (seed section 5.1).
class HydrostaticProbe {
 public:
  /// Takes the floor z0 and the depth H from the initial particles; samples averages after
  /// `average_from` (s).
  HydrostaticProbe(const Solver& s, double average_from);
  std::vector<std::string> columns() const {
    return {"bottom_pressure_rel_error", "pressure_rms_rel_error", "kinetic_energy_over_MgH"};
  }
  /// Values for the timeseries row; accumulates the averages when t >= average_from.
  std::vector<double> sample(const Solver& s);
  void summarise(fsi::Json& j) const;
  double depth() const { return H_; }
  double floor_z() const { return z0_; }

 private:
  double z0_ = 0, H_ = 0, MgH_ = 0, rho_g_ = 0, from_ = 0;
  double ke_max_ = 0, ke_last_ = 0;
  double sum_bottom_ = 0, sum_rms_ = 0;
  long samples_ = 0;
};

/// Dam break: front_x = the leading edge of the water on the floor, from the upstream wall.
class DamBreakProbe {
 public:
  DamBreakProbe(const Solver& s, double length_scale);
  std::vector<std::string> columns() const { return {"front_x", "t_scaled", "front_scaled"}; }
  std::vector<double> sample(const Solver& s);
  /// Compares with a reference file of (t sqrt(2 g / L), Z / L) rows ('#' comments): RMSE of the
  /// front in units of L over the common time range.
  void add_reference(const std::string& name, const std::string& path);
  void summarise(fsi::Json& j) const;

 private:
  struct Reference {
    std::string name, path;
    std::vector<double> t, z;
  };
  double x0_ = 0, z0_ = 0, L_ = 1, tscale_ = 1;
  std::vector<double> t_, front_;
  std::vector<Reference> refs_;
};

}  // namespace mps
