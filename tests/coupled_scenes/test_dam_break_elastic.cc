// cases/dam_break_elastic (seed section 5.3): the water column hits the elastic plate.
// fluid_mps + structure_fem through `fsi run` on the 3D two-level model coarsened by 2
// (multi.toml, coarsen = 2: 8.11 / 16.2 mm particles, 6,561 of them, the seed's 3 x 37 x 20 Q1
// plate), to t = 0.3 s, past the first impact and the peak of the plate's deflection. Checks
// that the run survives the impact (no NaN, no particle through the 12 mm plate though it is
// thinner than 1.5 particle spacings: the wall collision model's job, none leaving the tank),
// that the plate bends the right way by its measured amount (a regression guard: the peak
// 0.0507 m lies 3.5 % above the published band 0.041-0.049 m at 0.23-0.255 s,
// reference/SOURCES.md), that the per-exchange forces sent are the forces applied, and that the
// fluid force pushes the plate downstream.
#include <gtest/gtest.h>

#include <cmath>

#include "mps/hex_body.hpp"
#include "mps/particles.hpp"
#include "mps/probes.hpp"
#include "scene_support.hpp"

using namespace fsi::scene_test;

TEST(DamBreakElastic, SurvivesTheImpactRegressionGuardOnTheTipPeak) {
  const std::string dir = scene_dir("dam_break_elastic");
  Process p =
      fsi_run(source("cases/dam_break_elastic/multi.toml"), dir, {"coarsen=2", "end_time=0.3"});
  ASSERT_EQ(wait(p, 1700), 0) << slurp(p.log);

  // The fluid: finished, and no particle through the plate (PenetrationProbe, every step: a
  // particle that enters by one face and leaves by the opposite one), and hardly any inside it
  // (measured: none ever, with the wall collision model; without it water crossed the plate at
  // 0.196 s).
  const std::string fsum = slurp(dir + "/fluid/summary.json");
  EXPECT_TRUE(contains(fsum, "\"status\": \"ok\"")) << fsum;
  const std::string fts = dir + "/fluid/timeseries.csv";
  const int inside = column(fts, "particles_inside_structure");
  const int through = column(fts, "particles_through_structure");
  const int ke = column(fts, "kinetic_energy");
  const int fx = column(fts, "force_structure_x");
  ASSERT_GE(inside, 0);
  ASSERT_GE(through, 0);
  ASSERT_GE(ke, 0);
  ASSERT_GE(fx, 0);
  const auto f = csv(fts);
  ASSERT_GT(f.size(), 250u);
  double max_inside = 0, fx_max = 0;
  for (const auto& r : f) {
    ASSERT_TRUE(std::isfinite(r[ke])) << "t = " << r[0];
    max_inside = std::max(max_inside, r[inside]);
    fx_max = std::max(fx_max, r[fx]);
  }
  EXPECT_EQ(f.back()[through], 0.0) << "particles went through the plate";
  EXPECT_TRUE(contains(fsum, "\"particles_through\": 0")) << fsum;
  EXPECT_LE(max_inside, 3.0) << "particles inside the plate";
  // The surge pushes the plate downstream (+x): about 40 N on the plate at impact.
  EXPECT_GT(fx_max, 10.0);

  // The structure: the tip's x-displacement (watch point "tip" at the top-left edge).
  const std::string sts = dir + "/structure/timeseries.csv";
  const int ux = column(sts, "tip_ux");
  ASSERT_GE(ux, 0);
  const auto s = csv(sts);
  ASSERT_GT(s.size(), 250u);
  EXPECT_NEAR(s.back()[0], 0.3, 1e-9);
  const ColumnPeak pk = column_peak(s, ux);
  ASSERT_TRUE(std::isnan(pk.first_non_finite_t)) << "t = " << pk.first_non_finite_t;
  const double peak = pk.value, t_peak = pk.t;
  // Before the water arrives (about 0.14 s at x = 2L) the plate stands still.
  for (const auto& r : s) {
    if (r[0] < 0.12) {
      ASSERT_LT(std::abs(r[ux]), 1e-4) << "t = " << r[0];
    }
  }
  std::printf(
      "dam_break_elastic 3D coarsen 2: tip_dx peak %.4f m at %.3f s (published 0.041-0.049 m "
      "at 0.23-0.255 s)\n",
      peak, t_peak);
  // A regression guard, not an accuracy test: the peak is outside the published band (the
  // earlier bounds, 0.031-0.061 m, were 25 % either side of it). Measured (main, issue 33):
  // 0.05072 m at 0.2291 s; the recorded run at b7e01a8
  // (cases/dam_break_elastic/results/multi_coarsen2.summary.json) gives 0.0507 m at 0.229 s: on
  // one thread the run is deterministic, and the noise is another compiler's or CPU's round-off,
  // which the flow amplifies after the impact. The margins, 0.0015 m (3 %) and 5 ms (five rows
  // of the structure's 1 ms output), are for that; a model change that moves the peak more is a
  // change of the result, to be re-recorded.
  EXPECT_NEAR(peak, 0.0507, 0.0015);
  EXPECT_NEAR(t_peak, 0.229, 0.005);

  // Conservation, per exchange: the total force the fluid sent is the total the plate applied.
  const auto sent = csv(dir + "/fluid/forces_sent.csv");         // step t dt fluid_steps Fx Fy Fz
  const auto got = csv(dir + "/structure/coupling_forces.csv");  // step t dt fs substeps Fx Fy Fz
  ASSERT_EQ(sent.size(), got.size());
  for (std::size_t n = 0; n < sent.size(); n += 97)
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(got[n][5 + d], sent[n][4 + d], 1e-9 * (1 + std::abs(sent[n][4 + d])));
}

