// Reduced hydrostatic tanks (0.3 m of water; seed section 5.1 scaled down), single, 2- and
// 3-level, and a block held still under water (Archimedes). Each runs the executable for 1 s of
// simulated time and reads summary.json.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "run_helpers.hpp"

namespace {
const char* kTank = R"(end_time = 1.0
[fluid]
sound_speed = 15.0
artificial_viscosity = 0.1
gravity_ramp_time = 0.3
%REGIONS%
[[fluid.wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0, 0.0]
max = [0.3, %Y%, 0.4]
condition = "no_slip"
cell_size = %CELL%
%EXTRA%
[output]
analysis = "hydrostatic"
frame_interval = 0.5
average_last = 0.2
)";

std::string region(const char* lo, const char* hi, double spacing, bool carve = false) {
  return std::string("[[fluid.region]]\nmin = ") + lo + "\nmax = " + hi +
         "\nspacing = " + std::to_string(spacing) + (carve ? "\ncarve_walls = true\n" : "\n");
}

std::string tank(const std::string& regions, double cell, const std::string& extra = "",
                 const char* thickness = "0.09") {
  std::string t = kTank;
  t.replace(t.find("%Y%"), 3, thickness);
  t.replace(t.find("%REGIONS%"), 9, regions);
  t.replace(t.find("%CELL%"), 6, std::to_string(cell));
  t.replace(t.find("%EXTRA%"), 7, extra);
  return t;
}

struct Figures {
  int rc;
  std::string summary;
  double bottom, ke_final, ke_max;
};

Figures run_tank(const std::string& tag, const std::string& text) {
  const std::string dir = std::string(FSI_BINARY_DIR) + "/fluid_test_hydro_" + tag;
  const std::string path = dir + ".toml";
  mps_test::write_text(path, text);
  const auto r = mps_test::run_fluid(path + " --out " + dir, "hydro_" + tag);
  Figures f{r.rc, mps_test::read_text(dir + "/summary.json"), 0, 0, 0};
  f.bottom = mps_test::json_number(f.summary, "bottom_pressure_rel_error");
  f.ke_final = mps_test::json_number(f.summary, "kinetic_energy_final_over_MgH");
  f.ke_max = mps_test::json_number(f.summary, "kinetic_energy_max_over_MgH");
  std::printf("%s: bottom pressure %+.4f, KE final/max %.3g / %.3g (x MgH)\n", tag.c_str(),
              f.bottom, f.ke_final, f.ke_max);
  return f;
}

void expect_settled(const Figures& f, double bottom_tolerance = 0.03) {
  ASSERT_EQ(f.rc, 0) << f.summary;  // no particle left the tank, no NaN
  EXPECT_NE(f.summary.find("\"status\": \"ok\""), std::string::npos);
  EXPECT_LT(std::fabs(f.bottom), bottom_tolerance);
  EXPECT_LT(f.ke_final, 0.5 * f.ke_max);  // the kinetic energy decays
  // The tank carries the water's weight (Eq. 41 summed over the tank's cells).
  const double w = mps_test::json_number(f.summary, "water_weight_N");
  const double fz = mps_test::json_array_item(f.summary, "tank", "force_avg_N", 2);
  EXPECT_NEAR(-fz / w, 1.0, 0.02) << "tank force " << fz << " N, weight " << w << " N";
}
}  // namespace

TEST(HydrostaticTank, SingleResolution) {
  // 20 mm in a 0.1 m thick tank: 5 layers across, as the seed's 20 mm level.
  expect_settled(run_tank(
      "single", tank(region("[0.0, 0.0, 0.0]", "[0.3, 0.1, 0.3]", 0.02), 0.02, "", "0.1")));
}

TEST(HydrostaticTank, TwoLevels) {
  // Fine (15 mm) in the upper centre, coarse (30 mm) elsewhere: ratio 2:1, cells of 30 mm.
  expect_settled(run_tank("two", tank(region("[0.09, 0.0, 0.18]", "[0.21, 0.09, 0.3]", 0.015) +
                                          region("[0.0, 0.0, 0.0]", "[0.3, 0.09, 0.3]", 0.03),
                                      0.03)));
}

