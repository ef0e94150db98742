// Plane (2D) scenes run by the fluid_mps executable (issue 17): the seed's hydrostatic tank in 2D
// with one and with three resolutions, the 2D dam break against the experiment, and the input a
// plane scene refuses. Real processes, the shipped case files (cases/hydrostatic_2d,
// cases/dam_break_2d) with reduced resolution where they would take minutes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "run_helpers.hpp"

namespace {

const std::string kSrc = FSI_SOURCE_DIR;
const std::string kBin = FSI_BINARY_DIR;

struct Tank {
  std::string json;
  double bottom, rms, floor_over_rho_g_h_w, tank_over_weight;
};

// Runs a hydrostatic_2d case and reads its figures: the bottom layer's pressure error, the floor's
// Eq. 41 force per metre of depth over rho g H W (every floor cell: those under the water, normal
// +z, and the corner cells under the side walls), the whole tank's over the water's weight.
Tank run_tank(const std::string& file, const std::string& sets, const std::string& tag) {
  const std::string out = kBin + "/fluid_test_plane_" + tag;
  const auto r = mps_test::run_fluid(
      kSrc + "/cases/hydrostatic_2d/" + file + " --out " + out + " " + sets, "plane_" + tag);
  EXPECT_EQ(r.rc, 0) << r.err;
  Tank t;
  t.json = mps_test::read_text(out + "/summary.json");
  const double rho_g = 1000.0 * 9.8, W = 1.0;  // the case files' water box is 1 m wide
  const double H = mps_test::json_number(t.json, "water_depth_m");
  t.bottom = mps_test::json_number(t.json, "bottom_pressure_rel_error");
  t.rms = mps_test::json_number(t.json, "pressure_rms_rel_error");
  const double floor_z = mps_test::json_array_item(t.json, "wall_faces_force_avg_N", "z+", 2) +
                         mps_test::json_array_item(t.json, "wall_faces_force_avg_N", "other", 2);
  t.floor_over_rho_g_h_w = -floor_z / (rho_g * H * W);
  t.tank_over_weight = -mps_test::json_array_item(t.json, "tank", "force_avg_N", 2) /
                       mps_test::json_number(t.json, "water_weight_N");
  std::printf(
      "%s: H %.3f m, bottom %+.2f %%, RMS %.2f %%, floor / (rho g H W) %.4f, tank / weight %.4f\n",
      tag.c_str(), H, 100 * t.bottom, 100 * t.rms, t.floor_over_rho_g_h_w, t.tank_over_weight);
  return t;
}

// Bounds of the hydrostatic tank, and why:
//  - bottom layer within 5 % of rho g H: the seed's explicit scheme settles its tanks a few %
//    off hydrostatic (the 3D tanks -1.7 ... -6.5 %, fluid_mps/README.md "Known limits" item 3),
//    and the bottom still swings by a few % after the damping ends at 1 s (the 2D tank at 20 mm:
//    +2.3 % at 1 s, -3.6 % at 1.8 s; the three-level one at coarsen 2: +4.6 % at 1.2 s, -0.9 % at
//    1.8 s; the figure is the 1.8-2 s mean). A wrong 2D normalisation is far outside it: n0 of the
//    cubic lattice (43.9 against 16.1) makes every particle a surface particle (P = 0, -100 %), 3D
//    volume ratios (l_j / l_i)^3 would double the weight of every coarser neighbour at the
//    multi-resolution interfaces (a pressure jump of c^2 rho dn / n0, 0.64 rho g H per 1 % of n at
//    c = 25 m/s).
//  - the floor carries rho g H per metre of depth and of width within 3 %: its share is the weight
//    less what the hydrostatic wall pressure hangs on the side walls, 0.244 rho g l per unit of
//    wall area each on the lattice (fluid_mps/README.md, "wall pressure"): 2 x 0.244 l / W = 2 %
//    at the 40 mm of these runs.
//  - the tank carries the water's weight within 1 %: Eq. 41 takes each wall term's reaction pair
//    by pair, so the tank force differs from the weight only by the mass times the centre of
//    mass's acceleration, which the settled tank (kinetic energy 1e-5 M g H) keeps far below 1 %.
constexpr double kBottom = 0.05, kFloor = 0.03, kWeight = 0.01;

}  // namespace

