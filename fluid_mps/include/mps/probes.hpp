// What a scene measures while it runs (chosen by [output] analysis = "..."): the hydrostatic
// tank's pressure and energy figures, the dam break's surge front. Each probe adds columns to
// timeseries.csv and figures to summary.json.
#pragma once

#include <array>
#include <string>
#include <unordered_map>
#include <vector>

#include "fsi/output.hpp"
#include "fsi/state.hpp"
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
  /// Checkpoint (checkpoint.cc): what the probe accumulated, under `key`/.
  void save(fsi::State& st, const std::string& key) const;
  void load(const fsi::State& st, const std::string& key);
  double depth() const { return H_; }
  double floor_z() const { return z0_; }

 private:
  double z0_ = 0, H_ = 0, MgH_ = 0, rho_g_ = 0, from_ = 0;
  double ke_max_ = 0, ke_last_ = 0;
  double sum_bottom_ = 0, sum_rms_ = 0;
  long samples_ = 0;
  // Per resolution level: the sum over the window's samples of the level's mean
  // (P - rho g (H - z)) / (rho g H) off the free surface, and the samples it had particles in
  // (summary "pressure_rel_error_by_level": a level interface's pressure step shows as the
  // levels' difference).
  std::vector<double> level_sum_;
  std::vector<std::int64_t> level_samples_;
  // Eq. 41 force of each wall split by its cells' normal class (x-, x+, y-, y+, z-, z+, other:
  // edges, corners, cells without a normal), summed over the averaging window: which faces carry
  // the weight (summary "wall_faces").
  static constexpr int kFaceClasses = 7;
  std::vector<int> cell_class_;
  std::vector<std::array<double, 3 * kFaceClasses>> face_sum_;
  std::vector<std::string> wall_names_;
  std::vector<std::array<int, kFaceClasses>> face_cells_;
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
  /// Checkpoint (checkpoint.cc): what the probe accumulated, under `key`/.
  void save(fsi::State& st, const std::string& key) const;
  void load(const fsi::State& st, const std::string& key);

 private:
  struct Reference {
    std::string name, path;
    std::vector<double> t, z;
  };
  double x0_ = 0, z0_ = 0, L_ = 1, tscale_ = 1;
  std::vector<double> t_, front_;
  std::vector<Reference> refs_;
};

/// Coupled scenes with a thin structure (cases/dam_break_elastic): fluid particles whose centre
/// lies inside one of the moving body's hexahedra (each split into the six tetrahedra about its
/// 0-6 diagonal, as HexBody::volume does). The ghost-cell pressure (Eq. 33-37) should keep every
/// particle out; a particle that passes through a thin wall has to be inside it for several
/// steps, so counting every step catches it. A particle that leaves the body through a face
/// facing away from the one it entered by (outward normals at more than 120 degrees) has gone
/// THROUGH it; one that pops back out where it came in has only grazed it.
/// [output] check_penetration = true enables it.
class PenetrationProbe {
 public:
  std::vector<std::string> columns() const {
    return {"particles_inside_structure", "particles_through_structure"};
  }
  /// Counts the particles inside `body` now; remembers which ones (by Particles::id) ever were.
  std::vector<double> sample(const Particles& p, const HexBody& body, double t);
  void summarise(fsi::Json& j) const;
  /// Checkpoint (checkpoint.cc): what the probe accumulated, under `key`/.
  void save(fsi::State& st, const std::string& key) const;
  void load(const fsi::State& st, const std::string& key);

 private:
  struct Inside {
    std::uint32_t cell;          // the hexahedron it was last found in
    std::array<double, 3> n_in;  // outward normal of the face it entered by
  };
  std::vector<std::int64_t> ever_;  // sorted ids of the particles ever found inside
  std::unordered_map<std::int64_t, Inside> inside_;
  std::vector<double> prev_;           // 3 per particle id: its position at the previous sample
  std::vector<std::uint8_t> surface_;  // 6 per cell: the face is on the body's surface
  long max_inside_ = 0, steps_with_ = 0, samples_ = 0, through_ = 0;
  double first_through_t_ = -1.0;
  double first_t_ = -1.0;
  // Bins of the hexahedra's bounding boxes, rebuilt every sample (the body moves).
  std::vector<std::uint32_t> bin_start_, bin_cells_;
};

}  // namespace mps
