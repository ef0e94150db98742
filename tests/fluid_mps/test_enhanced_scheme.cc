// The enhanced scheme's operators (fluid.scheme = "enhanced", fluid_mps/src/scheme.cc), each
// against what it exists for:
//  - the continuity density's divergence (density_pass.cc) is exact for a linear velocity field
//    on the lattice;
//  - the Fourtakas density diffusion does nothing to a hydrostatic density field, where the
//    Molteni-Colagrossi form (no hydrostatic subtraction) changes it next to the surface and the
//    floor (the trap that slowly wrecks a tank at rest);
//  - the wall terms restricted to the walls' normal axes (SolverParams::wall_normal_terms) keep
//    the hydrostatic support of the particles along a side wall whatever their height relative
//    to the wall's cells, where the full terms lose part of it (the wall-driven instability);
//  - shifting leaves a block moving in one piece as it is, and evens out a disordered one;
//  - mistyped choices are refused naming the key and the choices.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"
#include "mps/scene.hpp"
#include "mps/scheme.hpp"
#include "still_water_tank.hpp"

using namespace mps;

namespace {

// The 0.3 x 0.1 x 0.3 m tank of 20 mm particles (still_water_tank.hpp) with `extra` [fluid] keys.
std::string tank_case(const std::string& extra = "") {
  return mps_test::still_water_tank("end_time = 1.0", "sound_speed = 20.0\n" + extra);
}

// A cube of water of side `size` (m) at 20 mm, no walls and no gravity, in a domain large enough
// to fly in; `fluid` adds [fluid] keys.
std::string block_case(double size, const std::string& fluid) {
  const std::string a = std::to_string(size);
  return "end_time = 1.0\ngravity = [0.0, 0.0, 0.0]\n[fluid]\nsound_speed = 20.0\n" + fluid +
         "\ndomain_min = [-1.0, -1.0, -1.0]\ndomain_max = [2.0, 2.0, 2.0]\n"
         "[[fluid.region]]\nmin = [0.0, 0.0, 0.0]\nmax = [" +
         a + ", " + a + ", " + a + "]\nspacing = 0.02\n";
}

Scene scene(const std::string& text, const std::vector<std::string>& overrides = {}) {
  auto cf = fsi::CaseFile::parse(text, "test.toml", overrides);
  return build_scene(cf);
}

constexpr double kRho = 1000.0, kG = 9.8, kDepth = 0.3, kC = 20.0;

// Sets the hydrostatic density (continuity) and pressure of the tank's water at rest.
void set_hydrostatic(Solver& s) {
  auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double P = kRho * kG * (kDepth - p.z[i]);
    p.rho[i] = kRho + P / (kC * kC);
    p.p[i] = P;
    p.vx[i] = p.vy[i] = p.vz[i] = 0.0;
  }
}

// Largest density change of one evaluation over dt at rest (diffusion alone acts).
double diffusion_change(const std::string& form) {
  auto sc =
      scene(tank_case(), {"fluid.density_model=continuity", "fluid.density_diffusion=" + form});
  Solver& s = *sc.solver;
  set_hydrostatic(s);
  const std::vector<double> before = s.particles().rho;
  s.compute_number_density(1e-4);
  double worst = 0.0;
  for (std::size_t i = 0; i < before.size(); ++i)
    worst = std::max(worst, std::fabs(s.particles().rho[i] - before[i]));
  return worst;
}

}  // namespace

