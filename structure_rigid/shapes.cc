#include "shapes.hpp"

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"

namespace fsi::rigid {

std::unique_ptr<Shape> read_shape(const CaseFile& c, std::size_t index) {
  const std::string key = "structure.shape[" + std::to_string(index) + "]";
  const std::string type = c.get_string(key + ".type");
  auto vec = [&](const std::string& k) {
    auto v = c.get_vector(key + "." + k, 3);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  if (type == "box") {
    Eigen::Vector3d size = vec("size");
    c.require(size.minCoeff() > 0, key + ".size", "every edge must be > 0");
    return std::make_unique<Box>(vec("center"), size);
  }
  if (type == "cylinder") {
    const double r = c.get_positive(key + ".radius");
    const double l = c.get_positive(key + ".length");
    const std::string axis = c.get_string(key + ".axis", "z");
    c.require(axis == "x" || axis == "y" || axis == "z", key + ".axis",
              "must be \"x\", \"y\" or \"z\"");
    return std::make_unique<Cylinder>(vec("center"), r, l, axis[0] - 'x');
  }
  c.require(false, key + ".type", "unknown shape (box, cylinder)");
  return nullptr;
}

}  // namespace fsi::rigid
