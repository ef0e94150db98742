#include "motion.hpp"

#include <cmath>
#include <sstream>

#include "fsi/case_file.hpp"
#include "fsi/dimension.hpp"
#include "fsi/error.hpp"
#include "voxel_body.hpp"

namespace fsi::rigid {

void Motion::nodes(const std::vector<double>& offsets, std::vector<double>& x,
                   std::vector<double>& v) const {
  const Eigen::Matrix3d R = rotation();
  x.resize(offsets.size());
  v.resize(offsets.size());
  for (std::size_t i = 0; i + 2 < offsets.size(); i += 3) {
    const Eigen::Vector3d r = R * Eigen::Vector3d(offsets[i], offsets[i + 1], offsets[i + 2]);
    const Eigen::Vector3d xi = p_ + r, vi = vp_ + w_.cross(r);
    for (int d = 0; d < 3; ++d) x[i + d] = xi[d], v[i + d] = vi[d];
  }
}

MassProperties mass_properties(const VoxelBody& body, double density,
                               const Eigen::Vector3d& about) {
  MassProperties m;
  m.com = body.centroid();
  for (std::size_t k = 0; k < body.voxels.size(); ++k) {
    // Each cell as a cube of its volume: m h^2 / 6 about its centroid, plus the parallel axis.
    // A plane cell (a square of area h^2, 1 m deep): m h^2 / 6 about y as well (m (h^2+h^2)/12).
    const double mv = density * body.volumes[k];
    const double h2 =
        body.layout.dimension == 2 ? body.volumes[k] : std::pow(body.volumes[k], 2.0 / 3.0);
    const Eigen::Vector3d d = body.voxels[k] - about;
    m.mass += mv;
    m.inertia +=
        mv * ((h2 / 6 + d.squaredNorm()) * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return m;
}

// ---- free ----

FreeMotion::FreeMotion(const FreeMotionParams& p) : prm_(p) {
  p_ = p.point;
  p0_ = p.spring_origin.value_or(p.point);
  vp_ = p.initial_velocity;
  com_offset_ = p.mass.com - p.point;
}

Eigen::Vector3d FreeMotion::acceleration(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                         const Eigen::Vector3d& F) const {
  const Eigen::Vector3d f = F + prm_.mass.mass * prm_.gravity -
                            prm_.stiffness.cwiseProduct(p - p0_) - prm_.damping.cwiseProduct(v);
  Eigen::Vector3d a = f / prm_.mass.mass;
  for (int d = 0; d < 3; ++d)
    if (!prm_.free_translation[d]) a[d] = 0;  // a fixed DOF: its constraint force balances f
  return a;
}

void FreeMotion::advance(double, double dt, const Eigen::Vector3d& F, const Eigen::Vector3d& T) {
  const long n = prm_.max_substep > 0
                     ? std::max(1L, static_cast<long>(std::ceil(dt / prm_.max_substep - 1e-9)))
                     : 1;
  const double h = dt / static_cast<double>(n);
  std::vector<int> free_r;
  for (int d = 0; d < 3; ++d)
    if (prm_.free_rotation[d]) free_r.push_back(d);
  for (long s = 0; s < n; ++s) {
    if (!prm_.pivot) {
      // Velocity Verlet: exact for a constant force, second order with spring and damper.
      const Eigen::Vector3d a0 = acceleration(p_, vp_, F);
      p_ += h * vp_ + 0.5 * h * h * a0;
      const Eigen::Vector3d a1 = acceleration(p_, vp_ + h * a0, F);
      vp_ += 0.5 * h * (a0 + a1);
    }
    if (!free_r.empty()) {
      // Euler's equations in the world frame, I dw/dt = T - w x (I w), restricted to the free
      // axes (the fixed ones carry the constraint moment); then rotate by w h exactly.
      const Eigen::Matrix3d R = q_.toRotationMatrix();
      const Eigen::Matrix3d I = R * prm_.mass.inertia * R.transpose();
      Eigen::Vector3d torque = T;
      if (prm_.pivot) torque += (R * com_offset_).cross(prm_.mass.mass * prm_.gravity);
      const Eigen::Vector3d rhs = torque - w_.cross(I * w_);
      const int k = static_cast<int>(free_r.size());
      Eigen::MatrixXd A(k, k);
      Eigen::VectorXd b(k);
      for (int i = 0; i < k; ++i) {
        b[i] = rhs[free_r[i]];
        for (int j = 0; j < k; ++j) A(i, j) = I(free_r[i], free_r[j]);
      }
      const Eigen::VectorXd alpha = A.ldlt().solve(b);
      for (int i = 0; i < k; ++i) w_[free_r[i]] += h * alpha[i];
      const double angle = w_.norm() * h;
      if (angle > 0) {
        q_ = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w_.normalized())) * q_;
        q_.normalize();
      }
      if (prm_.pivot) vp_.setZero();
    }
  }
  substeps_ += n;
}

std::vector<double> Motion::state() const {
  return {p_[0], p_[1], p_[2],  vp_[0], vp_[1], vp_[2], w_[0],
          w_[1], w_[2], q_.x(), q_.y(), q_.z(), q_.w(), static_cast<double>(substeps())};
}

void Motion::set_state(const std::vector<double>& s) {
  if (s.size() != 14)
    throw InputError("rigid-body checkpoint state of " + std::to_string(s.size()) +
                     " values, expected 14");
  p_ = Eigen::Vector3d(s[0], s[1], s[2]);
  vp_ = Eigen::Vector3d(s[3], s[4], s[5]);
  w_ = Eigen::Vector3d(s[6], s[7], s[8]);
  q_ = Eigen::Quaterniond(s[12], s[9], s[10], s[11]);  // (w, x, y, z)
  set_substeps(static_cast<long>(s[13]));
}

// ---- prescribed ----

PrescribedMotion::PrescribedMotion(const PrescribedMotionParams& p) : prm_(p) {
  prm_.axis.normalize();
  set(0.0);
}

void PrescribedMotion::set(double t) {
  const double om = 2 * 3.14159265358979323846 * prm_.frequency;
  const double s = std::sin(om * t + prm_.phase), co = std::cos(om * t + prm_.phase);
  p_ = prm_.point + prm_.amplitude * s;
  vp_ = prm_.amplitude * om * co;
  q_ = Eigen::Quaterniond(Eigen::AngleAxisd(prm_.rotation_amplitude * s, prm_.axis));
  w_ = prm_.rotation_amplitude * om * co * prm_.axis;
}

void PrescribedMotion::advance(double t, double dt, const Eigen::Vector3d&,
                               const Eigen::Vector3d&) {
  set(t + dt);
}

// ---- selection from the case file ----

namespace {

Eigen::Vector3d vec3(const std::vector<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

void parse_dofs(const CaseFile& c, const std::string& text, bool t[3], bool r[3]) {
  std::string s = text;
  for (char& ch : s)
    if (ch == ',') ch = ' ';
  std::istringstream in(s);
  for (std::string w; in >> w;) {
    if (w == "x" || w == "y" || w == "z")
      t[w[0] - 'x'] = true;
    else if (w == "rx" || w == "ry" || w == "rz")
      r[w[1] - 'x'] = true;
    else if (w == "all")
      t[0] = t[1] = t[2] = r[0] = r[1] = r[2] = true;
    else if (w != "none")
      c.require(false, "structure.free_dofs",
                "unknown degree of freedom '" + w + "' (x y z rx ry rz, all, none)");
  }
}

}  // namespace

std::unique_ptr<Motion> read_motion(const CaseFile& c, const VoxelBody& body,
                                    const Eigen::Vector3d& gravity, MassProperties* mass_out,
                                    Eigen::Vector3d* point_out) {
  const std::string kind = c.get_string("structure.motion", "free");
  const bool pivot = c.has("structure.pivot");
  // Points and directions of a plane body by the one 2D rule (fsi/dimension.hpp).
  const int dim = body.layout.dimension == 2 ? 2 : 3;
  const std::vector<double> zero{0, 0, 0};
  auto vector_of = [&](const std::string& key, PlaneVector vk, const std::vector<double>* def) {
    const auto v = read_plane_vector(c, dim, key, vk, def);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  auto direction = [&](const std::string& key) {
    return vector_of(key, PlaneVector::direction, &zero);
  };
  const Eigen::Vector3d point =
      pivot ? vector_of("structure.pivot", PlaneVector::point, nullptr) : body.centroid();
  *point_out = point;
  if (kind == "free") {
    FreeMotionParams p;
    const double density = c.get_positive("structure.density");
    p.mass = mass_properties(body, density, point);
    p.point = point;
    p.pivot = pivot;
    p.gravity = gravity;
    const std::string dofs = c.get_string("structure.free_dofs", "all");
    parse_dofs(c, dofs, p.free_translation, p.free_rotation);
    if (body.layout.dimension == 2) {
      // A plane scene moves in the x-z plane and turns about y: "all" means x, z and ry.
      if (dofs == "all") p.free_translation[1] = p.free_rotation[0] = p.free_rotation[2] = false;
      c.require(!p.free_translation[1] && !p.free_rotation[0] && !p.free_rotation[2],
                "structure.free_dofs",
                "a plane (dimension = 2) body moves in the x-z plane: x, z and ry only");
      c.require(gravity[1] == 0, "gravity",
                "a plane (dimension = 2) scene lies in the x-z plane: the y component must be 0");
    }
    if (pivot)
      c.require(!p.free_translation[0] && !p.free_translation[1] && !p.free_translation[2],
                "structure.free_dofs", "a body on a pivot (structure.pivot) cannot translate");
    p.stiffness = vec3(c.get_vector("structure.stiffness", 3, {0, 0, 0}));
    const std::vector<double> here{point[0], point[1], point[2]};
    p.spring_origin = vector_of("structure.spring_origin", PlaneVector::point, &here);
    c.require(p.spring_origin->allFinite(), "structure.spring_origin", "must be finite");
    c.require(!c.has("structure.spring_origin") || p.stiffness.maxCoeff() > 0,
              "structure.spring_origin", "needs a spring (structure.stiffness > 0)");
    p.damping = vec3(c.get_vector("structure.damping", 3, {0, 0, 0}));
    c.require(p.stiffness.minCoeff() >= 0, "structure.stiffness", "must be >= 0");
    c.require(p.damping.minCoeff() >= 0, "structure.damping", "must be >= 0");
    p.initial_velocity = direction("structure.initial_velocity");
    c.require(p.initial_velocity.allFinite(), "structure.initial_velocity", "must be finite");
    for (int d = 0; d < 3; ++d)
      c.require(p.initial_velocity[d] == 0 || p.free_translation[d], "structure.initial_velocity",
                std::string("has a non-zero ") + char('x' + d) +
                    " component but that translation is not in structure.free_dofs");
    // A spring sets a time scale: 50 substeps per period keep velocity Verlet well resolved.
    const double kmax = p.stiffness.maxCoeff();
    const double fallback =
        kmax > 0 ? 2 * 3.14159265358979323846 * std::sqrt(p.mass.mass / kmax) / 50 : 0;
    p.max_substep =
        c.has("structure.max_substep") ? c.get_positive("structure.max_substep") : fallback;
    *mass_out = p.mass;
    return std::make_unique<FreeMotion>(p);
  }
  if (kind == "prescribed") {
    if (c.has("structure.density"))
      *mass_out = mass_properties(body, c.get_positive("structure.density"), point);
    PrescribedMotionParams p;
    p.point = point;
    p.amplitude = direction("structure.prescribed.amplitude");
    p.frequency = c.get_positive("structure.prescribed.frequency");
    p.phase = c.get_double("structure.prescribed.phase", 0.0);
    p.rotation_amplitude = c.get_double("structure.prescribed.rotation_amplitude", 0.0);
    p.axis = vec3(c.get_vector("structure.prescribed.rotation_axis", 3, {0, 1, 0}));
    c.require(p.axis.norm() > 0, "structure.prescribed.rotation_axis", "must not be zero");
    if (body.layout.dimension == 2) {
      c.require(p.amplitude[1] == 0, "structure.prescribed.amplitude",
                "a plane (dimension = 2) body moves in the x-z plane: the y component must be 0");
      c.require(p.rotation_amplitude == 0 || (p.axis[0] == 0 && p.axis[2] == 0),
                "structure.prescribed.rotation_axis",
                "a plane (dimension = 2) body turns about y only: [0, 1, 0]");
    }
    return std::make_unique<PrescribedMotion>(p);
  }
  c.require(false, "structure.motion", "unknown motion (free, prescribed)");
  return nullptr;
}

}  // namespace fsi::rigid
