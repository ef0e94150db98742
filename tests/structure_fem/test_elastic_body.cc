// The ElasticBody interface on small meshes: interface layout, nodal forces in, positions
// out, exact answers where the discretisation is exact, mesh files, and mesh-dependent errors.
#include "structure_fem/elastic_body.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cantilever_case.hpp"
#include "fsi/error.hpp"

using fsi::CaseFile;
using fsi::fem::ElasticBody;
using namespace fem_test;

namespace {
ElasticBody make(const CaseOptions& o, const std::vector<std::string>& set = {}) {
  return ElasticBody(CaseFile::parse(cantilever_case(o), "case.toml", set));
}
std::string error_of(const std::string& text, const std::vector<std::string>& set = {}) {
  try {
    ElasticBody b(CaseFile::parse(text, "case.toml", set));
  } catch (const fsi::InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ElasticBody, MassAndVolumeOfTheBox) {
  for (int order : {1, 2}) {
    CaseOptions o;
    o.order = order;
    auto b = make(o);
    EXPECT_NEAR(b.volume(), kS * kB * kH, 1e-15);
    EXPECT_NEAR(b.mass(), kRho * kS * kB * kH, 1e-12);
  }
}

TEST(ElasticBody, SelfWeightOfAColumnIsExactAtTheNodes) {
  // u_z(h) = -rho g h^2 / (2E) for nu = 0 (uniaxial): Q1 nodal values are exact, Q2 exact.
  for (int order : {1, 2}) {
    CaseOptions o;
    o.order = order;
    o.nx = 1;
    o.nz = 4;
    o.material = "linear_elastic";
    o.gravity_z = -9.8;
    auto b = make(o);
    b.solve_static();
    const double exact = -kRho * 9.8 * kH * kH / (2 * kE);
    EXPECT_NEAR(b.watch_displacements()[2] / exact, 1.0, 1e-9) << "order " << order;
  }
}

TEST(ElasticBody, InterfaceCellsAreTheCellsTouchingTheWettedFacesInVtkOrder) {
  for (int order : {2, 1}) {
    SCOPED_TRACE("element order " + std::to_string(order));
    CaseOptions o;
    o.order = order;
    o.nx = 3;
    o.ny = 4;
    o.nz = 5;
    auto b = make(o);
    // 3 x 4 x 5 cells; those with no corner on x-, x+, y-, y+ or z+: 1 x 2 x 4.
    EXPECT_EQ(b.n_interface_cells(), 60u - 8u);
    const std::size_t n = b.n_interface_nodes();
    std::vector<double> x(3 * n), v(3 * n);
    b.interface_positions(x.data());
    b.interface_velocities(v.data());
    const auto& cells = b.interface_cells();
    ASSERT_EQ(cells.size(), 8 * b.n_interface_cells());
    for (std::size_t c = 0; c < b.n_interface_cells(); ++c) {
      const std::uint32_t* k = &cells[8 * c];
      auto p = [&](int i, int d) { return x[3 * k[i] + d]; };
      // VTK: 0 -> 1 along +x, 0 -> 3 along +y, 0 -> 4 along +z (bottom face counter-clockwise)
      double e1[3], e3[3], e4[3];
      for (int d = 0; d < 3; ++d) {
        e1[d] = p(1, d) - p(0, d);
        e3[d] = p(3, d) - p(0, d);
        e4[d] = p(4, d) - p(0, d);
      }
      const double vol = (e1[1] * e3[2] - e1[2] * e3[1]) * e4[0] +
                         (e1[2] * e3[0] - e1[0] * e3[2]) * e4[1] +
                         (e1[0] * e3[1] - e1[1] * e3[0]) * e4[2];
      EXPECT_NEAR(vol, (kS / 3) * (kB / 4) * (kH / 5), 1e-15);
      for (int i = 0; i < 4; ++i) EXPECT_LT(p(i, 2), p(i + 4, 2));  // 4-7 above 0-3
      EXPECT_NEAR(p(2, 0), p(1, 0), 1e-15);  // 2 is across the diagonal from 0
      EXPECT_NEAR(p(2, 1), p(3, 1), 1e-15);
    }
    for (double vi : v) EXPECT_EQ(vi, 0.0);
    // A depth of one cell takes in every cell.
    o.interface_depth = kS / 3;
    EXPECT_EQ(make(o).n_interface_cells(), 60u);
    // No wetted faces: no interface.
    o.wetted = "[]";
    EXPECT_EQ(make(o).n_interface_cells(), 0u);
  }
}

TEST(ElasticBody, InterfaceForcesAreNodalLoads) {
  // The same total tip force as interface forces on the top nodes, or as a consistent face load.
  CaseOptions o;
  o.order = 1;
  o.nx = 3;
  o.ny = 2;
  o.nz = 12;
  o.material = "linear_elastic";
  o.wetted = "[\"z+\"]";
  auto b = make(o);
  const std::size_t n = b.n_interface_nodes();
  std::vector<double> x(3 * n), f(3 * n, 0.0);
  b.interface_positions(x.data());
  const double P = 0.01;
  int top = 0;
  for (std::size_t k = 0; k < n; ++k) top += std::abs(x[3 * k + 2] - kH) < 1e-12;
  EXPECT_EQ(top, 4 * 3);
  // Consistent nodal loads of a uniform traction on the 3 x 2 top faces: each node gets
  // P/24 per top face it belongs to (1, 2 or 4 of them).
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(x[3 * k + 2] - kH) > 1e-12) continue;
    const bool ix = std::abs(x[3 * k]) > 1e-12 && std::abs(x[3 * k] - kS) > 1e-12;
    const bool iy = std::abs(x[3 * k + 1]) > 1e-12 && std::abs(x[3 * k + 1] - kB) > 1e-12;
    f[3 * k] = P / 24 * (ix ? 2 : 1) * (iy ? 2 : 1);
  }
  b.set_interface_forces(f.data());
  b.solve_static();
  const double d_iface = b.watch_displacements()[0];
  o.tip_force = P;
  auto ref = make(o);
  ref.solve_static();
  const double d_load = ref.watch_displacements()[0];
  EXPECT_NEAR(d_iface / d_load, 1.0, 1e-9);
  // Positions out are the reference positions plus the displacement of those nodes.
  std::vector<double> x1(3 * n);
  b.interface_positions(x1.data());
  const auto& nodes = b.interface_fe_nodes();
  for (std::size_t k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d)
      EXPECT_DOUBLE_EQ(x1[3 * k + d], b.reference_positions()[3 * nodes[k] + d] +
                                          b.displacement()[3 * nodes[k] + d]);
  // A non-finite force is refused.
  f[0] = NAN;
  EXPECT_THROW(b.set_interface_forces(f.data()), fsi::RunError);
}

