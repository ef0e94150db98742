// Coupled plane (dimension = 2) scenes with real processes through `fsi run` (issue 17): the 2D
// fluid_mps meets the structure's interface quadrilaterals (PROTOCOL.md v3) as unit-depth
// hexahedra (plane_body.hpp), and sends their Eq. 41 forces per metre of depth, 1/4 of a cell's
// to each corner.
//   - the floating block of cases/floating_block as its x-z section (structure_rigid 2D), at 20 mm:
//     it floats at its Archimedes draft;
//   - the 2D dam break with the elastic plate (cases/dam_break_elastic_2d/multi.toml, structure_fem
//     in plane strain) at L/dx = 18, through the first impact: no NaN, nothing through the plate,
//     the force the fluid sent is the force the plate applied, in the plane, and it bends the
//     plate downstream.
#include <gtest/gtest.h>

#include <cmath>

#include "scene_support.hpp"

using namespace fsi::scene_test;

TEST(CoupledPlane, FloatingBlockSectionFloatsAtItsArchimedesDraft) {
  const std::string dir = scene_dir("floating_block_2d");
  // The 3D case's damper (20 N s/m on 1.6 kg) is about 0.6 of critical without added mass; per
  // metre of depth the block is 16 kg/m on rho g w = 1960 N/m^2, so 200 N s/m per metre keeps
  // that ratio (2 sqrt(k m) = 354) and settles it within the run.
  Process p =
      fsi_run(source("cases/floating_block/floating_block.toml"), dir,
              {"dimension=2", "coarsen=2", "end_time=1.5", "structure.damping=[0, 0, 200]"});
  ASSERT_EQ(wait(p, 120), 0) << slurp(p.log);
  const std::string fs = slurp(dir + "/fluid/summary.json");
  const std::string ss = slurp(dir + "/structure/summary.json");
  EXPECT_EQ(json_number(fs, "dimension"), 2);
  EXPECT_EQ(json_number(ss, "dimension"), 2);
  EXPECT_TRUE(contains(fs, "\"per_metre_of_depth\"")) << fs;  // one key in both programs
  EXPECT_TRUE(contains(ss, "\"per_metre_of_depth\"")) << ss;
  EXPECT_NEAR(json_number(ss, "mass_kg"), 500 * 0.2 * 0.16, 1e-9);  // kg per metre of depth
  // 10 x 8 squares of 20 mm, every one an interface quadrilateral (shell_depth = 0).
  EXPECT_EQ(json_number(ss, "interface_cells"), 80);
  const double draft = json_number(fs, "draft_m"), expected = json_number(fs, "draft_expected_m");
  const double head = json_number(fs, "draft_from_pressure_m");
  std::printf(
      "2D draft %.5f m (free surface of the particles), %.5f m (hydrostatic head), "
      "expected %.5f m: %+.2f %% / %+.2f %%\n",
      draft, head, expected, 100 * (draft / expected - 1), 100 * (head / expected - 1));
  EXPECT_NEAR(expected, 0.08, 1e-12);  // 500 / 1000 x 0.16 m
  // The particles' free surface is the top particle of each column plus l/2: it is known to
  // half a spacing (10 mm at 20 mm particles, 12.5 % of the 80 mm draft). The hydrostatic head
  // (the far pressure's level) is not tied to the lattice: within 5 %, the 3D test's allowance
  // for the particles' surface (test_floating_block.cc).
  EXPECT_NEAR(draft / expected, 1.0, 0.125);
  EXPECT_NEAR(head / expected, 1.0, 0.05);
  // The fluid force on the body lies in the plane, and over the last 30 % it carries the
  // block's weight per metre (m g = 156.8 N/m) within 5 %: Eq. 41 integrates the wall pressure
  // over cells of the particles' size, and what is left of the motion (millimetres, the
  // pressure noise of explicit MPS) adds a damper force of about 1 N/m.
  const auto st = csv(dir + "/structure/timeseries.csv");  // t x y z vx vy vz Fx Fy Fz ...
  ASSERT_GT(st.size(), 100u);
  double fz = 0, T = 0;
  for (std::size_t n = 1; n < st.size(); ++n) {
    EXPECT_EQ(st[n][8], 0.0) << "row " << n;  // Fy
    ASSERT_TRUE(std::isfinite(st[n][9])) << "row " << n;
    if (st[n - 1][0] < 1.05) continue;
    const double dt = st[n][0] - st[n - 1][0];
    fz += st[n - 1][9] * dt, T += dt;
  }
  ASSERT_GT(T, 0.4);
  std::printf("mean Fz over the last 30 %%: %.2f N/m (m g = %.2f N/m)\n", fz / T, 16 * 9.8);
  EXPECT_NEAR(fz / T / (16 * 9.8), 1.0, 0.05);
  EXPECT_EQ(json_number(fs, "exchanges"), json_number(ss, "exchanges"));
}

