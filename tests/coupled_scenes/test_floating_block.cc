// cases/floating_block: a block of density 500 kg/m^3, free in heave, floats at its Archimedes
// draft (half its height). fluid_mps + structure_rigid through `fsi run`, 20 mm particles.
#include <gtest/gtest.h>

#include "scene_support.hpp"

using namespace fsi::scene_test;

TEST(FloatingBlock, FloatsAtItsArchimedesDraft) {
  const std::string dir = scene_dir("floating_block");
  Process p = fsi_run(source("cases/floating_block/floating_block.toml"), dir, {"coarsen=2"});
  ASSERT_EQ(wait(p, 280), 0) << slurp(p.log);
  const std::string fs = slurp(dir + "/fluid/summary.json");
  const std::string ss = slurp(dir + "/structure/summary.json");
  const double draft = json_number(fs, "draft_m"), expected = json_number(fs, "draft_expected_m");
  std::printf("draft %.5f m, expected %.5f m (%+.2f %%), surface at %.5f m\n", draft, expected,
              100 * (draft / expected - 1), json_number(fs, "surface_z_m"));
  EXPECT_NEAR(expected, 0.08, 1e-12);  // 500 / 1000 x 0.16 m
  EXPECT_NEAR(draft / expected, 1.0, 0.05);
  EXPECT_NEAR(json_number(fs, "draft_rel_error"), draft / expected - 1, 1e-6);
  // The still-water level (0.24 m laid out, the lattice compressed under its weight) stays put.
  EXPECT_NEAR(json_number(fs, "surface_z_m"), 0.24, 0.005);
  // The block came to rest (free in z only) and did not drift sideways.
  EXPECT_LT(std::abs(json_number(ss, "final_velocity", 2)), 0.05);
  EXPECT_EQ(json_number(ss, "displacement", 0), 0.0);
  EXPECT_EQ(json_number(ss, "mass_kg"), 500 * 0.2 * 0.1 * 0.16);
  // Both sides ran every exchange to end_time.
  EXPECT_EQ(json_number(ss, "end_time_reached"), 3.0);
  EXPECT_EQ(json_number(fs, "t_end"), 3.0);
  EXPECT_EQ(json_number(fs, "exchanges"), json_number(ss, "exchanges"));
}
