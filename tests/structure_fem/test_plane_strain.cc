// Plane strain (dimension = 2, issue 17) verified like the 3D body (test_verification.cc), on
// the dam-break plate's section s x h = 0.012 x 0.080 m (E = 1 MPa, rho = 2500 kg/m^3, base
// clamped), per metre of depth, against the plane-strain beam (E' = E/(1-nu^2), beam_theory.hpp):
//  - first bending frequency of a free vibration (Q2 within 1%, Q1 within 2% on 2 mm squares),
//    at nu = 0 and at nu = 0.3 (where E' is 10% above E and the frequency 4.8% above the plane
//    stress value: the bound excludes that value);
//  - a static tip load against Timoshenko (P L^3/(3 E' I) + P L/(k G A));
//  - the elastica (St. Venant-Kirchhoff, Bisshopp & Drucker 1945) at alpha = 1, 2;
//  - the 2D body against the 3D one of one cell across the width at nu = 0 (then nothing varies
//    along y and the 3D solid is in plane strain too): the same frequency and deflection.
// Bounds are the analytic values with a stated discretisation allowance, never a measured one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fsi/case_file.hpp"
#include "structure_fem/beam_theory.hpp"
#include "structure_fem/elastic_body.hpp"
#include "structure_fem/frequency.hpp"

using fsi::CaseFile;
using fsi::fem::ElasticBody;

namespace {

constexpr double kS = 0.012, kH = 0.080, kE = 1.0e6, kRho = 2500.0;

struct Plate {
  int dimension = 2;
  int order = 2;
  int nx = 2, nz = 10;
  double nu = 0.0;
  std::string material = "saint_venant_kirchhoff";
  std::string analysis = "dynamic";
  double end_time = 0.7;
  double tip_force = 0;  // N per metre (2D) or N (3D), along x on z+, dead
  double preload = 0;    // the same, released at t = 0
  int load_steps = 1;
  double thickness = kS;
};

std::string case_text(const Plate& p) {
  std::ostringstream s;
  s.precision(17);
  const bool plane = p.dimension == 2;
  s << "dimension = " << p.dimension << "\nend_time = " << p.end_time
    << "\ngravity = [0.0, 0.0, 0.0]\n[structure]\nelement_order = " << p.order << "\nmaterial = \""
    << p.material << "\"\nanalysis = \"" << p.analysis << "\"\nyoungs_modulus = " << kE
    << "\npoisson_ratio = " << p.nu << "\ndensity = " << kRho
    << "\nfixed = [\"z-\"]\nwetted = [\"x-\", \"x+\", \"z+\"]\nload_steps = " << p.load_steps
    << "\n[structure.geometry]\n";
  if (plane)
    s << "size = [" << p.thickness << ", " << kH << "]\ncells = [" << p.nx << ", " << p.nz << "]\n";
  else  // 1 m wide, one cell across: the 3D twin of the plane body
    s << "size = [" << p.thickness << ", 1.0, " << kH << "]\ncells = [" << p.nx << ", 1, " << p.nz
      << "]\n";
  if (p.tip_force != 0)
    s << "[[structure.load]]\nfaces = [\"z+\"]\nforce = [" << p.tip_force << ", 0.0, 0.0]\n";
  if (p.preload != 0)
    s << "[structure.preload]\nfaces = [\"z+\"]\nforce = [" << p.preload << ", 0.0, 0.0]\n";
  s << "[[structure.watch]]\nname = \"tip\"\npoint = [" << p.thickness / 2 << ", "
    << (plane ? 0.0 : 0.5) << ", " << kH << "]\n";
  return s.str();
}

ElasticBody make(const Plate& p) {
  return ElasticBody(CaseFile::parse(case_text(p), "plate.toml"));
}

fsi::fem::CantileverBeam beam(const Plate& p) {
  return fsi::fem::plane_strain_beam(kH, p.thickness, kE, p.nu, kRho);
}

double free_frequency(const Plate& p, int* periods = nullptr) {
  auto b = make(p);
  std::vector<double> t, x;
  const double dt = b.stable_time_step();
  while (b.time() < p.end_time) {
    b.advance(dt);
    t.push_back(b.time());
    x.push_back(b.watch_displacements()[0]);
  }
  const auto est = fsi::fem::crossing_frequency(t, x);
  if (periods) *periods = est.periods;
  return est.frequency;
}

}  // namespace

