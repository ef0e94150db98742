// cases/water_entry (seed section 5.2): a neutrally buoyant cylinder (D = 0.11 m) enters still
// water at 2.955 m/s. fluid_mps + structure_rigid through `fsi run` at a coarsened resolution:
// the impact must not blow up (no NaN, no particle through the tank walls, none left inside the
// cylinder), and its depth error against the BEM reference is guarded at its measured value
// (a regression guard: the model lags the deep-water reference; see below).
// A second run with the corrected pressure gradient must lag less.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>

#include "scene_support.hpp"

using namespace fsi::scene_test;

namespace {

// The BEM curve (t sqrt(g/D), depth/D), digitised and unsorted in the file (reference/SOURCES.md).
std::vector<std::array<double, 2>> read_bem() {
  std::vector<std::array<double, 2>> r;
  for (const auto& l : lines(std::string(FSI_REFERENCE_DIR) +
                             "/water_entry/sun2018_rho1000_BEM_SunFaltinsen.csv")) {
    if (l.empty() || l[0] == '#') continue;
    const auto f = split(l);
    r.push_back({std::strtod(f[0].c_str(), nullptr), std::strtod(f[1].c_str(), nullptr)});
  }
  std::sort(r.begin(), r.end());
  return r;
}

double interp(const std::vector<std::array<double, 2>>& c, double x) {
  if (x <= c.front()[0]) return c.front()[1];
  for (std::size_t k = 1; k < c.size(); ++k)
    if (x <= c[k][0])
      return c[k - 1][1] + (c[k][1] - c[k - 1][1]) * (x - c[k - 1][0]) / (c[k][0] - c[k - 1][0]);
  return c.back()[1];
}

struct EntryFigures {
  double rmse = 0, worst = 0, early = 0;
};

// Runs the multi-resolution model at coarsen 2 (20 / 40 / 60 mm particles, 20 mm cylinder
// cells) with `sets`, checks that the impact is stable and the run's own figures, and returns
// the depth error against the BEM curve (units of D).
EntryFigures run_entry(const std::string& tag, std::vector<std::string> sets) {
  const std::string dir = scene_dir(tag);
  sets.insert(sets.begin(), "coarsen=2");
  Process p = fsi_run(source("cases/water_entry/multi.toml"), dir, sets);
  EntryFigures r;
  EXPECT_EQ(wait(p, 880), 0) << slurp(p.log);  // a NaN or a particle leaving the tank fails it
  if (::testing::Test::HasFailure()) return r;
  const std::string fs = slurp(dir + "/fluid/summary.json");
  const std::string ss = slurp(dir + "/structure/summary.json");
  EXPECT_TRUE(contains(fs, "\"status\": \"ok\""));

  // It entered at the seed's 2.955 m/s (started 0.2 m above the water at 2.1838 m/s).
  EXPECT_NEAR(json_number(ss, "impact_velocity_m_s"), -2.955, 0.005);
  EXPECT_GE(json_number(ss, "t_sqrt_g_over_D_end"), 1.9);

  // No fluid particle ends inside the cylinder (counted every step by the fluid).
  const std::string ts = dir + "/fluid/timeseries.csv";
  const int in_col = column(ts, "particles_inside_structure");
  EXPECT_GE(in_col, 0);
  const auto rows = csv(ts);
  EXPECT_FALSE(rows.empty());
  if (in_col >= 0 && !rows.empty()) {
    EXPECT_EQ(rows.back()[in_col], 0.0);
  }
  std::printf("particles inside the cylinder: at most %g at once, %g ever\n",
              json_number(fs, "max_particles_inside"), json_number(fs, "particles_ever_inside"));

  // The depth curve against the BEM reference, recomputed here from water_entry.csv: the run's
  // own figures must agree.
  const auto bem = read_bem();
  const std::string we = dir + "/structure/water_entry.csv";
  const int tc = column(we, "t_sqrt_g_over_D"), dc = column(we, "depth_over_D");
  EXPECT_GE(tc, 0);
  EXPECT_GE(dc, 0);
  if (tc < 0 || dc < 0) return r;
  double worst_t = 0, s2 = 0;
  long n = 0;
  for (const auto& row : csv(we)) {
    if (!(row[tc] >= bem.front()[0]) || row[tc] > bem.back()[0]) continue;
    const double e = row[dc] - interp(bem, row[tc]);
    if (std::abs(e) > r.worst) r.worst = std::abs(e), worst_t = row[tc];
    if (row[tc] <= 0.5) r.early = std::max(r.early, std::abs(e));
    s2 += e * e, ++n;
  }
  EXPECT_GT(n, 100);
  r.rmse = std::sqrt(s2 / std::max(n, 1L));
  std::printf(
      "%s: depth vs BEM: RMSE %.4f D, worst %.4f D at t sqrt(g/D) = %.3f, worst up to 0.5: %.4f "
      "D\n",
      tag.c_str(), r.rmse, r.worst, worst_t, r.early);
  EXPECT_NEAR(json_number(ss, "depth_rmse_over_D"), r.rmse, 0.01);
  EXPECT_NEAR(json_number(ss, "depth_max_abs_over_D"), r.worst, 0.01);
  return r;
}

}  // namespace

