// Solid shapes voxelised into ghost cells for static walls, chosen by name from the case file
// (`shape = "box" | "tank" | "cylinder"`). Each shape also answers whether a fluid particle's cube
// overlaps it, which the setup uses to reject (or carve) fluid regions that intrude into a wall.
// In 2D (Dimension::plane) a shape is its section in the x-z plane: one layer of square cells at
// y = 0 whose volume is their area (per metre of depth), the y extents ignored; a tank has no
// y walls, a cylinder's axis is y (a circle in x-z), and a particle's cube is its square.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "mps/dimension.hpp"
#include "mps/ghost_cells.hpp"

namespace mps {

using Vec3 = std::array<double, 3>;

/// Outward normal of the face of the box [lo, hi] nearest to the point p inside it.
/// 2D: the nearest of the x and z faces.
Vec3 box_face_normal(const Vec3& lo, const Vec3& hi, const Vec3& p, Dimension dim = {});

class Shape {
 public:
  explicit Shape(Dimension dim = {}) : dim_(dim) {}
  virtual ~Shape() = default;
  /// Appends cells of size about `cell` (m) filling the solid, tagged with `wall_id`.
  virtual void voxelise(double cell, std::int32_t wall_id, GhostCells& out) const = 0;
  /// Whether the cube of half-width `half` centred at p intersects the solid's interior.
  virtual bool overlaps_cube(const Vec3& p, double half) const = 0;
  virtual std::string describe() const = 0;

 protected:
  Dimension dim_;
};

/// A solid box [lo, lo + size]. Cells split each edge into round(size / cell) equal parts, so the
/// solid's faces are exactly the cells' faces (cells may be slightly non-cubic; l_c = V_c^(1/3)).
class BoxShape : public Shape {
 public:
  BoxShape(Vec3 lo, Vec3 size, Dimension dim = {}) : Shape(dim), lo_(lo), size_(size) {}
  void voxelise(double cell, std::int32_t wall_id, GhostCells& out) const override;
  bool overlaps_cube(const Vec3& p, double half) const override;
  std::string describe() const override;

 private:
  Vec3 lo_, size_;
};

/// An open-topped tank: the inner (water) box [lo, lo + size] surrounded by walls of the given
/// thickness on the sides and the floor. The cells are laid out from the inner faces outwards, so
/// the wetted faces are exact.
class TankShape : public Shape {
 public:
  TankShape(Vec3 lo, Vec3 size, double thickness, Dimension dim = {})
      : Shape(dim), lo_(lo), size_(size), t_(thickness) {}
  void voxelise(double cell, std::int32_t wall_id, GhostCells& out) const override;
  bool overlaps_cube(const Vec3& p, double half) const override;
  std::string describe() const override;

 private:
  Vec3 lo_, size_;
  double t_;
};

/// A solid circular cylinder of radius r from `base` along the axis x, y or z for `length`.
/// Voxelised on a lattice centred on the axis (a staircase surface of cell size resolution).
class CylinderShape : public Shape {
 public:
  /// 2D: the axis must be y (1); the length is not used (the section is the circle).
  CylinderShape(Vec3 base, int axis, double radius, double length, Dimension dim = {})
      : Shape(dim), base_(base), axis_(axis), r_(radius), len_(length) {}
  void voxelise(double cell, std::int32_t wall_id, GhostCells& out) const override;
  bool overlaps_cube(const Vec3& p, double half) const override;
  std::string describe() const override;

 private:
  Vec3 base_;
  int axis_;
  double r_, len_;
};

}  // namespace mps
