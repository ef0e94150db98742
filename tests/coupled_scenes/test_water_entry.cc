// cases/water_entry (seed section 5.2): a neutrally buoyant cylinder (D = 0.11 m) enters still
// water at 2.955 m/s. fluid_mps + structure_rigid through `fsi run` at a coarsened resolution:
// the impact must not blow up (no NaN, no particle through the tank walls, none left inside the
// cylinder) and the penetration curve must stay within 10 % of D of the BEM reference through
// the slam and the early penetration (later it lags the deep-water reference; see below).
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

TEST(WaterEntry, CoarsenedImpactIsStableAndFollowsTheReference) {
  // Within 0.1 D through the slam and the early penetration (t sqrt(g/D) <= 0.5; measured at
  // coarsen 2: 0.06 D). Over the whole range the model lags the deep-water BEM curve more and
  // more (measured 0.45 D at t sqrt(g/D) = 1.81 at coarsen 2, cases/water_entry/README.md says
  // why): 0.6 D bounds that, and catches a cylinder that stops, sticks or falls through, or
  // water that still rings when the cylinder arrives (0.60 D without the settling fall).
  const auto r = run_entry("water_entry", {});
  EXPECT_LT(r.early, 0.10);
  EXPECT_LT(r.worst, 0.6);
}

TEST(WaterEntry, CorrectedGradientLagsLess) {
  // The same run with fluid.pressure_gradient = "corrected": measured RMSE 0.151 D, worst
  // 0.326 D (Eq. 6: 0.226 / 0.447 D). The bounds sit between the two.
  const auto r = run_entry("water_entry_corrected", {"fluid.pressure_gradient=corrected"});
  EXPECT_LT(r.early, 0.10);
  EXPECT_LT(r.rmse, 0.19);
  EXPECT_LT(r.worst, 0.39);
}