TEST(HydrostaticTank, ThreeLevels) {
  // The seed's 10 / 15 / 20 mm (ratios 1.5:1 and 2:1) in a 0.12 m thick tank that every lattice
  // tiles exactly (nested regions aligned to 30 and 60 mm, no gaps), cells of 20 mm. The
  // lattices meet out of equilibrium (n off n0 by ~1 %, i.e. ~0.8 rho g H at c = 15), which
  // rings the column's quarter-wave mode (omega = pi c / 2H = 79 /s): settling damps it,
  // zeta_0 = 100 /s until 0.5 s. Measured: bottom pressure -1.53 % over 0.8-1 s; without
  // settling -5.3 % (the bottom layer swinging +-10 % at 0.8-1 s); in the earlier 60 mm tank
  // (3 coarse layers across) -3.25 % without and -3.9 % with it (a 20 mm single-resolution
  // tank 60 mm thick: -3.4 %, 0.1 m thick: -0.54 %).
  const auto f =
      run_tank("three", tank("settle_time = 0.5\nsettle_damping = 100.0\n" +
                                 region("[0.12, 0.0, 0.24]", "[0.18, 0.12, 0.3]", 0.01) +
                                 region("[0.06, 0.0, 0.18]", "[0.24, 0.12, 0.3]", 0.015) +
                                 region("[0.0, 0.0, 0.0]", "[0.3, 0.12, 0.3]", 0.02),
                             0.02, "", "0.12"));
  expect_settled(f);
  // scripts/hydrostatic_report.py reads the run back: the same bottom figure, a PNG.
  const std::string dir = std::string(FSI_BINARY_DIR) + "/fluid_test_hydro_three";
  const std::string png = dir + "/report.png", log = dir + "/report.log";
  std::remove(png.c_str());
  const std::string cmd = "/usr/bin/python3 " + std::string(FSI_SOURCE_DIR) +
                          "/scripts/hydrostatic_report.py " + dir + " --png " + png + " > " + log +
                          " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << mps_test::read_text(log);
  char expected[64];
  std::snprintf(expected, sizeof expected, "bottom pressure %+.2f %%", 100 * f.bottom);
  EXPECT_NE(mps_test::read_text(log).find(expected), std::string::npos) << expected << " not in\n"
                                                                        << mps_test::read_text(log);
  EXPECT_GT(mps_test::read_text(png).size(), 10000u);  // a drawn figure, not an empty file
}

TEST(HydrostaticTank, BlockHeldStillFeelsTheBuoyancy) {
  // A block 8 x 6 x 6 spacings (15 mm) held under water, two layers clear of the tank's side
  // walls (tank 0.15 m thick), with the corrected gradient (fluid.pressure_gradient =
  // "corrected"). Measured over 0.25 s windows (fluid_mps/README.md, "Held block"): +0.8 %,
  // +0.3 %, 0.0 % from 1.25 to 2 s, then between -0.1 % and -2.0 % up to 5 s. With Eq. 6's sum
  // form the same block feels -2.9 to -4.3 % over 1.25-3 s and drifts on; a block across the
  // tank's thickness has a lattice error of its own (-8.1 % at 15 mm, WallForce.* in
  // test_fluid_wall_density). Figures: the mean over 1.5-2 s.
  const std::string block = R"([[fluid.wall]]
name = "block"
shape = "box"
min = [0.09, 0.03, 0.09]
max = [0.21, 0.12, 0.18]
)";
  std::string text = tank("pressure_gradient = \"corrected\"\n" +
                              region("[0.0, 0.0, 0.0]", "[0.3, 0.15, 0.3]", 0.015, true),
                          0.015, block, "0.15");
  text.replace(text.find("end_time = 1.0"), 14, "end_time = 2.0");
  text.replace(text.find("average_last = 0.2"), 18, "average_last = 0.25");
  const auto f = run_tank("block", text);
  ASSERT_EQ(f.rc, 0) << f.summary;
  const double b = mps_test::json_array_item(f.summary, "block", "force_avg_N", 2);
  const double rgv =
      mps_test::json_number(f.summary.substr(f.summary.find("\"block\"")), "rho_g_volume_N");
  std::printf("block: buoyancy %.4f N, rho g V %.4f N (%+.2f %%)\n", b, rgv, 100 * (b / rgv - 1));
  // Which faces carry it (summary wall_faces_force_avg_N: z of each cell normal class).
  const std::string faces = f.summary.substr(f.summary.find("\"wall_faces_force_avg_N\""));
  for (const char* c : {"z-", "z+", "x-", "x+", "y-", "y+"})
    std::printf("  block cells %s: Fz %.4f N\n", c,
                mps_test::json_array_item(faces, "block", c, 2));
  EXPECT_NEAR(b / rgv, 1.0, 0.02);  // the issue's 2 %
  // The tank and the block together carry the water's weight (Eq. 41 reactions).
  const double w = mps_test::json_number(f.summary, "water_weight_N");
  const double fz = mps_test::json_array_item(f.summary, "tank", "force_avg_N", 2);
  EXPECT_NEAR((-fz - b) / w, 1.0, 0.02) << "tank " << fz << " N, block " << b << " N, water " << w;
}