TEST(PlaneHydrostatic, SingleResolutionTankAt40mm) {
  // tank.toml at coarsen 4: 625 particles of 40 mm, 2 s (about 3 s of CPU), with the scheme it
  // ships with (enhanced) and with the seed's. The enhanced one must meet issue 16's targets for
  // the hydrostatic tanks, the bottom within 1 % and the RMS within 3 % of rho g H (printed:
  // -0.51 %, 0.95 %; the 20 and 10 mm runs in cases/hydrostatic_2d/README.md), and scatter at
  // most half the seed scheme's, the least that says the scheme changed it (printed: 9.5 x
  // less); the seed one the bounds above.
  const auto t = run_tank("tank.toml", "--set coarsen=4", "tank_c4");
  const auto s = run_tank("tank.toml", "--set coarsen=4 --set fluid.scheme=seed", "tank_c4_seed");
  EXPECT_NE(t.json.find("\"scheme\": \"enhanced\""), std::string::npos) << t.json;
  for (const Tank* k : {&t, &s}) {
    EXPECT_NE(k->json.find("\"dimension\": 2"), std::string::npos);
    EXPECT_NE(k->json.find("per_metre_of_depth"), std::string::npos);  // forces per metre of depth
    EXPECT_DOUBLE_EQ(mps_test::json_number(k->json, "water_weight_N"), 9800.0);  // rho g 1 m^2
    EXPECT_LT(std::fabs(k->bottom), kBottom);
    EXPECT_LT(std::fabs(k->floor_over_rho_g_h_w - 1.0), kFloor);
    EXPECT_LT(std::fabs(k->tank_over_weight - 1.0), kWeight);
    EXPECT_EQ(mps_test::json_array_item(k->json, "tank", "force_avg_N", 1), 0.0);  // in the plane
  }
  EXPECT_LT(std::fabs(t.bottom), 0.01);
  EXPECT_LT(t.rms, 0.03);
  EXPECT_LT(2.0 * t.rms, s.rms);
}

TEST(PlaneHydrostatic, ThreeLevelTankAt20_30_40mm) {
  // tank_multi.toml at coarsen 2: 20 / 30 / 40 mm (835 particles), the 1.5:1 and 2:1 interfaces
  // of the 2D virtual split, 2 s (about 12 s of CPU).
  const auto t = run_tank("tank_multi.toml", "--set coarsen=2", "tank_multi_c2");
  EXPECT_NE(t.json.find("\"spacings_m\": [0.02, 0.03, 0.04]"), std::string::npos) << t.json;
  EXPECT_LT(std::fabs(t.bottom), kBottom);
  EXPECT_LT(std::fabs(t.floor_over_rho_g_h_w - 1.0), kFloor);
  EXPECT_LT(std::fabs(t.tank_over_weight - 1.0), kWeight);
}

TEST(PlaneDamBreak, FrontFollowsTheMethodsPublishedCurve) {
  // cases/dam_break_2d at full resolution (800 particles of 7.3 mm, 0.3 s, about 5 s of CPU).
  // The 2D front does not converge to Koshizuka & Oka's experiment (RMSE 0.200 / 0.262 / 0.291 L
  // at 7.3 / 3.65 / 1.825 mm, cases/dam_break_2d/README.md; it runs ahead, as inviscid models do)
  // but to their MPS (0.163 / 0.090 / 0.049 L): the experiment's figure is printed, the check is
  // against the method's curve, with a bound of its own reason (below).
  const std::string out = kBin + "/fluid_test_plane_dam_break";
  const auto r = mps_test::run_fluid(kSrc + "/cases/dam_break_2d/dam_break.toml --out " + out,
                                     "plane_dam_break");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string json = mps_test::read_text(out + "/summary.json");
  const auto at = json.find("\"experiment\"");
  ASSERT_NE(at, std::string::npos) << json;
  const double rmse = mps_test::json_number(json.substr(at), "front_rmse_over_L");
  std::printf("2D dam break: front RMSE against the experiment %.4f L\n", rmse);
  // Against the same method's published curve: at 7.3 mm (L/dx = 20) the front must be within
  // 0.2 L RMS of Koshizuka & Oka's MPS, well inside the 0.34 L RMS (0.64 L at most) by which
  // their MPS and their experiment differ over the MPS curve's points (reference/dam_break/): a
  // front nearer the experiment than that but far from the method's own curve would be a
  // different method, one far from both a wrong front. Measured 0.163 L.
  const auto am = json.find("\"mps_koshizuka_oka\"");
  ASSERT_NE(am, std::string::npos) << json;
  const double rmse_mps = mps_test::json_number(json.substr(am), "front_rmse_over_L");
  std::printf("2D dam break: front RMSE against Koshizuka & Oka's MPS %.4f L\n", rmse_mps);
  EXPECT_LT(rmse_mps, 0.2);
  // The same columns as the 3D scene's.
  const std::string ts = mps_test::read_text(out + "/timeseries.csv");
  EXPECT_EQ(ts.rfind("t,dt,step,kinetic_energy,front_x,t_scaled,front_scaled,force_tank_x", 0), 0u);
}

