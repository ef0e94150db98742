// The corrected sum-form pressure gradient (SolverParams::gradient_correction, case key
// fluid.pressure_gradient = "corrected"): Eq. 6's pair vectors multiplied by C = M^-1 with
// M_i = (d / n0) sum_j w_ij r_ij r_ij^T / r_ij^2. What it must do: leave the cubic lattice alone
// (M = I there), recover a linear pressure field's gradient on a disordered arrangement where
// Eq. 6 does not, and keep every pair force's reaction, walls included (Eq. 41).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "lattice_helpers.hpp"
#include "mps/dimension.hpp"
#include "mps/shapes.hpp"

using namespace mps;

namespace {

// A cube of n^3 particles of spacing l, each moved by up to +-jitter l along every axis.
Particles jittered_cube(int n, double l, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * l, jitter * l);
  Particles p;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) p.add(a * l + u(rng), b * l + u(rng), c * l + u(rng), l);
  return p;
}

struct Errors {
  double worst = 0, mean = 0;
};

// Gradient of P = P0 + G.(x - x_i) at interior particles i (P_i = P0 at the particle itself, so
// the sum form's 2 P_i sum w r / r^2 term is the part a disordered arrangement does not cancel;
// P0 = 0 isolates the first-order part that the correction is for).
Errors linear_field_errors(bool corrected, double p0) {
  const double l = 0.01;
  const int n = 15;
  SolverParams prm;
  prm.gradient_correction = corrected;
  prm.clamp_negative_pressure = false;
  Solver s(prm, jittered_cube(n, l, 0.2, 7), {}, GhostCells{});
  s.compute_number_density();  // surface flags, which the correction reads
  auto& q = s.particles();
  const double G[3] = {1000.0, -400.0, 2500.0};  // Pa/m
  const double lo = 3.5 * l, hi = (n - 1) * l - 3.5 * l;
  Errors e;
  int count = 0;
  std::vector<double> gx, gy, gz;
  for (std::size_t i = 0; i < q.size(); i += 37) {
    if (q.x[i] < lo || q.x[i] > hi || q.y[i] < lo || q.y[i] > hi || q.z[i] < lo || q.z[i] > hi)
      continue;
    if (q.surface[i]) continue;  // n < beta n0 (Eq. 9): P = 0 in a run, and C = I
    const double xi = q.x[i], yi = q.y[i], zi = q.z[i];
    for (std::size_t j = 0; j < q.size(); ++j)
      q.p[j] = p0 + G[0] * (q.x[j] - xi) + G[1] * (q.y[j] - yi) + G[2] * (q.z[j] - zi);
    s.pressure_gradient_pass(gx, gy, gz);
    const double err =
        std::hypot(gx[i] - G[0], gy[i] - G[1], gz[i] - G[2]) / std::hypot(G[0], G[1], G[2]);
    e.worst = std::max(e.worst, err);
    e.mean += err;
    ++count;
  }
  EXPECT_GT(count, 10);
  e.mean /= count;
  return e;
}

}  // namespace

TEST(GradientCorrection, RecoversALinearFieldOnADisorderedArrangement) {
  const Errors sum = linear_field_errors(false, 0.0), cor = linear_field_errors(true, 0.0);
  std::printf(
      "linear field, jitter 0.2 l: Eq. 6 mean %.4f worst %.4f; corrected mean %.4f worst "
      "%.4f\n",
      sum.mean, sum.worst, cor.mean, cor.worst);
  EXPECT_GT(sum.mean, 0.03);   // Eq. 6 alone is only exact on the lattice
  EXPECT_LT(cor.worst, 1e-9);  // C_i M_i G = G
}

TEST(GradientCorrection, LeavesTheCubicLatticeAlone) {
  // On the undisturbed lattice M = I, so the corrected and the plain gradient agree.
  SolverParams plain, corr;
  corr.gradient_correction = true;
  const double l = 0.01;
  Solver a(plain, jittered_cube(13, l, 0.0, 1), {}, GhostCells{});
  Solver b(corr, jittered_cube(13, l, 0.0, 1), {}, GhostCells{});
  std::vector<double> ax, ay, az, bx, by, bz;
  for (Solver* s : {&a, &b}) {
    s->compute_number_density();
    auto& q = s->particles();
    for (std::size_t j = 0; j < q.size(); ++j) q.p[j] = 5000.0 + 3000.0 * q.z[j] - 700.0 * q.x[j];
  }
  a.pressure_gradient_pass(ax, ay, az);
  b.pressure_gradient_pass(bx, by, bz);
  const auto& q = a.particles();
  const double lo = 3.5 * l, hi = 12 * l - 3.5 * l;
  int count = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (q.x[i] < lo || q.x[i] > hi || q.y[i] < lo || q.y[i] > hi || q.z[i] < lo || q.z[i] > hi)
      continue;
    EXPECT_NEAR(bx[i], ax[i], 1e-6 * 3000.0);
    EXPECT_NEAR(bz[i], az[i], 1e-6 * 3000.0);
    EXPECT_NEAR(az[i], 3000.0, 1e-6 * 3000.0);  // and the lattice gives the field's gradient
    ++count;
  }
  EXPECT_GT(count, 100);
}