TEST(ContinuityDensity, DivergenceIsExactForALinearVelocityField) {
  // A uniform expansion u = a (x - x_c) in the middle of a cube without walls: D rho / Dt =
  // -rho div u = -3 a rho on the lattice (Eq. 6's sum form over a full neighbourhood).
  auto sc = scene(block_case(0.3, "density_model = \"continuity\""));
  Solver& s = *sc.solver;
  auto& p = s.particles();
  const double a = 0.5, dt = 1e-4, c = 0.15;
  for (std::size_t i = 0; i < p.size(); ++i)
    p.vx[i] = a * (p.x[i] - c), p.vy[i] = a * (p.y[i] - c), p.vz[i] = a * (p.z[i] - c);
  s.compute_number_density(dt);
  int checked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::fabs(p.x[i] - c) > 0.05 || std::fabs(p.y[i] - c) > 0.05 ||
        std::fabs(p.z[i] - c) > 0.05)
      continue;  // interior: more than r_e = 2.9 l from every face
    EXPECT_NEAR((p.rho[i] - kRho) / dt, -3.0 * a * kRho, 1e-6 * a * kRho);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(DensityDiffusion, FourtakasLeavesAHydrostaticFieldAloneMolteniDoesNot) {
  const double fourtakas = diffusion_change("fourtakas");
  const double molteni = diffusion_change("molteni");
  // Scale: the hydrostatic density step between two layers, rho g l / c^2 = 0.49 kg/m^3.
  const double step = kRho * kG * 0.02 / (kC * kC);
  std::printf("largest density change in 1e-4 s: Fourtakas %.3g, Molteni %.3g kg/m^3 (step %.3g)\n",
              fourtakas, molteni, step);
  EXPECT_LT(fourtakas, 1e-9 * step);
  EXPECT_GT(molteni, 1e-3 * step);  // printed: 0.77 % of it per 1e-4 s
}

TEST(DensityDiffusion, AntuonoLeavesAnyLinearFieldAloneOnAJitteredBlock) {
  // A jittered cube at rest without gravity whose density varies linearly along x (not a
  // hydrostatic field): the Antuono form's pair term psi_ij = rho_j - rho_i - (G_i + G_j)/2 . r_ij
  // vanishes with the renormalised gradient wherever the neighbourhood is not thin, the
  // Fourtakas form (which removes rho_0 g.r / c^2 only, zero here) diffuses it. The rate of
  // change of rho is the diffusion alone (u = 0).
  double change[2] = {0, 0};
  const char* forms[2] = {"antuono", "fourtakas"};
  const double slope = 5.0;  // kg/m^3 per m
  for (int f = 0; f < 2; ++f) {
    auto sc = scene(block_case(0.24, "density_model = \"continuity\""),
                    {std::string("fluid.density_diffusion=") + forms[f]});
    Solver& s = *sc.solver;
    auto& p = s.particles();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.003, 0.003);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.x[i] += u(rng), p.y[i] += u(rng), p.z[i] += u(rng);
      p.rho[i] = kRho + slope * p.x[i];
    }
    const std::vector<double> before = p.rho;
    s.compute_number_density(1e-4);
    for (std::size_t i = 0; i < p.size(); ++i)
      change[f] = std::max(change[f], std::fabs(p.rho[i] - before[i]));
  }
  // Scale: the field's step between two particles, slope l = 0.1 kg/m^3.
  const double step = slope * 0.02;
  std::printf("linear field, largest change in 1e-4 s: Antuono %.3g, Fourtakas %.3g kg/m^3\n",
              change[0], change[1]);
  EXPECT_LT(change[0], 1e-9 * step);
  EXPECT_GT(change[1], 1e-4 * step);
}

TEST(WallNormalTerms, SideWallSupportDoesNotDependOnTheOffsetFromTheCells) {
  // The tank's water at rest with its hydrostatic pressure, every particle moved down by 2 mm
  // (a tenth of the spacing) against the wall's cells: the particles along the side walls but
  // clear of the floor and the surface must still get <grad P>_z = -rho g from Eq. 6 + 34.
  for (const std::string terms : {"full", "normal"}) {
    auto sc = scene(tank_case(), {"fluid.wall_terms=" + terms});
    Solver& s = *sc.solver;
    auto& p = s.particles();
    for (std::size_t i = 0; i < p.size(); ++i) p.z[i] -= 0.002;
    s.compute_number_density();
    for (std::size_t i = 0; i < p.size(); ++i) p.p[i] = kRho * kG * (kDepth - p.z[i]);
    std::vector<double> gx, gy, gz;
    s.pressure_gradient_pass(gx, gy, gz);
    double worst = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool side = p.x[i] < 0.02 || p.x[i] > 0.28 || p.y[i] < 0.02 || p.y[i] > 0.08;
      if (!side || p.z[i] < 0.07 || p.z[i] > 0.22) continue;
      worst = std::max(worst, std::fabs(gz[i] / (kRho * kG) + 1.0));
      ++count;
    }
    std::printf("wall_terms %s: worst |<grad P>_z / rho g + 1| %.3g over %d particles\n",
                terms.c_str(), worst, count);
    EXPECT_GT(count, 100);
    if (terms == "normal")
      EXPECT_LT(worst, 1e-3) << "printed: 1.6e-4";
    else
      EXPECT_GT(worst, 0.02) << "printed: 0.13 (class means 2.6-6.8 %, README)";
  }
}