TEST(PlaneStrain, BodyIsOneMetreDeepInTheXzPlane) {
  Plate p;
  auto b = make(p);
  EXPECT_NEAR(b.mass(), kRho * kS * kH, 1e-12);  // kg per metre of depth
  EXPECT_NEAR(b.volume(), kS * kH, 1e-15);
  EXPECT_EQ(b.n_cells(), 20u);
  EXPECT_EQ(b.n_nodes(), 5u * 21u);  // Q2: (2 nx + 1)(2 nz + 1)
  for (std::size_t n = 0; n < b.n_nodes(); ++n) EXPECT_EQ(b.reference_positions()[3 * n + 1], 0.0);
  // The interface cells are quadrilaterals of 4 corner nodes, counter-clockwise seen from -y.
  ASSERT_EQ(b.interface_cells().size(), 4 * b.n_interface_cells());
  std::vector<double> x(3 * b.n_interface_nodes());
  b.interface_positions(x.data());
  for (std::size_t c = 0; c < b.n_interface_cells(); ++c) {
    double area2 = 0;  // shoelace in (x, z): positive = counter-clockwise with x right, z up
    for (int k = 0; k < 4; ++k) {
      const auto a = b.interface_cells()[4 * c + k], n = b.interface_cells()[4 * c + (k + 1) % 4];
      area2 += x[3 * a] * x[3 * n + 2] - x[3 * n] * x[3 * a + 2];
    }
    EXPECT_NEAR(area2 / 2, kS * kH / 20, 1e-12) << "cell " << c;
  }
}

TEST(PlaneStrain, DirectionsAndFacesOutOfThePlaneAreRefused) {
  // The one plane rule (fsi/dimension.hpp): directions must have y = 0, points and extents may
  // be [x, z] or [x, y, z] with y ignored (a 3D file's x-z section).
  Plate p;
  const std::string text = case_text(p);
  EXPECT_THROW(ElasticBody(CaseFile::parse(text, "plate.toml", {"structure.fixed=[\"y-\"]"})),
               fsi::InputError);
  EXPECT_THROW(ElasticBody(CaseFile::parse(text, "plate.toml", {"gravity=[0.0, 1.0, -9.8]"})),
               fsi::InputError);
  EXPECT_THROW(
      ElasticBody(CaseFile::parse(text, "plate.toml", {"structure.geometry.size=[0.01,1,0.08,1]"})),
      fsi::InputError);
  EXPECT_THROW(ElasticBody(CaseFile::parse(text, "plate.toml", {"dimension=4"})), fsi::InputError);
  try {
    ElasticBody(CaseFile::parse(text, "plate.toml", {"gravity=[0.0, 0.1, 0.0]"}));
    FAIL() << "gravity out of the plane was accepted";
  } catch (const fsi::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gravity"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("x-z plane"), std::string::npos);
  }
  // A 3D file's size and watch point: their y is ignored, the same plate as [x, z].
  std::ostringstream size;
  size.precision(17);
  size << "structure.geometry.size=[" << kS << ", 0.146, " << kH << "]";
  const ElasticBody a(CaseFile::parse(text, "plate.toml"));
  const ElasticBody b(
      CaseFile::parse(text, "plate.toml", {size.str(), "structure.geometry.cells=[2, 3, 10]"}));
  EXPECT_EQ(a.n_cells(), b.n_cells());
  EXPECT_EQ(a.n_nodes(), b.n_nodes());
  EXPECT_DOUBLE_EQ(a.mass(), b.mass());
}

TEST(PlaneStrain, FirstFrequencyQ2AgainstThePlaneStrainBeam) {
  // Allowance 1%: Q2 on 2 x 10 is +0.1% against Timoshenko in 3D (the same cells in x-z).
  for (const double nu : {0.0, 0.3}) {
    Plate p;
    p.nu = nu;
    p.preload = 0.5;  // N/m: a tip bend ~0.6 mm, the linear regime
    int periods = 0;
    const double f = free_frequency(p, &periods);
    const double f_t = fsi::fem::timoshenko_frequency(beam(p));
    const double f_eb = fsi::fem::euler_bernoulli_frequency(beam(p));
    // Plane stress (E, not E'): what a 2D code without the plane-strain modulus would match.
    auto stress = beam(p);
    stress.youngs_modulus = kE;
    const double f_ps = fsi::fem::euler_bernoulli_frequency(stress);
    std::printf(
        "[ measured  ] plane strain Q2 2x10, nu = %.1f: f1 = %.4f Hz over %d periods, %+.2f%% vs "
        "Timoshenko %.4f, %+.2f%% vs Euler-Bernoulli %.4f (plane stress EB %.4f)\n",
        nu, f, periods, 100 * (f / f_t - 1), f_t, 100 * (f / f_eb - 1), f_eb, f_ps);
    ASSERT_GE(periods, 3);
    EXPECT_NEAR(f / f_t, 1.0, 0.01);
    if (nu > 0) {
      EXPECT_GT(std::abs(f / f_ps - 1), 0.03);  // E' matters, and is used
    }
  }
}

