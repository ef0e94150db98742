#include "fsi/dimension.hpp"

#include "fsi/case_file.hpp"

namespace fsi {

int read_dimension(const CaseFile& c) {
  const long d = c.get_int("dimension", 3);
  c.require(d == 2 || d == 3, "dimension",
            "must be 2 (a plane scene in the x-z plane, z up) or 3 (the default)");
  return static_cast<int>(d);
}

std::array<double, 3> read_plane_vector(const CaseFile& c, int dimension, const std::string& key,
                                        PlaneVector kind, const std::vector<double>* fallback,
                                        double y_2d) {
  if (dimension != 2) {
    const auto v = fallback ? c.get_vector(key, 3, *fallback) : c.get_vector(key, 3);
    return {{v[0], v[1], v[2]}};
  }
  const auto v = fallback ? c.get_doubles(key, *fallback) : c.get_doubles(key);
  c.require(v.size() == 2 || v.size() == 3, key,
            "expected 2 numbers [x, z] or 3 [x, y, z] (dimension = 2: the x-z plane)");
  if (v.size() == 2) return {{v[0], y_2d, v[1]}};
  c.require(kind == PlaneVector::point || v[1] == 0.0, key,
            "its y component must be 0 in dimension = 2 (the scene is the x-z plane; give "
            "[x, z])");
  return {{v[0], y_2d, v[2]}};
}

}  // namespace fsi