TEST(WaterEntry, CoarsenedImpactIsStableRegressionGuardOnItsDepthError) {
  // A regression guard, not an accuracy test: the model does not follow the BEM curve (it lags
  // the deep-water reference more and more, cases/water_entry/README.md says why), so the bounds
  // are this run's own measured error against it plus the noise. Measured at coarsen 2 (main,
  // issue 33): RMSE 0.2259 D, worst 0.4468 D (at t sqrt(g/D) = 1.81), worst up to
  // t sqrt(g/D) = 0.5 (the slam) 0.0575 D; the recorded run at b7e01a8
  // (cases/water_entry/results/multi_coarsen2.summary.json) gives the same figures to 1e-8 D:
  // on one thread the run is deterministic, and the noise is the round-off of another compiler
  // or CPU, far below 0.01 D. The margins (0.01-0.02 D) are for that; a change of the model that
  // moves the curve more is a change of the result, to be re-recorded, not noise. (The earlier
  // bound, 0.6 D, also let through water still ringing when the cylinder arrives: 0.60 D.)
  const auto r = run_entry("water_entry", {});
  EXPECT_LT(r.early, 0.07);
  EXPECT_LT(r.rmse, 0.24);
  EXPECT_LT(r.worst, 0.46);
  EXPECT_GT(r.worst, 0.43) << "better than measured: re-record the figures and the bounds";
}

TEST(WaterEntry, CorrectedGradientLagsLess) {
  // The same run with fluid.pressure_gradient = "corrected": measured RMSE 0.151 D, worst
  // 0.326 D (Eq. 6: 0.226 / 0.447 D). The bounds sit between the two.
  const auto r = run_entry("water_entry_corrected", {"fluid.pressure_gradient=corrected"});
  EXPECT_LT(r.early, 0.10);
  EXPECT_LT(r.rmse, 0.19);
  EXPECT_LT(r.worst, 0.39);
}

