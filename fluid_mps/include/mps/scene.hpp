// A scene read from the case file: the solver with its particles and walls, the prescribed wall
// motions, and what the output needs. Every key is documented in fluid_mps/README.md.
#pragma once

#include "fsi/motion_table.hpp"

#include <memory>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "mps/shapes.hpp"
#include "mps/solver.hpp"

namespace mps {

/// A wall body moved by a prescribed law through the hexahedral-body API (the path a coupled
/// structure uses): "translate" x = x0 + v t, or "oscillate" x = x0 + A sin(2 pi f t).
struct PrescribedMotion {
  int body = 0;
  std::string kind;  // "translate", "oscillate" or "table"
  Vec3 velocity{0, 0, 0}, amplitude{0, 0, 0};
  double frequency = 0.0;
  /// "table": the displacement s(t) of fsi::MotionTable along `direction` (a unit vector).
  std::shared_ptr<const fsi::MotionTable> table;
  Vec3 direction{0, 0, 1};
  std::vector<double> x0;  // initial node positions
  /// Sets the body's node positions and velocities at time t.
  void apply(Solver& s, double t) const;
};

struct Scene {
  std::unique_ptr<Solver> solver;
  std::vector<PrescribedMotion> motions;
  double end_time = 0.0;
  double coarsen = 1.0;
  std::vector<double> wall_volume;  // per wall, sum of its cells' volumes at the start
  void apply_motions(double t) {
    for (const auto& m : motions) m.apply(*solver, t);
  }

  /// A tank's inner (water) box, open at the top, and its case-file key ("fluid.wall[0]").
  struct Tank {
    std::string key;
    Vec3 lo{0, 0, 0}, hi{0, 0, 0};
  };
  std::vector<Tank> tanks;
  /// The walls as read (the moving ones at their initial position), with their keys.
  std::vector<std::unique_ptr<Shape>> wall_shapes;
  std::vector<std::string> wall_keys;
  Vec3 domain_lo{0, 0, 0}, domain_hi{0, 0, 0};

  /// Whether p lies in some tank's footprint at or above its floor (within `tol`, m).
  bool inside_a_tank(const Vec3& p, double tol) const;
  /// Refuses a coupled structure placed where the fluid cannot hold it, before it becomes a
  /// wall: an interface node outside the tanks or the domain, an interface cell inside a wall.
  /// `x`: node positions (3 per node), `cells`: 8 node indices per hexahedron (a plane scene's
  /// unit-depth extrusion, plane_body.hpp: y is then not checked, the walls' sections are).
  /// Throws fsi::InputError naming the node or cell and the wall.
  void check_body(const std::vector<double>& x, const std::vector<std::uint32_t>& cells) const;
};

/// Reads [fluid] (and the top-level coarsen, end_time, gravity) and builds the scene. Throws
/// fsi::InputError naming the key for bad input. The caller reads [output] and calls
/// check_all_used().
Scene build_scene(const fsi::CaseFile& cf);

}  // namespace mps