TEST(Shifting, LeavesABlockMovingInOnePieceAlone) {
  // A cube of water flying at 1 m/s without gravity or walls: every particle near its faces is
  // in the free-surface zone, shifted only along the surface, which for a perfect block is no
  // shift at all; the interior's <grad C> is zero. The block must keep its shape.
  auto sc = scene(block_case(0.2, "scheme = \"enhanced\""));
  Solver& s = *sc.solver;
  auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = 1.0;
  std::vector<double> x0 = p.x, y0 = p.y, z0 = p.z;
  std::vector<std::int64_t> id0 = p.id;
  for (int k = 0; k < 50; ++k) s.step();
  // Rigid translation: each particle's displacement equals the mean one.
  std::vector<double> dx(p.size()), dy(p.size()), dz(p.size());
  double mx = 0, my = 0, mz = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto k = static_cast<std::size_t>(p.id[i]);
    std::size_t j = 0;
    while (id0[j] != static_cast<std::int64_t>(k)) ++j;
    dx[i] = p.x[i] - x0[j], dy[i] = p.y[i] - y0[j], dz[i] = p.z[i] - z0[j];
    mx += dx[i], my += dy[i], mz += dz[i];
  }
  mx /= p.size(), my /= p.size(), mz /= p.size();
  double worst = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    worst = std::max(worst, std::hypot(dx[i] - mx, dy[i] - my, dz[i] - mz));
  EXPECT_LT(worst, 1e-6 * 0.02);
  EXPECT_NEAR(mx, s.time() * 1.0, 1e-9);
}

TEST(Shifting, EvensOutADisorderedBlock) {
  // A jittered cube moving at 1 m/s: the interior's spread of n* / n0 must fall with shifting
  // and not without it (no pressure acts: the continuity density of a uniform flow stays rho_0).
  // It levels off after about 40 steps: shifting drives <grad C> to zero, not n* to n0.
  double spread[2] = {0, 0}, start = 0;
  for (int with = 0; with < 2; ++with) {
    auto sc = scene(block_case(0.24, "density_model = \"continuity\""),
                    {std::string("fluid.shifting=") + (with ? "lind" : "none")});
    Solver& s = *sc.solver;
    auto& p = s.particles();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.002, 0.002);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.x[i] += u(rng), p.y[i] += u(rng), p.z[i] += u(rng);
      p.vx[i] = 1.0;
    }
    auto interior_spread = [&] {
      s.compute_number_density();
      double m = 0, m2 = 0;
      int c = 0;
      // Between lattice planes, so that the jitter does not decide who is inside; the block
      // moves along x.
      const double lo = 0.06 + s.time(), hi = 0.18 + s.time();
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.x[i] < lo || p.x[i] > hi || p.y[i] < 0.06 || p.y[i] > 0.18 || p.z[i] < 0.06 ||
            p.z[i] > 0.18)
          continue;
        const double r = p.n[i] / s.n0(0);
        m += r, m2 += r * r, ++c;
      }
      m /= c;
      return std::sqrt(std::max(0.0, m2 / c - m * m));
    };
    start = interior_spread();
    for (int k = 0; k < 200; ++k) s.step();
    spread[with] = interior_spread();
  }
  std::printf("n*/n0 spread: start %.5f, 200 steps without shifting %.5f, with %.5f\n", start,
              spread[0], spread[1]);
  EXPECT_NEAR(spread[0], start, 1e-6 * start);  // nothing evens it out without shifting
  EXPECT_LT(spread[1], 0.9 * spread[0]);        // printed: 0.84 of it
}