TEST(WaterEntry, PlaneSettledColumnMeasuresTheSurfaceTheCylinderMeets) {
  // cases/water_entry_2d/coarse.toml as shipped (2,904 particles of 30 mm, the settled-column
  // protocol, output.analysis = "water_entry"; about 20 s of CPU). Two probes in two processes
  // must tell one story: the fluid's level under the cylinder (entry_surface_probe.hpp) and the
  // structure's crossing of the case's surface_z (structure_rigid/water_entry.cc).
  const std::string dir = scene_dir("water_entry_2d_coarse");
  Process p = fsi_run(source("cases/water_entry_2d/coarse.toml"), dir, {});
  ASSERT_EQ(wait(p, 600), 0) << slurp(p.log);
  const std::string fs = slurp(dir + "/fluid/summary.json");
  const std::string ss = slurp(dir + "/structure/summary.json");
  ASSERT_TRUE(contains(fs, "\"water_entry_surface\"")) << fs;
  EXPECT_TRUE(contains(fs, "\"contacted\": true")) << fs;
  const double level = json_number(fs, "surface_z_m"), contact = json_number(fs, "contact_time_s");
  const double nominal = json_number(ss, "surface_z_m"), impact = json_number(ss, "impact_time_s");
  const double v = std::abs(json_number(ss, "impact_velocity_m_s"));
  std::printf(
      "2D water entry, coarse: level met %.4f m (case %.4f m), contact %.5f s, nominal "
      "impact %.5f s at %.4f m/s\n",
      level, nominal, contact, impact, v);
  // The thrown cylinder comes back to the case's surface_z (the column's settled level) at the
  // references' 2.955 m/s (its own crossing, interpolated between exchanges).
  EXPECT_NEAR(v, 2.955, 0.005);
  EXPECT_NEAR(impact, 0.5, 1e-3);
  // The level met against the settled level of the whole column (the case's surface_z): the top
  // particle's z + l/2 stands for its layer to half a spacing above, and the top layer, its
  // pressure clamped to 0 by Eq. 9, settles into the one below by up to a spacing, so the level
  // lies within [surface_z - l, surface_z + l / 2] (l = 30 mm). Measured 16.7 mm below (the fine
  // model's 10 mm particles: 9.8 mm below). A column still ringing (the first layout's 60 ms
  // ramp without damping) stood 13 mm above its settled level when the cylinder arrived.
  EXPECT_GT(level, nominal - 0.030);
  EXPECT_LT(level, nominal + 0.015);
  // The same crossing seen from both sides: the cylinder travels nominal - level between the
  // structure's impact and the fluid's contact, at v (g dt^2 / 2 over those few ms is below
  // 0.1 mm; both times are interpolated between steps of 1e-4 s, 0.3 mm at 2.955 m/s).
  EXPECT_NEAR((contact - impact) * v, nominal - level, 1e-3);
  // The timeseries carries both probes' columns; the level column is frozen after the contact.
  const std::string ts = dir + "/fluid/timeseries.csv";
  const int lc = column(ts, "surface_under_body_z"), bc = column(ts, "body_bottom_z");
  ASSERT_GE(lc, 0);
  ASSERT_GE(bc, 0);
  const auto rows = csv(ts);
  ASSERT_GT(rows.size(), 100u);
  EXPECT_NEAR(rows.back()[lc], level, 1e-8);       // as printed: 9 digits in the CSV
  EXPECT_LT(rows.back()[bc], level - 1.5 * 0.11);  // 2 D deep by the end, less the lag
}

namespace {
// The depth below the surface the cylinder met (fluid summary water_entry_surface) against the
// time since it met it, from structure/water_entry.csv: (t, depth) in s and m.
struct LocalCurve {
  std::vector<std::array<double, 2>> pts;  // (t, depth), t increasing
  double level = 0;
};
LocalCurve local_curve(const std::string& dir) {
  LocalCurve c;
  const std::string fs = slurp(dir + "/fluid/summary.json");
  const std::string ss = slurp(dir + "/structure/summary.json");
  EXPECT_TRUE(contains(fs, "\"contacted\": true")) << fs;
  c.level = json_number(fs, "surface_z_m");
  const double contact = json_number(fs, "contact_time_s");
  const double shift = json_number(ss, "impact_time_s") - contact;
  const double offset = json_number(ss, "surface_z_m") - c.level;
  const std::string we = dir + "/structure/water_entry.csv";
  const int tc = column(we, "t"), dc = column(we, "depth");
  EXPECT_GE(tc, 0);
  EXPECT_GE(dc, 0);
  if (tc < 0 || dc < 0) return c;
  for (const auto& row : csv(we)) {
    const double t = row[tc] + shift;
    if (t > 0 && (c.pts.empty() || t > c.pts.back()[0])) c.pts.push_back({t, row[dc] - offset});
  }
  return c;
}
double at(const LocalCurve& c, double t) { return interp(c.pts, t); }
}  // namespace