// The adaptive model (cases/dam_break_elastic/adaptive.toml, issue 22) coarsened by 2: the whole
// column at 16.2 mm, split into 8.11 mm particles within L/2 of the plate's cells wherever the
// plate is, to t = 0.26 s, past the first peak. Checks that the zone follows the coupled
// structure (splits as the surge comes, merges of what ran on beyond the band), that the water's
// volume and mass survive every split and merge to round-off (the fluid summary's particles per
// level against the initial lattice), that no particle goes through the plate, and that the
// plate's tip peak holds its measured value (a regression guard, as the fixed model's above).
TEST(DamBreakElastic, AdaptiveZoneFollowsThePlateAndKeepsTheWater) {
  const std::string dir = scene_dir("dam_break_elastic_adaptive");
  Process p =
      fsi_run(source("cases/dam_break_elastic/adaptive.toml"), dir, {"coarsen=2", "end_time=0.26"});
  ASSERT_EQ(wait(p, 1700), 0) << slurp(p.log);
  const std::string fsum = slurp(dir + "/fluid/summary.json");
  EXPECT_TRUE(contains(fsum, "\"status\": \"ok\"")) << fsum;
  EXPECT_TRUE(contains(fsum, "\"particles_through\": 0")) << fsum;
  EXPECT_GT(json_number(fsum, "refinement_splits"), 100) << fsum;
  EXPECT_GT(json_number(fsum, "refinement_merges"), 0) << fsum;
  // Volume: 9 x 9 x 18 particles of 16.222 mm at the start; a split makes 8 of an eighth the
  // volume, a merge the reverse, so fine l_f^3 + coarse l_c^3 is the initial volume exactly.
  const double lf = json_number(fsum, "spacings_m", 0), lc = json_number(fsum, "spacings_m", 1);
  ASSERT_NEAR(lc, 2 * lf, 1e-12);
  const double nf = json_number(fsum, "particles_per_level", 0),
               nc = json_number(fsum, "particles_per_level", 1);
  EXPECT_GT(nf, 1000) << "the water at the plate is fine";
  EXPECT_NEAR(nf * lf * lf * lf + nc * lc * lc * lc, 1458 * lc * lc * lc, 1e-12);
  EXPECT_NEAR(nf + nc, json_number(fsum, "n_particles"), 0.5);
  const double weight = 1458 * lc * lc * lc * 1000 * 9.8;  // printed to 10 digits: 1e-8 relative
  EXPECT_NEAR(json_number(fsum, "water_weight_N"), weight, 1e-8 * weight);

  const auto s = csv(dir + "/structure/timeseries.csv");
  const int ux = column(dir + "/structure/timeseries.csv", "tip_ux");
  ASSERT_GE(ux, 0);
  ASSERT_GT(s.size(), 200u);
  const ColumnPeak pk = column_peak(s, ux);
  ASSERT_TRUE(std::isnan(pk.first_non_finite_t)) << "t = " << pk.first_non_finite_t;
  const double peak = pk.value, t_peak = pk.t;
  std::printf(
      "dam_break_elastic adaptive, coarsen 2: tip_dx peak %.4f m at %.3f s, %g fine + %g "
      "coarse particles at 0.26 s\n",
      peak, t_peak, nf, nc);
  // Guarded at its measured value as the fixed model's above (the band's 25 % either side was
  // 0.031-0.061 m): measured (main, issue 33) 0.04979 m at 0.2230 s, one thread, deterministic;
  // the same margins as above.
  EXPECT_NEAR(peak, 0.0498, 0.0015);
  EXPECT_NEAR(t_peak, 0.223, 0.005);
}

// The probe behind the check above, on its own: a plate of 3 x 1 x 2 hexahedra (12 mm thick in
// x), one particle that goes through it in x, one that dips into its face and comes back out,
// one that cuts its top-left corner (in by the left face, out by the top: grazing, not
// through), one that passes beside it. Sampled every "step" as the coupled run does.
TEST(PenetrationProbe, TellsAParticleGoingThroughFromOneGrazingTheFace) {
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  mps::box_hexahedra({0.3, 0.0, 0.0}, {0.012, 0.02, 0.08}, {3, 1, 2}, nodes, hexes);
  const mps::HexBody body(nodes, hexes);
  mps::Particles p;
  p.add(0.29, 0.01, 0.03, 0.004);    // goes through: x 0.29 -> 0.32
  p.add(0.298, 0.01, 0.05, 0.004);   // grazes: x 0.298 -> 0.302 -> 0.298
  p.add(0.29, 0.03, 0.03, 0.004);    // beside the plate (y > 0.02): never inside
  p.add(0.298, 0.01, 0.072, 0.004);  // the corner: (0.298, 0.072) -> (0.310, 0.084)
  mps::PenetrationProbe probe;
  double inside_max = 0;
  for (int k = 0; k <= 30; ++k) {
    p.x[0] = 0.29 + 0.001 * k;
    p.x[1] = 0.298 + 0.004 * std::sin(M_PI * k / 30.0);
    p.x[2] = 0.29 + 0.001 * k;
    p.x[3] = 0.298 + 0.0004 * k, p.z[3] = 0.072 + 0.0004 * k;
    const auto v = probe.sample(p, body, 0.001 * k);
    ASSERT_EQ(v.size(), 2u);
    inside_max = std::max(inside_max, v[0]);
  }
  EXPECT_EQ(inside_max, 3.0);  // particles 0, 1 and 3 at once
  fsi::Json j;
  probe.summarise(j);
  const std::string text = j.dump();
  EXPECT_TRUE(contains(text, "\"particles_through\": 1")) << text;
  EXPECT_TRUE(contains(text, "\"particles_ever_inside\": 3")) << text;
}