TEST(ElasticBody, AdvanceSubcyclesWithTheStableStep) {
  CaseOptions o;
  o.order = 1;
  o.nx = 2;
  o.nz = 6;
  o.preload = 0.01;
  auto b = make(o);
  const double dt = b.stable_time_step();
  EXPECT_GT(dt, 0);
  EXPECT_EQ(b.advance(3.5 * dt), 4);
  EXPECT_NEAR(b.time(), 3.5 * dt, 1e-15);
  EXPECT_EQ(b.steps(), 4);
  // The watch point is the tip: released from the bend, it has started back (u_x decreasing).
  const double tip = b.displacement_at({{kS / 2, kB / 2, kH}})[0];
  EXPECT_DOUBLE_EQ(b.watch_displacements()[0], tip);
  const double before = tip;
  b.advance(20 * dt);
  EXPECT_LT(b.watch_displacements()[0], before);
}

TEST(ElasticBody, ReadsAGmshMeshWithPhysicalBoundaryTags) {
  // 1 x 1 x 4 hexahedra written as Gmsh 2.2: base quads tagged 1, top quads 2.
  const std::string path = std::string(FSI_BINARY_DIR) + "/test_structure_fem_column.msh";
  {
    std::ofstream m(path);
    const int nz = 4;
    m << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << 4 * (nz + 1) << "\n";
    int id = 1;
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= 1; ++j)
        for (int i = 0; i <= 1; ++i)
          m << id++ << " " << i * kS << " " << j * kB << " " << k * kH / nz << "\n";
    auto node = [](int i, int j, int k) { return 1 + i + 2 * j + 4 * k; };
    m << "$EndNodes\n$Elements\n" << nz + 2 << "\n";
    int e = 1;
    for (int k = 0; k < nz; ++k)
      m << e++ << " 5 2 10 1 " << node(0, 0, k) << " " << node(1, 0, k) << " " << node(1, 1, k)
        << " " << node(0, 1, k) << " " << node(0, 0, k + 1) << " " << node(1, 0, k + 1) << " "
        << node(1, 1, k + 1) << " " << node(0, 1, k + 1) << "\n";
    m << e++ << " 3 2 1 2 " << node(0, 0, 0) << " " << node(0, 1, 0) << " " << node(1, 1, 0) << " "
      << node(1, 0, 0) << "\n";
    m << e++ << " 3 2 2 3 " << node(0, 0, nz) << " " << node(1, 0, nz) << " " << node(1, 1, nz)
      << " " << node(0, 1, nz) << "\n";
    m << "$EndElements\n";
  }
  CaseOptions o;
  o.order = 1;
  o.nx = 1;
  o.nz = 4;
  o.material = "linear_elastic";
  o.tip_force = 0.002;
  auto box = make(o);
  box.solve_static();
  std::string text = cantilever_case(o);
  text.replace(text.find("type = \"box\""), 12, "type = \"mesh\"\nfile = \"" + path + "\"");
  text.replace(text.find("size = ["), 0, "# ");
  text.replace(text.find("cells = ["), 0, "# ");
  auto file = ElasticBody(CaseFile::parse(
      text, "case.toml",
      {"structure.fixed=[\"1\"]", "structure.wetted=[\"2\"]", "structure.load[0].faces=[\"2\"]"}));
  file.solve_static();
  EXPECT_EQ(file.n_cells(), 4u);
  EXPECT_EQ(file.n_interface_cells(), 1u);
  EXPECT_NEAR(file.watch_displacements()[0] / box.watch_displacements()[0], 1.0, 1e-9);
  std::filesystem::remove(path);
}