TEST(Shifting, ConsistencyMakesEq6ExactForAUniformPressureAtRest) {
  // The tank's water jittered by +-0.1 l, at rest and without gravity: nothing moves it but
  // shifting (shifting_floor 0.025 c, the enhanced preset's). Eq. 6 + 34 applied to a uniform
  // pressure P0 gives 2 P0 (d / n0) sum r w / r^2 (wall points masked by wall_terms =
  // "normal"), the zero-order error that the "consistency" vector is; shifting down it must
  // level it (at rest this error is what steepens the pressure profile, fluid_mps/README.md),
  // far better than shifting down <grad C>.
  double error[3] = {0, 0, 0}, start = 0;
  const char* forms[3] = {"none", "lind", "consistency"};
  for (int f = 0; f < 3; ++f) {
    auto sc = scene(mps_test::still_water_tank("end_time = 1.0\ngravity = [0.0, 0.0, 0.0]",
                                               "sound_speed = 20.0"),
                    {"fluid.density_model=continuity", "fluid.wall_terms=normal",
                     std::string("fluid.shifting=") + forms[f], "fluid.shifting_floor=0.025"});
    Solver& s = *sc.solver;
    auto& p = s.particles();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.002, 0.002);
    for (std::size_t i = 0; i < p.size(); ++i) p.x[i] += u(rng), p.y[i] += u(rng), p.z[i] += u(rng);
    auto mean_error = [&] {  // below the free-surface zone
      s.compute_number_density();
      const double p0 = 1000.0;
      for (std::size_t i = 0; i < p.size(); ++i) p.p[i] = p0;
      std::vector<double> gx, gy, gz;
      s.pressure_gradient_pass(gx, gy, gz);
      double sum = 0;
      int c = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.z[i] > 0.2) continue;
        sum += std::sqrt(gx[i] * gx[i] + gy[i] * gy[i] + gz[i] * gz[i]) * 0.02 / (2.0 * p0);
        ++c;
      }
      for (std::size_t i = 0; i < p.size(); ++i) p.p[i] = 0.0;
      return sum / c;
    };
    start = mean_error();
    for (int k = 0; k < 300; ++k) s.step();
    error[f] = mean_error();
    for (std::size_t i = 0; i < p.size(); ++i)  // shifting moves no velocity
      ASSERT_EQ(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i], 0.0);
  }
  std::printf(
      "mean |zero-order error| l / 2 P0: start %.4f, after 300 steps: none %.4f, "
      "lind %.4f, consistency %.4f\n",
      start, error[0], error[1], error[2]);
  EXPECT_NEAR(error[0], start, 1e-9);
  EXPECT_LT(error[2], 0.5 * start);
  EXPECT_LT(error[2], 0.7 * error[1]);
}

TEST(SchemeKeys, MistypedChoicesAreNamed) {
  const struct {
    const char* set;
    const char* key;
  } cases[] = {{"fluid.scheme=enhancd", "fluid.scheme"},
               {"fluid.density_model=continuty", "fluid.density_model"},
               {"fluid.density_diffusion=fourtakass", "fluid.density_diffusion"},
               {"fluid.shifting=lindd", "fluid.shifting"},
               {"fluid.shifting_floor=-1", "fluid.shifting_floor"},
               {"fluid.wall_terms=normals", "fluid.wall_terms"},
               {"fluid.density_diffusion=fourtakas", "fluid.density_diffusion"},  // summation
               {"fluid.diffusion_delta=-0.1", "fluid.diffusion_delta"},
               {"fluid.shifting_max=2", "fluid.shifting_max"}};
  for (const auto& c : cases) {
    try {
      scene(tank_case(), {c.set});
      ADD_FAILURE() << c.set << " was accepted";
    } catch (const fsi::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.key), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
}

TEST(SchemeKeys, PresetsSetTheirOperatorsAndKeysWin) {
  {
    auto sc = scene(tank_case());
    EXPECT_EQ(scheme_name(sc.solver->params()), "seed");
  }
  {
    auto sc = scene(tank_case(), {"fluid.scheme=enhanced"});
    const auto& prm = sc.solver->params();
    EXPECT_EQ(scheme_name(prm), "enhanced");
    EXPECT_TRUE(prm.density_model == SolverParams::DensityModel::Continuity);
    EXPECT_TRUE(prm.density_diffusion == SolverParams::DensityDiffusion::Fourtakas);
    EXPECT_TRUE(prm.shifting == SolverParams::Shifting::Consistency);
    EXPECT_EQ(prm.shifting_floor, 0.025);
    EXPECT_TRUE(prm.gradient_correction && prm.wall_normal_terms);
  }
  {
    auto sc = scene(tank_case(), {"fluid.scheme=enhanced", "fluid.pressure_gradient=sum"});
    EXPECT_FALSE(sc.solver->params().gradient_correction);
    EXPECT_EQ(scheme_name(sc.solver->params()), "custom");
  }
}
