#include "shapes.hpp"

#include "fsi/case_file.hpp"
#include "fsi/dimension.hpp"
#include "fsi/error.hpp"

namespace fsi::rigid {

std::unique_ptr<Shape> read_shape(const CaseFile& c, std::size_t index, int dimension) {
  const std::string key = "structure.shape[" + std::to_string(index) + "]";
  const std::string type = c.get_string(key + ".type");
  // Centres and sizes are points of the 2D rule (fsi/dimension.hpp): [x, z], or [x, y, z] with
  // y ignored; a plane body is the section by y = 0, so its centre moves to y = 0 and a box's
  // depth becomes one metre (any depth has the same section).
  auto vec = [&](const std::string& k, double y_2d) {
    auto v = read_plane_vector(c, dimension, key + "." + k, PlaneVector::point, nullptr, y_2d);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  if (type == "box") {
    Eigen::Vector3d size = vec("size", 1.0);
    c.require(size.minCoeff() > 0, key + ".size", "every edge must be > 0");
    return std::make_unique<Box>(vec("center", 0.0), size);
  }
  if (type == "cylinder") {
    const double r = c.get_positive(key + ".radius");
    const double l = c.get_positive(key + ".length");
    const std::string axis = c.get_string(key + ".axis", "z");
    c.require(axis == "x" || axis == "y" || axis == "z", key + ".axis",
              "must be \"x\", \"y\" or \"z\"");
    return std::make_unique<Cylinder>(vec("center", 0.0), r, l, axis[0] - 'x');
  }
  c.require(false, key + ".type", "unknown shape (box, cylinder)");
  return nullptr;
}

}  // namespace fsi::rigid