TEST(PlaneStrain, FirstFrequencyQ1OnTwoMillimetreSquares) {
  // Fully integrated bilinear quadrilaterals lock in bending like the trilinear hexahedra: 3D
  // gives +0.74% on 6 x 1 x 40 (structure_fem/README.md). Allowance 2%, above the reference.
  Plate p;
  p.order = 1;
  p.nx = 6;
  p.nz = 40;
  p.preload = 0.5;
  int periods = 0;
  const double f = free_frequency(p, &periods);
  const double f_t = fsi::fem::timoshenko_frequency(beam(p));
  std::printf("[ measured  ] plane strain Q1 6x40: f1 = %.4f Hz, %+.2f%% vs Timoshenko\n", f,
              100 * (f / f_t - 1));
  ASSERT_GE(periods, 3);
  EXPECT_GT(f, f_t);  // locking stiffens
  EXPECT_LT(f / f_t, 1.02);
}

TEST(PlaneStrain, StaticTipLoadAgainstTimoshenko) {
  // Allowance 1% at nu = 0 (3D Q2 2 x 1 x 10: -0.04%); 1.5% at nu = 0.3, where beam theory's
  // own error grows: Cowper's shear coefficient with nu' is a 3D section's, and the clamped
  // root of a stubby plate (h/s = 6.7) is not the beam's. P = 0.01 N/m: tip ~0.6% of h, linear.
  for (const double nu : {0.0, 0.3}) {
    Plate p;
    p.nu = nu;
    p.material = "linear_elastic";
    p.analysis = "static";
    p.tip_force = 0.01;
    auto b = make(p);
    b.solve_static();
    const double d = b.watch_displacements()[0];
    const double d_t = fsi::fem::timoshenko_tip_deflection(beam(p), p.tip_force);
    const double d_eb = fsi::fem::euler_bernoulli_tip_deflection(beam(p), p.tip_force);
    std::printf(
        "[ measured  ] plane strain static tip load, Q2 linear, nu = %.1f: %.6e m, %+.2f%% vs "
        "Timoshenko, %+.2f%% vs P h^3/(3E'I)\n",
        nu, d, 100 * (d / d_t - 1), 100 * (d / d_eb - 1));
    EXPECT_NEAR(d / d_t, 1.0, nu == 0 ? 0.01 : 0.015);
  }
}

TEST(PlaneStrain, ElasticaLargeDeflectionWithStVenantKirchhoff) {
  // Bisshopp & Drucker (1945): tip deflection / L at alpha = P L^2/(E I) = 1, 2. The plate's
  // shear (h/s = 6.7) adds ~1.5%, as in 3D (README: +1.6%, +1.9%): allowance 2.5%.
  const double alphas[2] = {1.0, 2.0}, expected[2] = {0.3017, 0.4935};
  for (int k = 0; k < 2; ++k) {
    Plate p;
    p.nz = 12;
    p.analysis = "static";
    p.load_steps = 8;
    const auto bm = beam(p);
    p.tip_force = alphas[k] * bm.youngs_modulus * bm.second_moment() / (kH * kH);
    auto b = make(p);
    b.solve_static();
    const double d = b.watch_displacements()[0] / kH;
    std::printf("[ measured  ] plane strain elastica alpha = %.0f: SVK %.4f (%+.2f%% vs %.4f)\n",
                alphas[k], d, 100 * (d / expected[k] - 1), expected[k]);
    EXPECT_NEAR(d / expected[k], 1.0, 0.025);
  }
}

