// Water entry of a rigid body (seed section 5.2: a horizontal cylinder entering still water):
// the penetration depth of the body's lowest point below the undisturbed free surface, the fluid
// force on it, and the depth curve against reference curves (t sqrt(g/D), depth/D) and against
// a finer run of the same scene. Chosen by a [structure.water_entry] section:
//
//   surface_z    undisturbed free surface, m
//   diameter     D, the length scale of t sqrt(g/D) and depth/D, m
//   fine_run     optional: a finer run's structure output folder (its water_entry.csv), relative
//                to the current directory; gives depth_rmse_vs_fine_over_D
//   [[structure.water_entry.reference]]  name, file (t sqrt(g/D), depth/D rows, '#' comments,
//                relative to the case file), skip_rows (data rows to drop first, default 0)
//
// The lowest point is the lowest voxel face of the body at t = 0 (what the fluid's ghost cells
// see) moved with the body's vertical displacement: valid for a body that does not rotate.
// Time since impact: the time at which the depth crosses zero, interpolated between exchanges.
#pragma once

#include <string>
#include <vector>

#include "fsi/output.hpp"

namespace fsi {
class CaseFile;
class State;
}  // namespace fsi

namespace fsi::rigid {

/// A curve of (x, y) points sorted by x; linear interpolation inside its range.
struct Curve {
  std::string name, path;
  std::vector<double> x, y;
  double at(double xq) const;
  double x_min() const { return x.front(); }
  double x_max() const { return x.back(); }
};

/// Reads columns `xcol`, `ycol` of a CSV file with a header line (a run's water_entry.csv).
Curve read_csv_columns(const std::string& name, const std::string& path, const std::string& xcol,
                       const std::string& ycol);

/// Reads a two-column text file (comma or blank separated; '#' lines are comments), drops the
/// first `skip_rows` data rows, sorts by the first column. Throws InputError naming the file.
Curve read_curve(const std::string& name, const std::string& path, int skip_rows);

/// RMSE and largest |a - b| over the common x range of two curves, on `samples` uniform points.
struct CurveError {
  double rmse = 0, max_abs = 0, from = 0, to = 0;
  bool overlap = false;
};
CurveError compare_curves(const Curve& a, const Curve& b, int samples = 400);

class WaterEntryProbe {
 public:
  /// Reads [structure.water_entry]; `lowest_z0` is the body's lowest point at t = 0, `g` the
  /// gravity's magnitude. Throws InputError for a missing or unreadable file.
  WaterEntryProbe(const CaseFile& c, double lowest_z0, double g);

  /// One sample at simulated time t: vertical displacement of the body since t = 0, its vertical
  /// velocity and the fluid force's z component.
  void sample(double t, double dz, double vz, double force_z);

  /// Writes water_entry.csv (t since impact, depth, force_z, t sqrt(g/D), depth/D) into `dir`
  /// (callable at any time: a failed run keeps what it had).
  void write_csv(const std::string& dir) const;
  /// Adds the "water_entry" figures to the summary.
  void summarise(Json& j) const;

  /// The samples and the impact (time, velocity) into / out of a checkpoint (issue 18): a
  /// restarted run's water_entry.csv and figures then cover the whole run.
  void save_state(State& st) const;
  void load_state(const State& st);

  double impact_time() const { return t_impact_; }
  bool impacted() const { return t_impact_ >= 0; }

 private:
  Curve scaled() const;  // (t sqrt(g/D), depth/D) after impact
  double surface_z_ = 0, D_ = 0, z_low0_ = 0, tscale_ = 1;
  std::vector<Curve> refs_;
  std::string fine_csv_;
  Curve fine_;
  std::vector<double> t_, depth_, vz_, fz_;
  double t_impact_ = -1, v_impact_ = 0;
};

}  // namespace fsi::rigid
