// How the rigid body moves: `structure.motion` chooses the class by name.
//   "free"        Newton-Euler dynamics of the chosen free degrees of freedom under the fluid
//                 force and moment, gravity and an optional linear spring/damper (mooring).
//   "prescribed"  a given sinusoidal translation and/or rotation (tests, wave makers, flaps);
//                 the fluid force is recorded, not applied.
// The pose is a reference point p (the centre of mass, or a pivot) and a rotation R; a node with
// body-frame offset r (its position minus p at t = 0) sits at p + R r and moves with v_p + w x R r.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fsi {
class CaseFile;
}

namespace fsi::rigid {

struct VoxelBody;

class Motion {
 public:
  virtual ~Motion() = default;
  /// Advances from t to t + dt under the fluid force F and moment T (about the reference point),
  /// both constant over the window (the staggered scheme's force for [T^n, T^n+1]).
  virtual void advance(double t, double dt, const Eigen::Vector3d& F, const Eigen::Vector3d& T) = 0;
  /// The longest step the integrator takes (s), 0 = any: it subcycles a longer window.
  virtual double max_substep() const { return 0; }
  virtual long substeps() const { return 0; }  // taken so far
  virtual void set_substeps(long) {}

  const Eigen::Vector3d& point() const { return p_; }
  const Eigen::Vector3d& point_velocity() const { return vp_; }
  const Eigen::Vector3d& omega() const { return w_; }
  Eigen::Matrix3d rotation() const { return q_.toRotationMatrix(); }
  /// Rotation angle from the initial orientation, rad.
  double angle() const { return 2 * std::atan2(q_.vec().norm(), std::abs(q_.w())); }
  /// The pose, its velocities and the substep count, for checkpoints (exact: the doubles as they
  /// are): p, v_p, omega, q (x y z w), substeps.
  std::vector<double> state() const;
  void set_state(const std::vector<double>& s);
  /// Positions and velocities (3N) of nodes with body-frame offsets `offsets` (3N).
  void nodes(const std::vector<double>& offsets, std::vector<double>& x,
             std::vector<double>& v) const;

 protected:
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), vp_ = Eigen::Vector3d::Zero(),
                  w_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
};

/// Mass properties of the voxelised body: mass from density and voxel volume, inertia tensor about
/// `about` (each voxel a cube: m h^2 / 6 about its centre, plus the parallel-axis term).
struct MassProperties {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};
MassProperties mass_properties(const VoxelBody& body, double density, const Eigen::Vector3d& about);

struct FreeMotionParams {
  MassProperties mass;    // inertia about `point`
  Eigen::Vector3d point;  // reference point: centre of mass or pivot
  bool pivot = false;     // true: rotation about a fixed pivot, no translation
  Eigen::Vector3d gravity{0, 0, -9.8};
  bool free_translation[3] = {false, false, false};
  bool free_rotation[3] = {false, false, false};
  Eigen::Vector3d stiffness = Eigen::Vector3d::Zero();  // N/m per axis, towards spring_origin
  /// Where the spring is relaxed: the reference point's position at which it pulls with no
  /// force (default: the initial point). Set apart from it, the spring carries a preload, e.g.
  /// the weight of a water column on a piston that starts at its equilibrium.
  std::optional<Eigen::Vector3d> spring_origin;
  Eigen::Vector3d damping = Eigen::Vector3d::Zero();  // N s/m per axis
  double max_substep = 0;                             // s, 0 = one step per window
  /// Velocity of the reference point at t = 0 (m/s): a body that enters the scene already moving,
  /// e.g. a cylinder started just above the water at its entry speed instead of being dropped.
  Eigen::Vector3d initial_velocity = Eigen::Vector3d::Zero();
};

class FreeMotion : public Motion {
 public:
  explicit FreeMotion(const FreeMotionParams& p);
  void advance(double t, double dt, const Eigen::Vector3d& F, const Eigen::Vector3d& T) override;
  double max_substep() const override { return prm_.max_substep; }
  long substeps() const override { return substeps_; }
  void set_substeps(long n) override { substeps_ = n; }

 private:
  Eigen::Vector3d acceleration(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& F) const;
  FreeMotionParams prm_;
  Eigen::Vector3d p0_, com_offset_;  // spring origin; centre of mass - pivot, body frame
  long substeps_ = 0;
};

struct PrescribedMotionParams {
  Eigen::Vector3d point;                                // reference point at t = 0 (pivot)
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();  // m
  double frequency = 1;                                 // Hz
  double phase = 0;                                     // rad
  double rotation_amplitude = 0;                        // rad, about `axis` through the point
  Eigen::Vector3d axis{0, 1, 0};
};

/// p(t) = p0 + A sin(2 pi f t + phase); R(t) = rotation by theta_A sin(2 pi f t + phase) about
/// `axis`; velocities are the exact derivatives.
class PrescribedMotion : public Motion {
 public:
  explicit PrescribedMotion(const PrescribedMotionParams& p);
  void advance(double t, double dt, const Eigen::Vector3d& F, const Eigen::Vector3d& T) override;

 private:
  void set(double t);
  PrescribedMotionParams prm_;
};

/// Reads structure.motion and its keys; `gravity` from the case, lengths already scaled.
std::unique_ptr<Motion> read_motion(const CaseFile& c, const VoxelBody& body,
                                    const Eigen::Vector3d& gravity, MassProperties* mass_out,
                                    Eigen::Vector3d* point_out);

}  // namespace fsi::rigid
