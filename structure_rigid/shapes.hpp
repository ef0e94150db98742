// Solid primitives a rigid body is made of ([[structure.shape]] in the case file), each a small
// class chosen by its `type` name.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>

namespace fsi {
class CaseFile;
}

namespace fsi::rigid {

class Shape {
 public:
  virtual ~Shape() = default;
  virtual bool contains(const Eigen::Vector3d& p) const = 0;
  virtual Eigen::Vector3d lower() const = 0;  // axis-aligned bounds
  virtual Eigen::Vector3d upper() const = 0;
  virtual double volume() const = 0;  // exact, m^3
};

/// type = "box": center = [x, y, z], size = [lx, ly, lz] (m).
class Box : public Shape {
 public:
  Box(const Eigen::Vector3d& center, const Eigen::Vector3d& size) : c_(center), half_(size / 2) {}
  bool contains(const Eigen::Vector3d& p) const override {
    return ((p - c_).cwiseAbs().array() <= half_.array()).all();
  }
  Eigen::Vector3d lower() const override { return c_ - half_; }
  Eigen::Vector3d upper() const override { return c_ + half_; }
  double volume() const override { return 8 * half_.prod(); }

 private:
  Eigen::Vector3d c_, half_;
};

/// type = "cylinder": center = [x, y, z], radius, length (m), axis = "x" | "y" | "z".
class Cylinder : public Shape {
 public:
  Cylinder(const Eigen::Vector3d& center, double radius, double length, int axis)
      : c_(center), r_(radius), half_length_(length / 2), axis_(axis) {}
  bool contains(const Eigen::Vector3d& p) const override {
    Eigen::Vector3d d = p - c_;
    if (std::abs(d[axis_]) > half_length_) return false;
    d[axis_] = 0;
    return d.squaredNorm() <= r_ * r_;
  }
  Eigen::Vector3d lower() const override { return c_ - extent(); }
  Eigen::Vector3d upper() const override { return c_ + extent(); }
  double volume() const override { return 3.14159265358979323846 * r_ * r_ * 2 * half_length_; }
  const Eigen::Vector3d& center() const { return c_; }
  double radius() const { return r_; }
  double length() const { return 2 * half_length_; }
  int axis() const { return axis_; }

 private:
  Eigen::Vector3d extent() const {
    Eigen::Vector3d e = Eigen::Vector3d::Constant(r_);
    e[axis_] = half_length_;
    return e;
  }
  Eigen::Vector3d c_;
  double r_, half_length_;
  int axis_;
};

/// Reads [[structure.shape]] entry `index` (m; geometry is not coarsened); throws InputError.
/// dimension = 2: its vectors by the plane rule (fsi/dimension.hpp), the shape at y = 0.
std::unique_ptr<Shape> read_shape(const CaseFile& c, std::size_t index, int dimension = 3);

}  // namespace fsi::rigid
