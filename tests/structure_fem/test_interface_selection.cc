// Geometry behind the interface selection.
#include "structure_fem/interface_selection.hpp"

#include <gtest/gtest.h>

#include <cmath>

using fsi::fem::point_triangle_distance;

TEST(InterfaceSelection, PointTriangleDistanceInEveryRegion) {
  const std::array<double, 3> a{{0, 0, 0}}, b{{1, 0, 0}}, c{{0, 1, 0}};
  EXPECT_NEAR(point_triangle_distance({{0.2, 0.2, 0.5}}, a, b, c), 0.5, 1e-15);         // face
  EXPECT_NEAR(point_triangle_distance({{-1, -1, 0}}, a, b, c), std::sqrt(2.0), 1e-15);  // vertex a
  EXPECT_NEAR(point_triangle_distance({{2, 0, 0}}, a, b, c), 1.0, 1e-15);               // vertex b
  EXPECT_NEAR(point_triangle_distance({{0.5, -1, 0}}, a, b, c), 1.0, 1e-15);            // edge ab
  EXPECT_NEAR(point_triangle_distance({{1, 1, 0}}, a, b, c), std::sqrt(0.5), 1e-15);    // edge bc
  EXPECT_NEAR(point_triangle_distance({{-0.5, 0.5, 0}}, a, b, c), 0.5, 1e-15);          // edge ca
}