TEST(CoupledPlane, PlateDamBreakSendsTheForceThePlateApplies) {
  const std::string dir = scene_dir("dam_break_elastic_2d");
  Process p =
      fsi_run(source("cases/dam_break_elastic_2d/multi.toml"), dir, {"coarsen=2", "end_time=0.25"});
  ASSERT_EQ(wait(p, 170), 0) << slurp(p.log);
  const std::string fs = slurp(dir + "/fluid/summary.json");
  EXPECT_TRUE(contains(fs, "\"status\": \"ok\"")) << fs;
  EXPECT_TRUE(contains(fs, "\"per_metre_of_depth\"")) << fs;
  const std::string fts = dir + "/fluid/timeseries.csv";
  const int ke = column(fts, "kinetic_energy"),
            through = column(fts, "particles_through_structure");
  ASSERT_GE(ke, 0);
  ASSERT_GE(through, 0);
  const auto f = csv(fts);
  ASSERT_GT(f.size(), 100u);
  for (const auto& r : f) {
    for (double v : r) ASSERT_TRUE(std::isfinite(v));
    EXPECT_EQ(r[through], 0.0) << "t = " << r[0];
  }
  // Per exchange, what the fluid sent (its nodes' forces summed) is what the plate applied, and
  // it lies in the plane (f_y = 0 on every node, so the sum is exactly 0).
  const auto sent = csv(dir + "/fluid/forces_sent.csv");  // step,t,dt,fluid_steps,Fx,Fy,Fz
  const auto applied = csv(dir + "/structure/coupling_forces.csv");  // ...,substeps,Fx,Fy,Fz
  ASSERT_GT(sent.size(), 100u);
  ASSERT_EQ(sent.size(), applied.size());
  double fx_max = 0;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(sent[i][1], applied[i][1]);  // T^n, bit for bit
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(sent[i][4 + d], applied[i][5 + d], 1e-12 * (1 + std::abs(sent[i][4 + d])));
    EXPECT_EQ(sent[i][5], 0.0);
    fx_max = std::max(fx_max, sent[i][4]);
  }
  // The surge reaches the plate (x = 2L, 0.29 m from the column's foot) at about 0.15 s and
  // pushes it downstream: a force of the order of rho g h^2 / 2 = 31 N/m (h = 0.08 m) at least
  // a tenth of it, and the tip moves +x.
  std::printf("largest Fx sent %.2f N/m\n", fx_max);
  EXPECT_GT(fx_max, 3.0);
  const std::string sts = dir + "/structure/timeseries.csv";
  const int tip = column(sts, "tip_ux");
  ASSERT_GE(tip, 0);
  double tip_max = -1, tip_min = 1;
  for (const auto& r : csv(sts))
    tip_max = std::max(tip_max, r[tip]), tip_min = std::min(tip_min, r[tip]);
  std::printf("tip_ux in [%.5f, %.5f] m\n", tip_min, tip_max);
  EXPECT_GT(tip_max, 1e-3);
  EXPECT_LT(tip_max, 0.1);  // a plate 0.08 m high
  EXPECT_GT(tip_min, -0.01);
}

// The 2D adaptive plate (cases/dam_break_elastic_2d/adaptive.toml, issue 22) at its own
// resolution (L/dx = 36 in the zone) through the churning after the impact, to t = 0.7 s: with
// the difference form at the level interface (the 2D enhanced default) this run blew up at
// 0.56-0.57 s (a plate cell inverted by the fluid's forces); the case sets the symmetric form.
// Checks that it runs through, no particle through the plate, the zone splits and merges, the
// water's volume is kept (the particles per level against the initial 18 x 36 lattice), and the
// first peak lies in the band as the 3D adaptive test asks.
TEST(CoupledPlane, AdaptivePlateRunsThroughTheChurnAtTheSeedSpacings) {
  const std::string dir = scene_dir("dam_break_elastic_2d_adaptive");
  Process p = fsi_run(source("cases/dam_break_elastic_2d/adaptive.toml"), dir, {"end_time=0.7"});
  ASSERT_EQ(wait(p, 280), 0) << slurp(p.log);  // the whole binary took 68 s at load 6-9
  const std::string fs = slurp(dir + "/fluid/summary.json");
  EXPECT_TRUE(contains(fs, "\"status\": \"ok\"")) << fs;
  EXPECT_TRUE(contains(fs, "\"particles_through\": 0")) << fs;
  EXPECT_GT(json_number(fs, "refinement_splits"), 100) << fs;
  EXPECT_GT(json_number(fs, "refinement_merges"), 10) << fs;
  const double lf = json_number(fs, "spacings_m", 0), lc = json_number(fs, "spacings_m", 1);
  ASSERT_NEAR(lc, 2 * lf, 1e-12);
  const double nf = json_number(fs, "particles_per_level", 0),
               nc = json_number(fs, "particles_per_level", 1);
  EXPECT_NEAR(nf * lf * lf + nc * lc * lc, 18 * 36 * lc * lc, 1e-12);
  const std::string sts = dir + "/structure/timeseries.csv";
  const int tip = column(sts, "tip_ux");
  ASSERT_GE(tip, 0);
  const auto s = csv(sts);
  ASSERT_GT(s.size(), 600u);
  EXPECT_NEAR(s.back()[0], 0.7, 1e-6);
  const ColumnPeak pk = column_peak(s, tip);
  ASSERT_TRUE(std::isnan(pk.first_non_finite_t)) << "t = " << pk.first_non_finite_t;
  const double peak = pk.value, t_peak = pk.t;
  std::printf("2D adaptive plate: tip_dx peak %.4f m at %.3f s; %g fine + %g coarse at 0.7 s\n",
              peak, t_peak, nf, nc);
  EXPECT_GT(peak, 0.75 * 0.041);
  EXPECT_LT(peak, 1.25 * 0.049);
  EXPECT_GT(t_peak, 0.75 * 0.23);
  EXPECT_LT(t_peak, 0.3);
}