TEST(PlaneStrain, AgreesWithTheThreeDimensionalBodyOfOneCellAcrossAtZeroPoisson) {
  // At nu = 0 a 3D plate of one cell across a 1 m width is in plane strain as well: the same
  // discretisation in x-z, so the same frequency and deflection to round-off (per metre).
  Plate p2, p3;
  p3.dimension = 3;
  for (Plate* p : {&p2, &p3}) {
    p->material = "saint_venant_kirchhoff";
    p->analysis = "static";
    p->tip_force = 0.05;
  }
  auto b2 = make(p2), b3 = make(p3);
  b2.solve_static();
  b3.solve_static();
  EXPECT_NEAR(b2.watch_displacements()[0] / b3.watch_displacements()[0], 1.0, 1e-8);
  EXPECT_NEAR(b2.mass(), b3.mass(), 1e-12);
  EXPECT_NEAR(b2.stable_time_step() / b3.stable_time_step(), 1.0, 0.02);
}

TEST(PlaneStrain, UndampedEnergyWithinOnePercentOverTenPeriods) {
  // A large swing (St. Venant-Kirchhoff in its nonlinear range), as the 3D check: the explicit
  // integrator is symplectic, the balance oscillates and does not drift. Energies per metre.
  Plate p;
  p.order = 1;
  p.nx = 3;
  p.nz = 20;
  p.preload = 10.0;  // N/m: a tip swing of ~8% of h
  p.load_steps = 4;
  p.end_time = 10.5 / 6.0;
  auto b = make(p);
  const double e0 = b.energies().balance();
  double worst = 0;
  const double dt = b.stable_time_step();
  for (long k = 0; b.time() < p.end_time; ++k) {
    b.advance(dt);
    if (k % 10 == 0) worst = std::max(worst, std::abs(b.energies().balance() - e0) / e0);
  }
  const double tip = std::abs(b.watch_displacements()[0]);
  std::printf("[ measured  ] plane strain energy: max |E - E0| / E0 = %.2e over 10 periods\n",
              worst);
  EXPECT_GT(e0, 0);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(tip, 0.2 * kH);  // bounded motion
}

TEST(PlaneStrain, ReadsAGmshQuadrilateralMeshInTheXzPlane) {
  // 1 x 4 quadrilaterals written as Gmsh 2.2 in the file's (x, y), read as (x, z): the base line
  // tagged 1, the top line 2. The same static tip load as the box of the same cells.
  const std::string path = std::string(FSI_BINARY_DIR) + "/test_structure_fem_plate_2d.msh";
  const int nz = 4;
  {
    std::ofstream m(path);
    m << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << 2 * (nz + 1) << "\n";
    int id = 1;
    for (int k = 0; k <= nz; ++k)
      for (int i = 0; i <= 1; ++i) m << id++ << " " << i * kS << " " << k * kH / nz << " 0\n";
    auto node = [](int i, int k) { return 1 + i + 2 * k; };
    m << "$EndNodes\n$Elements\n" << nz + 2 << "\n";
    int e = 1;
    for (int k = 0; k < nz; ++k)
      m << e++ << " 3 2 10 1 " << node(0, k) << " " << node(1, k) << " " << node(1, k + 1) << " "
        << node(0, k + 1) << "\n";
    m << e++ << " 1 2 1 2 " << node(0, 0) << " " << node(1, 0) << "\n";
    m << e++ << " 1 2 2 3 " << node(1, nz) << " " << node(0, nz) << "\n";
    m << "$EndElements\n";
  }
  Plate p;
  p.order = 1;
  p.nx = 1;
  p.nz = nz;
  p.material = "linear_elastic";
  p.analysis = "static";
  p.tip_force = 0.01;
  auto box = make(p);
  box.solve_static();
  std::string text = case_text(p);
  text.replace(text.find("[structure.geometry]\n"), 21,
               "[structure.geometry]\ntype = \"mesh\"\nfile = \"" + path + "\"\n# ");
  text.replace(text.find("cells = ["), 0, "# ");
  auto file = ElasticBody(CaseFile::parse(
      text, "plate.toml",
      {"structure.fixed=[\"1\"]", "structure.wetted=[\"2\"]", "structure.load[0].faces=[\"2\"]"}));
  file.solve_static();
  EXPECT_EQ(file.n_cells(), 4u);
  EXPECT_EQ(file.n_interface_cells(), 1u);
  EXPECT_NEAR(file.watch_displacements()[0] / box.watch_displacements()[0], 1.0, 1e-9);
  std::filesystem::remove(path);
}
