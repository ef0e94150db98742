// structure_rigid's physics: voxelisation, mass properties, and the motion integrators against
// analytic solutions.
#include <gtest/gtest.h>

#include <cmath>

#include "fsi/error.hpp"
#include "motion.hpp"
#include "shapes.hpp"
#include "voxel_body.hpp"

using namespace fsi::rigid;
using Eigen::Vector3d;

namespace {
std::vector<std::unique_ptr<Shape>> one(std::unique_ptr<Shape> s) {
  std::vector<std::unique_ptr<Shape>> v;
  v.push_back(std::move(s));
  return v;
}
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TEST(Voxelise, BoxIsExactAndCellsAreVtkHexahedra) {
  const double h = 0.1;
  auto b = voxelise(one(std::make_unique<Box>(Vector3d(1, 2, 3), Vector3d(0.4, 0.3, 0.5))), h, 0);
  EXPECT_EQ(b.voxels.size(), 4u * 3 * 5);
  EXPECT_NEAR(b.volume(), 0.06, 1e-12);
  EXPECT_EQ(b.layout.node_count, 5u * 4 * 6);
  EXPECT_EQ(b.layout.cell_count(), 60u);
  EXPECT_NO_THROW(b.layout.check("test"));
  EXPECT_LT((b.centroid() - Vector3d(1, 2, 3)).norm(), 1e-12);
  for (std::uint32_t c = 0; c < b.layout.cell_count(); ++c) {
    auto X = [&](int j) {
      const std::uint32_t n = b.layout.cells[8 * c + j];
      return Vector3d(b.nodes[3 * n], b.nodes[3 * n + 1], b.nodes[3 * n + 2]);
    };
    // VTK_HEXAHEDRON: 0-1-2-3 counter-clockwise seen from +z, 4-7 above them.
    EXPECT_LT((X(1) - X(0) - Vector3d(h, 0, 0)).norm(), 1e-12);
    EXPECT_LT((X(2) - X(0) - Vector3d(h, h, 0)).norm(), 1e-12);
    EXPECT_LT((X(3) - X(0) - Vector3d(0, h, 0)).norm(), 1e-12);
    for (int j = 0; j < 4; ++j) EXPECT_LT((X(j + 4) - X(j) - Vector3d(0, 0, h)).norm(), 1e-12);
    // The cell's centroid is its voxel's centre.
    Vector3d m = Vector3d::Zero();
    for (int j = 0; j < 8; ++j) m += X(j) / 8;
    EXPECT_LT((m - b.voxels[b.interface_voxel[c]]).norm(), 1e-12);
  }
}

TEST(Voxelise, PlaneBodyIsTheSectionInSquaresOfTheXzPlane) {
  // dimension 2: the section by y = 0, 1 m deep; quadrilaterals (VTK_QUAD, counter-clockwise
  // seen from -y) on nodes at y = 0; the cell's corners average to its square's centre.
  const double h = 0.1;
  auto b =
      voxelise(one(std::make_unique<Box>(Vector3d(1, 0, 3), Vector3d(0.4, 5.0, 0.5))), h, 0, 2);
  EXPECT_EQ(b.layout.dimension, 2u);
  EXPECT_EQ(b.voxels.size(), 4u * 5);
  EXPECT_NEAR(b.volume(), 0.4 * 0.5, 1e-12);  // m^2 x 1 m: per metre of depth
  EXPECT_EQ(b.layout.node_count, 5u * 6);
  EXPECT_EQ(b.layout.cell_count(), 20u);
  EXPECT_EQ(b.layout.cells.size(), 80u);
  EXPECT_NO_THROW(b.layout.check("test"));
  EXPECT_LT((b.centroid() - Vector3d(1, 0, 3)).norm(), 1e-12);
  for (std::size_t i = 1; i < b.nodes.size(); i += 3) EXPECT_EQ(b.nodes[i], 0.0);
  for (std::uint32_t c = 0; c < b.layout.cell_count(); ++c) {
    auto X = [&](int j) {
      const std::uint32_t n = b.layout.cells[4 * c + j];
      return Vector3d(b.nodes[3 * n], b.nodes[3 * n + 1], b.nodes[3 * n + 2]);
    };
    EXPECT_LT((X(1) - X(0) - Vector3d(h, 0, 0)).norm(), 1e-12);
    EXPECT_LT((X(2) - X(0) - Vector3d(h, 0, h)).norm(), 1e-12);
    EXPECT_LT((X(3) - X(0) - Vector3d(0, 0, h)).norm(), 1e-12);
    Vector3d m = Vector3d::Zero();
    for (int j = 0; j < 4; ++j) m += X(j) / 4;
    EXPECT_LT((m - b.voxels[b.interface_voxel[c]]).norm(), 1e-12);
  }
  // The surface layers count in the plane only: a 1 x 1 m square of 0.1 m cells keeps its
  // 36 edge squares for one layer (3D: the faces along y would make every cell a surface one).
  auto shell =
      voxelise(one(std::make_unique<Box>(Vector3d(0, 0, 0), Vector3d(1, 1, 1))), 0.1, 0.1, 2);
  EXPECT_EQ(shell.voxels.size(), 100u);
  EXPECT_EQ(shell.layout.cell_count(), 100u - 64u);
  // A circle: the section of a cylinder along y, its area pi r^2 to the staircase's error.
  auto disc = voxelise(one(std::make_unique<Cylinder>(Vector3d(0, 0, 0), 0.5, 1.0, 1)), 0.01, 0, 2);
  EXPECT_NEAR(disc.volume(), kPi * 0.25, 0.005 * kPi * 0.25);
}

TEST(MassProperties, PlaneBoxInertiaAboutYIsAnalytic) {
  // Per metre of depth: M = rho a c, I_yy = M (a^2 + c^2) / 12.
  const double a = 0.4, c = 0.6, rho = 800;
  auto vb = voxelise(one(std::make_unique<Box>(Vector3d(0, 0, 0), Vector3d(a, 1, c))), 0.05, 0, 2);
  auto m = mass_properties(vb, rho, vb.centroid());
  const double M = rho * a * c;
  EXPECT_NEAR(m.mass, M, 1e-9 * M);
  EXPECT_NEAR(m.inertia(1, 1), M * (a * a + c * c) / 12, 1e-9 * M);
}

TEST(Voxelise, ShellKeepsOnlySurfaceLayers) {
  auto shapes = one(std::make_unique<Box>(Vector3d(0, 0, 0), Vector3d(1, 1, 1)));
  auto one_layer = voxelise(shapes, 0.1, 0.1);
  EXPECT_EQ(one_layer.voxels.size(), 1000u);  // mass keeps every voxel
  EXPECT_EQ(one_layer.layout.cell_count(), 1000u - 512u);
  auto two = voxelise(shapes, 0.1, 0.15);  // rounds up to two layers
  EXPECT_EQ(two.layout.cell_count(), 1000u - 216u);
  EXPECT_NO_THROW(two.layout.check("test"));
}

TEST(Voxelise, CylinderVolumeConverges) {
  double err_prev = 1;
  for (double h : {0.04, 0.02, 0.01}) {
    auto b = voxelise(one(std::make_unique<Cylinder>(Vector3d(0, 0, 0), 0.2, 0.5, 0)), h, 0);
    const double exact = kPi * 0.04 * 0.5;
    const double err = std::abs(b.volume() - exact) / exact;
    EXPECT_LT(err, 0.06) << h;
    err_prev = std::min(err_prev, err);
  }
  EXPECT_LT(err_prev, 0.01);
  EXPECT_THROW(voxelise(one(std::make_unique<Cylinder>(Vector3d(0, 0, 0), 0.01, 0.01, 2)), 1.0, 0),
               fsi::InputError);
}

TEST(MassProperties, BoxInertiaIsAnalytic) {
  const double a = 0.4, b = 0.2, c = 0.6, rho = 800;
  auto vb = voxelise(one(std::make_unique<Box>(Vector3d(0, 0, 0), Vector3d(a, b, c))), 0.05, 0);
  auto m = mass_properties(vb, rho, vb.centroid());
  const double M = rho * a * b * c;
  EXPECT_NEAR(m.mass, M, 1e-9 * M);
  EXPECT_NEAR(m.inertia(0, 0), M * (b * b + c * c) / 12, 1e-9 * M);
  EXPECT_NEAR(m.inertia(1, 1), M * (a * a + c * c) / 12, 1e-9 * M);
  EXPECT_NEAR(m.inertia(2, 2), M * (a * a + b * b) / 12, 1e-9 * M);
  EXPECT_NEAR(m.inertia(0, 1), 0, 1e-9 * M);
  // Parallel axes: about a corner edge point.
  auto e = mass_properties(vb, rho, Vector3d(a / 2, 0, 0));
  EXPECT_NEAR(e.inertia(2, 2), M * (a * a + b * b) / 12 + M * a * a / 4, 1e-9 * M);
}

FreeMotionParams block(double mass) {
  FreeMotionParams p;
  p.mass.mass = mass;
  p.mass.inertia = Eigen::Matrix3d::Identity() * mass * 0.01;
  p.point = Vector3d(0, 0, 1);
  p.mass.com = p.point;
  return p;
}

TEST(FreeMotion, ConstantForceIsExactWithAnyWindowsAndSubsteps) {
  auto p = block(2.0);
  p.free_translation[0] = p.free_translation[2] = true;  // y stays fixed
  p.max_substep = 0.003;
  FreeMotion m(p);
  const Vector3d F(4.0, 10.0, 0.0);  // a = (2, [fixed], -9.8)
  double t = 0;
  for (double dt : {0.01, 0.0137, 0.002, 0.05, 0.0251})
    m.advance(t, dt, F, Vector3d::Zero()), t += dt;
  EXPECT_NEAR(m.point()[0], 0.5 * 2 * t * t, 1e-13);
  EXPECT_EQ(m.point()[1], 0.0);
  EXPECT_NEAR(m.point()[2], 1 - 0.5 * 9.8 * t * t, 1e-13);
  EXPECT_NEAR(m.point_velocity()[2], -9.8 * t, 1e-13);
  EXPECT_GT(m.substeps(), 5);
}

TEST(FreeMotion, SpringOscillatesWithTheAnalyticPeriod) {
  auto p = block(3.0);
  p.gravity.setZero();
  p.free_translation[2] = true;
  p.stiffness = Vector3d(0, 0, 120.0);  // omega = sqrt(40)
  p.max_substep = 1e-3;
  FreeMotion m(p);
  const Vector3d F(0, 0, 6.0);  // static offset F / k = 0.05
  const double om = std::sqrt(40.0), T = 2 * kPi / om;
  double t = 0, err = 0;
  const double window = 0.0123;  // windows much longer than the substep: subcycling
  while (t < 2 * T) {
    m.advance(t, window, F, Vector3d::Zero());
    t += window;
    err = std::max(err, std::abs(m.point()[2] - 1 - 0.05 * (1 - std::cos(om * t))));
  }
  EXPECT_LT(err, 1e-5);
}

TEST(FreeMotion, SpringOriginIsWhereTheSpringPullsWithNoForce) {
  // structure.spring_origin 2 cm above the start: the body swings about it, amplitude 2 cm
  // (the added-mass piston's start); under gravity, an origin of z0 + m g / k is the weight's
  // preload and the body stays where it is.
  auto p = block(3.0);
  p.gravity.setZero();
  p.free_translation[2] = true;
  p.stiffness = Vector3d(0, 0, 120.0);  // omega = sqrt(40)
  p.max_substep = 1e-3;
  p.spring_origin = Vector3d(0, 0, 1.02);
  FreeMotion m(p);
  const double om = std::sqrt(40.0), T = 2 * kPi / om;
  double t = 0, err = 0;
  while (t < 2 * T) {
    m.advance(t, 0.01, Vector3d::Zero(), Vector3d::Zero());
    t += 0.01;
    err = std::max(err, std::abs(m.point()[2] - 1.02 + 0.02 * std::cos(om * t)));
  }
  EXPECT_LT(err, 5e-6);
  auto g = block(3.0);
  g.free_translation[2] = true;
  g.stiffness = Vector3d(0, 0, 120.0);
  g.spring_origin = Vector3d(0, 0, 1.0 + 3.0 * 9.8 / 120.0);
  FreeMotion held(g);
  for (int i = 0; i < 100; ++i) held.advance(0.01 * i, 0.01, Vector3d::Zero(), Vector3d::Zero());
  EXPECT_NEAR(held.point()[2], 1.0, 1e-12);
}

TEST(FreeMotion, ConstantTorqueSpinsAboutAFreeAxisOnly) {
  auto p = block(1.0);
  p.free_rotation[2] = true;
  p.max_substep = 1e-4;
  FreeMotion m(p);
  const double I = 0.01, tau = 0.02;  // alpha = 2 rad/s^2
  double t = 0;
  for (int i = 0; i < 50; ++i)
    m.advance(t, 0.01, Vector3d::Zero(), Vector3d(0.5, 0.0, tau)), t += 0.01;
  EXPECT_NEAR(m.omega()[2], tau / I * t, 1e-12);
  EXPECT_EQ(m.omega()[0], 0.0);  // the x moment meets a fixed axis
  EXPECT_NEAR(m.angle(), 0.5 * tau / I * t * t, 1e-3 * 0.25);
  // Translations are fixed: gravity does not move it.
  EXPECT_EQ(m.point()[2], 1.0);
}

TEST(FreeMotion, PendulumOnAPivotHasTheSmallAnglePeriod) {
  // A point-like bob (tiny inertia about its centre) 0.5 m below a pivot: T = 2 pi sqrt(L / g).
  FreeMotionParams p;
  const double L = 0.5, M = 1.0;
  p.mass.mass = M;
  p.mass.com = Vector3d(0, 0, -L);
  p.point = Vector3d(0, 0, 0);
  p.pivot = true;
  p.mass.inertia = Eigen::Matrix3d::Identity() * 1e-9;
  p.mass.inertia(1, 1) = M * L * L;
  p.free_rotation[1] = true;
  p.max_substep = 1e-4;
  FreeMotion m(p);
  // Start with a small angular velocity; the angle then follows theta_max sin(om t).
  const double om = std::sqrt(9.8 / L);
  double t = 0;
  const double kick = 0.01;
  m.advance(0, 1e-9, Vector3d::Zero(), Vector3d(0, kick * M * L * L / 1e-9, 0));  // impulse
  t = 1e-9;
  double last_sign = m.omega()[1], crossing = -1;
  while (t < 1.5 * 2 * kPi / om) {
    m.advance(t, 0.005, Vector3d::Zero(), Vector3d::Zero());
    t += 0.005;
    if (m.omega()[1] * last_sign < 0 && crossing < 0) crossing = t;  // first turning point
    last_sign = m.omega()[1];
  }
  EXPECT_NEAR(crossing, 0.25 * 2 * kPi / om, 0.006);
}

TEST(PrescribedMotion, VelocityIsTheDerivativeOfPosition) {
  PrescribedMotionParams p;
  p.point = Vector3d(1, 0, 0);
  p.amplitude = Vector3d(0.1, 0, 0.02);
  p.frequency = 1.5;
  p.rotation_amplitude = 0.2;
  p.axis = Vector3d(0, 1, 0);
  PrescribedMotion a(p), b(p);
  const std::vector<double> off = {0.3, 0.1, -0.2};
  const double t = 0.37, e = 1e-6;
  a.advance(0, t - e, Vector3d::Zero(), Vector3d::Zero());
  b.advance(0, t + e, Vector3d::Zero(), Vector3d::Zero());
  std::vector<double> xa, va, xb, vb;
  a.nodes(off, xa, va);
  b.nodes(off, xb, vb);
  PrescribedMotion c(p);
  c.advance(0, t, Vector3d::Zero(), Vector3d::Zero());
  std::vector<double> xc, vc;
  c.nodes(off, xc, vc);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR((xb[d] - xa[d]) / (2 * e), vc[d], 1e-7) << d;
}