TEST(WaterEntry, PlaneAdaptiveZoneFollowsTheFixedFineRegion) {
  // cases/water_entry_2d/adaptive.toml (issue 22: 30 mm water, a 10 mm zone that follows the
  // cylinder) against multi.toml with the same (enhanced) scheme, whose 10 mm region is fixed
  // around the whole path, both at coarsen 2 (60 mm water and a 20 mm zone; 20 / 40 / 60 mm),
  // each from the surface it met. What the zone must give:
  // the fixed fine region's depth curve within 0.02 D (the bound against the fine model,
  // which the multi model follows within 0.013 D at coarsen 1, cases/water_entry_2d/README.md),
  // splits that follow the cylinder and no particle left inside it. About 40 s of CPU.
  const std::string da = scene_dir("water_entry_2d_adaptive"),
                    dm = scene_dir("water_entry_2d_multi_enhanced");
  Process pa = fsi_run(source("cases/water_entry_2d/adaptive.toml"), da, {"coarsen=2"});
  ASSERT_EQ(wait(pa, 600), 0) << slurp(pa.log);
  // multi.toml's 20 mm bands (0.22 m wide) hold 5.5 particles of 40 mm at coarsen 2: the half
  // column left out opens a 20 mm gap at the fine region's sides, which the fine water fills as
  // it settles, and it sinks by 0.85 D (measured). Bands of 0.16 m (4 x 40 mm, the 60 mm ends
  // 9 x 60 mm) keep every lattice whole.
  Process pm = fsi_run(source("cases/water_entry_2d/multi.toml"), dm,
                       {"coarsen=2", "fluid.scheme=enhanced", "fluid.region[1].min=[0.54,0.0]",
                        "fluid.region[3].max=[0.54,1.32]", "fluid.region[2].max=[1.46,1.32]",
                        "fluid.region[4].min=[1.46,0.0]"});
  ASSERT_EQ(wait(pm, 600), 0) << slurp(pm.log);
  const std::string fa = slurp(da + "/fluid/summary.json");
  const double splits = json_number(fa, "refinement_splits");
  const double added = json_number(fa, "refinement_particles_added");
  std::printf("adaptive, coarsen 2: %g splits, %g merges, %g particles added, %g at the end\n",
              splits, json_number(fa, "refinement_merges"), added, json_number(fa, "n_particles"));
  EXPECT_GT(splits, 20);  // the water under the path splits (33 at coarsen 2), not a stray few
  EXPECT_GT(added, 0);
  for (const std::string& d : {da, dm}) {
    const std::string ts = d + "/fluid/timeseries.csv";
    const int in_col = column(ts, "particles_inside_structure");
    ASSERT_GE(in_col, 0);
    const auto rows = csv(ts);
    ASSERT_FALSE(rows.empty());
    EXPECT_EQ(rows.back()[in_col], 0.0) << d;
  }
  const LocalCurve a = local_curve(da), m = local_curve(dm);
  ASSERT_GT(a.pts.size(), 100u);
  ASSERT_GT(m.pts.size(), 100u);
  const double D = 0.11, t_end = std::min(a.pts.back()[0], m.pts.back()[0]);
  ASSERT_GT(t_end, 0.19);  // t sqrt(g/D) = 1.8 is 0.19 s after contact
  double s2 = 0;
  const int n = 200;
  for (int k = 1; k <= n; ++k) {
    const double t = t_end * k / n, e = (at(a, t) - at(m, t)) / D;
    s2 += e * e;
  }
  const double rmse = std::sqrt(s2 / n);
  std::printf(
      "adaptive against the fixed fine region, each from its surface: RMSE %.4f D over %.3f"
      " s (levels met %.4f, %.4f m)\n",
      rmse, t_end, a.level, m.level);
  EXPECT_LT(rmse, 0.02);
}
