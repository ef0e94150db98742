// structure_rigid's water-entry tools: the body-fitted O-grid of a cylinder (fitted_mesh.hpp)
// and the curve reading / comparison / impact detection of the depth probe (water_entry.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "fitted_mesh.hpp"
#include "fsi/case_file.hpp"
#include "fsi/error.hpp"
#include "motion.hpp"
#include "water_entry.hpp"

using namespace fsi::rigid;
using Eigen::Vector3d;

namespace {
constexpr double kPi = 3.14159265358979323846;

Vector3d node(const VoxelBody& b, std::uint32_t n) {
  return Vector3d(b.nodes[3 * n], b.nodes[3 * n + 1], b.nodes[3 * n + 2]);
}

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("fsi_we_" + name);
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(FittedCylinder, SmoothSurfaceExactVolumeVtkCells) {
  // The seed's cylinder: R = 55 mm, 0.3 m long along y, cells of about 10 mm.
  const Cylinder c(Vector3d(1.0, 0.15, 0.357), 0.055, 0.3, 1);
  const VoxelBody b = fitted_cylinder(c, 0.010);
  // n = round(pi R / 2h) = 9 cells per side, m = round(R / 2h) = 3 layers, 30 axial layers.
  EXPECT_EQ(b.layout.cell_count(), (9u * 9 + 4 * 9 * 3) * 30);
  EXPECT_EQ(b.interface_voxel.size(), b.layout.cell_count());
  EXPECT_NO_THROW(b.layout.check("test"));
  // The section is a 36-gon inscribed in the circle: (36 / 2pi) sin(2pi / 36) of pi R^2.
  const double polygon = 36.0 / (2 * kPi) * std::sin(2 * kPi / 36) * kPi * 0.055 * 0.055 * 0.3;
  EXPECT_NEAR(b.volume() / polygon, 1.0, 1e-9);
  EXPECT_NEAR(b.volume() / c.volume(), 1.0, 0.006);
  EXPECT_LT((b.centroid() - c.center()).norm(), 1e-9);
  // The lowest point is on the circle, not a voxel step: with n = 9 (odd) the two nodes
  // nearest the bottom sit 5 degrees either side of it.
  EXPECT_NEAR(b.lowest_z(), 0.357 - 0.055 * std::cos(kPi / 36), 1e-12);
  // Every node lies inside or on the circle; the outermost ring lies on it.
  double rmax = 0;
  std::set<long> on_circle;
  for (std::uint32_t n = 0; n < b.layout.node_count; ++n) {
    Vector3d d = node(b, n) - c.center();
    d[1] = 0;
    rmax = std::max(rmax, d.norm());
    if (std::abs(d.norm() - 0.055) < 1e-12)
      on_circle.insert(std::lround(1e6 * std::atan2(d[2], d[0])));
  }
  EXPECT_NEAR(rmax, 0.055, 1e-12);
  EXPECT_EQ(on_circle.size(), 36u);
  // Cells on the surface are at most about h wide (the fluid splits none of them for 10 mm
  // particles) and every cell has a positive volume in VTK order (the fluid refuses others).
  double vmax = 0, vmin = 1;
  for (double v : b.volumes) vmax = std::max(vmax, v), vmin = std::min(vmin, v);
  EXPECT_GT(vmin, 0);
  EXPECT_LT(std::cbrt(vmax), 0.0115);
  // Mass properties: a solid cylinder's m (3 R^2 + L^2) / 12 about a transverse axis and
  // m R^2 / 2 about its own, within the polygon's and the cube approximation's error.
  const MassProperties m = mass_properties(b, 1000.0, b.centroid());
  EXPECT_NEAR(m.mass, 1000.0 * b.volume(), 1e-12);
  EXPECT_NEAR(m.inertia(1, 1) / (m.mass * 0.055 * 0.055 / 2), 1.0, 0.03);
  EXPECT_NEAR(m.inertia(0, 0) / (m.mass * (3 * 0.055 * 0.055 + 0.09) / 12), 1.0, 0.01);
}

TEST(FittedCylinder, AnyAxis) {
  for (int a = 0; a < 3; ++a) {
    const VoxelBody b = fitted_cylinder(Cylinder(Vector3d(0, 0, 0), 0.1, 0.2, a), 0.02);
    EXPECT_GT(b.layout.cell_count(), 0u);
    EXPECT_NEAR(b.volume() / (kPi * 0.01 * 0.2), 1.0, 0.02) << "axis " << a;
  }
}

TEST(WaterEntryCurves, ReadSortSkipCompare) {
  const auto path = temp_file("ref.csv", "# x, y\n9, 9\n1.0, 2.0\n0.0, 0.0\n2.0, 2.0\n");
  const Curve c = read_curve("r", path, 1);  // the stray first row dropped, then sorted
  ASSERT_EQ(c.x.size(), 3u);
  EXPECT_EQ(c.x.front(), 0.0);
  EXPECT_DOUBLE_EQ(c.at(0.5), 1.0);
  EXPECT_DOUBLE_EQ(c.at(1.5), 2.0);
  Curve line;
  line.x = {0.0, 2.0}, line.y = {0.1, 0.1};
  const Curve zero{"z", "", {0.0, 1.0}, {0.0, 0.0}};
  const CurveError e = compare_curves(line, zero);
  EXPECT_TRUE(e.overlap);
  EXPECT_NEAR(e.rmse, 0.1, 1e-12);
  EXPECT_NEAR(e.max_abs, 0.1, 1e-12);
  EXPECT_EQ(e.to, 1.0);  // the common range only
  EXPECT_THROW(read_curve("bad", temp_file("bad.csv", "1, x\n"), 0), fsi::InputError);
  EXPECT_THROW(read_curve("none", "/nonexistent/file.csv", 0), fsi::InputError);
}

TEST(WaterEntryProbe, ImpactTimeDepthAndErrors) {
  // A body falling at 1 m/s with no fluid: depth = t - t_impact exactly.
  const auto ref = temp_file("line.csv", "0, 0\n10, 10\n");  // depth/D = t sqrt(g/D)
  const auto cf = fsi::CaseFile::parse(
      "end_time = 1.0\n[structure.water_entry]\nsurface_z = 1.0\ndiameter = 0.5\n"
      "[[structure.water_entry.reference]]\nname = \"line\"\nfile = \"" +
          ref + "\"\n",
      "probe.toml");
  WaterEntryProbe p(cf, 1.05, 9.8);  // lowest point 5 cm above the surface
  for (int k = 0; k <= 100; ++k) p.sample(0.01 * k + 0.003, -0.01 * k, -1.0, 0.0);
  EXPECT_NEAR(p.impact_time(), 0.053, 1e-12);
  fsi::Json j;
  p.summarise(j);
  const fsi::Json& w = std::get<fsi::Json>(j.at("water_entry"));
  auto num = [&](const char* k) { return std::get<double>(w.at(k)); };
  EXPECT_NEAR(num("impact_velocity_m_s"), -1.0, 1e-12);
  EXPECT_NEAR(num("final_depth_m"), 0.95, 1e-12);
  // In scaled units the run is y = k x with k = D / (D sqrt(g D)) ... = 1 / sqrt(g D); the
  // reference is y = x. Over x in [0, X] on 400 uniform points: max |k - 1| X and RMSE
  // |k - 1| X sqrt(799 / (6 * 399)).
  const double k = 1 / std::sqrt(9.8 * 0.5), X = (1.003 - 0.053) * std::sqrt(9.8 / 0.5);
  EXPECT_NEAR(num("depth_max_abs_over_D"), (1 - k) * X, 1e-9);
  EXPECT_NEAR(num("depth_rmse_over_D"), (1 - k) * X * std::sqrt(799.0 / (6 * 399)), 1e-9);
}