TEST(ElasticBody, MeshDependentInputErrorsNameTheKey) {
  CaseOptions o;
  std::string text = cantilever_case(o);
  text.replace(text.find("type = \"box\""), 12, "type = \"mesh\"\nfile = \"no_such_mesh.msh\"");
  auto e = error_of(text);
  EXPECT_NE(e.find("structure.geometry.file"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  e = error_of(cantilever_case(o), {"structure.fixed=[\"7\"]"});
  EXPECT_NE(e.find("boundary id 7 is not on the mesh surface"), std::string::npos) << e;
  e = error_of(cantilever_case(o), {"structure.watch[0].point=[0.5, 0.0, 0.0]"});
  EXPECT_NE(e.find("structure.watch[0].point"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the body"), std::string::npos) << e;
}

TEST(ElasticBody, StableStepFollowsTheTangentOfTheBentState) {
  // Bent to the elastica's alpha = 2 (root strain ~15%): the tension side of St. Venant-Kirchhoff
  // is stiffer, so with cubic cells (where the axial direction takes part in the highest mode)
  // the critical step is shorter than in the straight state; the linear model does not change.
  CaseOptions o;
  o.order = 1;
  o.nx = 3;
  o.nz = 20;
  o.load_steps = 8;
  const double straight = make(o).stable_time_step();
  o.preload = 2.0 * kE * kB * kS * kS * kS / 12 / (kH * kH);
  const double bent = make(o).stable_time_step();
  EXPECT_LT(bent, 0.98 * straight);
  EXPECT_GT(bent, 0.8 * straight);
  o.material = "linear_elastic";
  EXPECT_NEAR(make(o).stable_time_step() / straight, 1.0, 1e-6);
}

TEST(ElasticBody, SuddenInterfaceLoadOvershootsToTwiceTheStaticDeflection) {
  // A tip force switched on at t = 0 through the coupling path (set_interface_forces, held over
  // every advance): an undamped oscillator peaks at twice its static deflection.
  CaseOptions o;
  o.order = 1;
  o.nx = 3;
  o.ny = 1;
  o.nz = 20;
  o.material = "linear_elastic";
  o.wetted = "[\"z+\"]";
  auto b = make(o);
  const std::size_t n = b.n_interface_nodes();
  std::vector<double> x(3 * n), f(3 * n, 0.0);
  b.interface_positions(x.data());
  const double P = 1e-3;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(x[3 * k + 2] - kH) > 1e-12) continue;
    const bool ix = std::abs(x[3 * k]) > 1e-12 && std::abs(x[3 * k] - kS) > 1e-12;
    f[3 * k] = P / 12 * (ix ? 2 : 1);  // 3 x 1 top faces: P/12 per face and corner
  }
  b.set_interface_forces(f.data());
  double peak = 0;
  const double window = 1e-3;  // a coupling window of several structure steps
  while (b.time() < 0.15) {    // past the first peak (half a period, ~0.082 s)
    b.advance(window);
    peak = std::max(peak, b.watch_displacements()[0]);
  }
  o.tip_force = P;
  o.wetted = "[]";
  auto ref = make(o);
  ref.solve_static();
  const double d_static = ref.watch_displacements()[0];
  std::printf("[ measured  ] sudden tip load: peak / static = %.4f (undamped oscillator: 2)\n",
              peak / d_static);
  EXPECT_NEAR(peak / d_static, 2.0, 0.06);
}