TEST(PlaneDamBreak, EnhancedSchemeRestartsBitForBit) {
  // The enhanced scheme in 2D through a checkpoint: 0.02 s, then --restart to 0.04 s, against the
  // uninterrupted 0.04 s (the lists' build positions and the continuity density are in the
  // checkpoint; docs/running.md). About 2 s of CPU.
  const std::string c = kSrc + "/cases/dam_break_2d/dam_break.toml";
  const std::string keys = " --set output.checkpoint_interval=0.01 --set fluid.scheme=enhanced";
  const std::string full = kBin + "/fluid_test_plane_ckpt_full",
                    part = kBin + "/fluid_test_plane_ckpt_part";
  // Fresh folders: a restart takes the newest checkpoint of its folder, and an earlier run of this
  // test leaves later ones behind.
  std::filesystem::remove_all(full);
  std::filesystem::remove_all(part);
  ASSERT_EQ(mps_test::run_fluid(c + " --out " + full + keys + " --set end_time=0.04", "ck_full").rc,
            0);
  ASSERT_EQ(mps_test::run_fluid(c + " --out " + part + keys + " --set end_time=0.02", "ck_part").rc,
            0);
  const auto r = mps_test::run_fluid(
      c + " --out " + part + " --restart " + part + keys + " --set end_time=0.04", "ck_restart");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string a = mps_test::read_text(full + "/timeseries.csv"),
                    b = mps_test::read_text(part + "/timeseries.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
}

TEST(PlaneInput, ThreeDCaseFileRunsAsItsSection) {
  // --set dimension=2 on the 3D dam break: box corners' y ignored, the 20 x 40 column in x-z.
  const std::string out = kBin + "/fluid_test_plane_section";
  const auto r = mps_test::run_fluid(kSrc + "/cases/dam_break/dam_break.toml --out " + out +
                                         " --set dimension=2 --set end_time=0.005",
                                     "plane_section");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string json = mps_test::read_text(out + "/summary.json");
  EXPECT_EQ(mps_test::json_number(json, "n_particles"), 800.0);
  EXPECT_NEAR(mps_test::json_number(json, "water_weight_N"), 1000 * 9.8 * 0.146 * 0.292, 1e-6);
}

TEST(PlaneInput, RefusesWhatAPlaneSceneCannotHoldInOneLine) {
  struct Case {
    std::string args, expect;
  };
  const std::string db2 = kSrc + "/cases/dam_break_2d/dam_break.toml";
  const Case cases[] = {
      {db2 + " --set dimension=4", "dimension = 4"},
      {db2 + " --set 'gravity=[0, 1, -9.8]'", "y component must be 0 in dimension = 2"},
      {db2 + " --set 'fluid.region[0].velocity=[0, 0.5, 0]'", "fluid.region[0].velocity"},
      {db2 + " --set 'fluid.region[0].max=[0.1, 0.2, 0.3, 0.4]'", "expected 2 numbers [x, z]"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const auto r = mps_test::run_fluid(c.args + " --out " + kBin + "/fluid_test_plane_refused",
                                       "plane_refused_" + std::to_string(k++));
    EXPECT_EQ(r.rc, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  }
}
