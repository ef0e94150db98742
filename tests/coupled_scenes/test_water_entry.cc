// cases/water_entry (seed section 5.2): a neutrally buoyant cylinder (D = 0.11 m) enters still
// water at 2.955 m/s. fluid_mps + structure_rigid through `fsi run` at a coarsened resolution:
// the impact must not blow up (no NaN, no particle through the tank walls, none left inside the
// cylinder) and the penetration curve must stay within 10 % of D of the BEM reference through
// the slam and the early penetration (later it lags the deep-water reference; see below).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <numeric>

#include "scene_support.hpp"

using namespace fsi::scene_test;

namespace {

// The BEM curve (t sqrt(g/D), depth/D), digitised and unsorted in the file (SOURCES.md).
std::vector<std::array<double, 2>> read_bem() {
  std::vector<std::array<double, 2>> r;
  for (const auto& l : lines(std::string(FSI_SHARED_DIR) +
                             "/reference/water_entry/sun2018_rho1000_BEM_SunFaltinsen.csv")) {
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

}  // namespace

TEST(WaterEntry, CoarsenedImpactIsStableAndFollowsTheReference) {
  const std::string dir = scene_dir("water_entry");
  // The multi-resolution model at coarsen 2: 20 / 40 / 60 mm particles, 20 mm cylinder cells.
  Process p = fsi_run(source("cases/water_entry/multi.toml"), dir, {"coarsen=2"});
  ASSERT_EQ(wait(p, 880), 0) << slurp(p.log);  // a NaN or a particle leaving the tank fails it
  const std::string fs = slurp(dir + "/fluid/summary.json");
  const std::string ss = slurp(dir + "/structure/summary.json");
  EXPECT_TRUE(contains(fs, "\"status\": \"ok\""));

  // It entered at the seed's 2.955 m/s (started 0.2 m above the water at 2.1838 m/s).
  EXPECT_NEAR(json_number(ss, "impact_velocity_m_s"), -2.955, 0.005);
  EXPECT_GE(json_number(ss, "t_sqrt_g_over_D_end"), 1.9);

  // No fluid particle ends inside the cylinder (counted every step by the fluid).
  const std::string ts = dir + "/fluid/timeseries.csv";
  const int in_col = column(ts, "particles_inside_structure");
  ASSERT_GE(in_col, 0);
  const auto rows = csv(ts);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.back()[in_col], 0.0);
  std::printf("particles inside the cylinder: at most %g at once, %g ever\n",
              json_number(fs, "max_particles_inside"), json_number(fs, "particles_ever_inside"));

  // The depth curve against the BEM reference, recomputed here from water_entry.csv: the run's
  // own figures must agree. Within 0.1 D through the slam and the early penetration
  // (t sqrt(g/D) <= 0.5; measured at coarsen 2: 0.06 D). Over the whole range the model lags
  // the deep-water BEM curve more and more (measured 0.45 D at t sqrt(g/D) = 1.81 at coarsen 2,
  // cases/water_entry/README.md says why): 0.6 D bounds that, and catches a cylinder that
  // stops, sticks or falls through, or water that still rings when the cylinder arrives
  // (0.60 D without the settling fall).
  const auto bem = read_bem();
  const std::string we = dir + "/structure/water_entry.csv";
  const int tc = column(we, "t_sqrt_g_over_D"), dc = column(we, "depth_over_D");
  ASSERT_GE(tc, 0);
  ASSERT_GE(dc, 0);
  double worst = 0, worst_t = 0, early = 0, s2 = 0;
  long n = 0;
  for (const auto& r : csv(we)) {
    if (!(r[tc] >= bem.front()[0]) || r[tc] > bem.back()[0]) continue;
    const double e = r[dc] - interp(bem, r[tc]);
    if (std::abs(e) > worst) worst = std::abs(e), worst_t = r[tc];
    if (r[tc] <= 0.5) early = std::max(early, std::abs(e));
    s2 += e * e, ++n;
  }
  ASSERT_GT(n, 100);
  const double rmse = std::sqrt(s2 / n);
  std::printf(
      "depth vs BEM: RMSE %.4f D, worst %.4f D at t sqrt(g/D) = %.3f, worst up to 0.5: %.4f D\n",
      rmse, worst, worst_t, early);
  EXPECT_NEAR(json_number(ss, "depth_rmse_over_D"), rmse, 0.01);
  EXPECT_NEAR(json_number(ss, "depth_max_abs_over_D"), worst, 0.01);
  EXPECT_LT(early, 0.10);
  EXPECT_LT(worst, 0.6);
}