TEST(GradientCorrection, EveryPairForceKeepsItsReactionWallsIncluded) {
  // Disordered particles over a floor of ghost cells, arbitrary pressures: the particles'
  // pressure forces V_i grad P_i sum to the cells' Eq. 41 forces (fluid pairs cancel).
  const double l = 0.01;
  Particles p = jittered_cube(10, l, 0.15, 3);
  for (auto& z : p.z) z += l;  // the lowest layer ~l/2 .. 1.5 l above the floor z = 0.5 l
  GhostCells cells;
  mps_test::add_cell_slab(cells, l, -3.0 * l, 0.5 * l, 0.06, 0.045, 0.045);
  SolverParams prm;
  prm.gradient_correction = true;
  prm.gravity = {0, 0, -9.8};
  Solver s(prm, p, {WallInfo{"floor", true, false}}, cells);
  s.compute_number_density();
  auto& q = s.particles();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 3000.0);
  for (auto& v : q.p) v = u(rng);
  std::vector<double> gx, gy, gz;
  s.pressure_gradient_pass(gx, gy, gz);
  double fx = 0, fy = 0, fz = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double v = l * l * l;
    fx += v * gx[i], fy += v * gy[i], fz += v * gz[i];
  }
  const Vec3 w = s.wall_force(0);
  std::printf("sum V grad P (%.6g, %.6g, %.6g) N, wall (%.6g, %.6g, %.6g) N\n", fx, fy, fz, w[0],
              w[1], w[2]);
  ASSERT_GT(std::fabs(w[2]), 1.0);  // the floor does carry load
  EXPECT_NEAR(fx, w[0], 1e-9 * std::fabs(w[2]));
  EXPECT_NEAR(fy, w[1], 1e-9 * std::fabs(w[2]));
  EXPECT_NEAR(fz, w[2], 1e-9 * std::fabs(w[2]));
}

namespace {
// A 2:1 level interface at z = 0 (fine l = 1 above, coarse l = 2 below, each coarse particle
// the centre of 2^d fine lattice points, so that its virtual split continues the fine lattice)
// carrying the hydrostatic field P = rho g (H - z), H above the block: the pressure gradient's
// error, max over the particles of the first three layers on each side (away from the block's
// sides and top), in units of rho g. `dim` 2 or 3.
double interface_gradient_error(int dim, bool difference, double* coarse_layer0 = nullptr) {
  const double rho = 1000.0, g = 9.8, H = 20.0, half = 14.0;
  const Dimension d{dim};
  Particles p;
  const int mf = static_cast<int>(half), mc = mf / 2;
  const int yf = dim == 3 ? mf : 0, yc = dim == 3 ? mc : 0;
  for (int a = -mf; a < mf; ++a)  // fine: x = a + 1/2, 0 < z < 10
    for (int b = -yf; b < (dim == 3 ? yf : 1); ++b)
      for (double z = 0.5; z < 10.0; z += 1.0) p.add(a + 0.5, dim == 3 ? b + 0.5 : 0.0, z, 1.0);
  for (int a = -mc; a < mc; ++a)  // coarse: x = 2 a + 1, -10 < z < 0
    for (int b = -yc; b < (dim == 3 ? yc : 1); ++b)
      for (double z = -1.0; z > -10.0; z -= 2.0)
        p.add(2 * a + 1.0, dim == 3 ? 2 * b + 1.0 : 0.0, z, 2.0);
  SolverParams prm;
  prm.dimension = d;
  prm.gravity = {0, 0, -g};
  prm.gradient_correction = true;
  prm.cross_level_difference = difference;
  prm.clamp_negative_pressure = false;
  GhostCells cells;
  cells.dim = d;
  Solver s(prm, p, {}, cells);
  s.compute_number_density();
  auto& q = s.particles();
  for (std::size_t i = 0; i < q.size(); ++i) q.p[i] = rho * g * (H + 10.0 - q.z[i]);
  std::vector<double> gx, gy, gz;
  s.pressure_gradient_pass(gx, gy, gz);
  double worst = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double reach = 6.5;  // beyond r_e = 2.9 l_c of the block's sides
    if (std::fabs(q.x[i]) > half - reach || std::fabs(q.y[i]) > half - reach) continue;
    if (q.z[i] > 3.0 || q.z[i] < -6.0) continue;  // three layers on each side
    EXPECT_FALSE(q.surface[i]);
    const double e = std::hypot(gx[i], gy[i], gz[i] + rho * g) / (rho * g);
    worst = std::max(worst, e);
    if (coarse_layer0 && std::fabs(q.z[i] + 1.0) < 1e-9)
      *coarse_layer0 = std::max(*coarse_layer0, e);
  }
  return worst;
}
}  // namespace

TEST(GradientCorrection, CrossLevelDifferenceFormCarriesAHydrostaticFieldAcrossALevelInterface) {
  // SolverParams::cross_level_difference (fluid.cross_level_gradient = "difference", the
  // enhanced preset). The symmetric form (P_i C_j + P_j C_i) leaves the coarse layer at the
  // interface with P_i times the zero-order error of its coarse kernel sampled at the fine
  // particles (Eq. 13), a push of order P_i / l_c even on these ideal lattices; the difference
  // form is exact for the linear field there (the fine particles see the fine lattice through
  // the virtual split, Eq. 14-15 and 19 with the hydrostatic correction).
  for (int dim : {2, 3}) {
    double sym0 = 0.0;
    const double sym = interface_gradient_error(dim, false, &sym0);
    const double dif = interface_gradient_error(dim, true);
    std::printf(
        "%dD 2:1 interface, |grad P + rho g| / rho g: symmetric %.4f (coarse layer 0 %.4f),"
        " difference %.2e\n",
        dim, sym, sym0, dif);
    EXPECT_GT(sym0, 0.1) << dim << "D";  // what the difference form is for
    EXPECT_LT(dif, 1e-9) << dim << "D";
  }
}
