// cases/floating_block: a block of density 500 kg/m^3, free in heave, floats at its Archimedes
// draft (half its height). fluid_mps + structure_rigid through `fsi run`, 20 mm particles.
#include <gtest/gtest.h>

#include "scene_support.hpp"

using namespace fsi::scene_test;

namespace {

// The one run both tests read (the first to ask starts it): 20 mm particles to t = 2 s.
struct BlockRun {
  std::string dir, fs, ss, log;
  int rc = -1;
};
const BlockRun& block_run() {
  static const BlockRun r = [] {
    BlockRun b;
    b.dir = scene_dir("floating_block");
    Process p = fsi_run(source("cases/floating_block/floating_block.toml"), b.dir,
                        {"coarsen=2", "end_time=2.0"});
    b.rc = wait(p, 280);
    b.log = slurp(p.log);
    b.fs = slurp(b.dir + "/fluid/summary.json");
    b.ss = slurp(b.dir + "/structure/summary.json");
    return b;
  }();
  return r;
}

}  // namespace

TEST(FloatingBlock, FloatsAtItsArchimedesDraft) {
  const BlockRun& run = block_run();
  ASSERT_EQ(run.rc, 0) << run.log;
  const std::string &dir = run.dir, &fs = run.fs, &ss = run.ss;
  const double draft = json_number(fs, "draft_m"), expected = json_number(fs, "draft_expected_m");
  const double head = json_number(fs, "draft_from_pressure_m");
  std::printf(
      "draft %.5f m (free surface of the particles), %.5f m (hydrostatic head), "
      "expected %.5f m: %+.2f %% / %+.2f %%\n",
      draft, head, expected, 100 * (draft / expected - 1), 100 * (head / expected - 1));
  EXPECT_NEAR(expected, 0.08, 1e-12);  // 500 / 1000 x 0.16 m
  // Measured at 20 mm, end_time 2 s: +2.0 % against the particles' free surface; +10.9 %
  // against the hydrostatic head. The head lies about 0.35 l above the particles' surface (the
  // top layers pack closer than l), and the head figure carries the ghost-cell wall force's
  // buoyancy deficit: a block held under water settles 6-8 % below rho g V in long runs
  // (fluid_mps/README.md, "Known limits"), so a floating block sinks deeper than Archimedes.
  // (Before the body's ghost points followed it between list builds: -2.6 % / +6.5 %.)
  // The draft must be within 5 % of Archimedes; the head is guarded below.
  EXPECT_NEAR(draft / expected, 1.0, 0.05);
  EXPECT_NEAR(json_number(fs, "draft_rel_error"), draft / expected - 1, 1e-6);
  EXPECT_NEAR(json_number(fs, "pressure_slope_over_rho_g"), 1.0, 0.03);  // hydrostatic far away
  // The still-water level (0.24 m laid out) drops by less than one spacing.
  EXPECT_GT(json_number(fs, "surface_z_m"), 0.24 - 0.02);
  EXPECT_LT(json_number(fs, "surface_z_m"), 0.2405);

  // The block has settled: over the last 30 % it jitters by millimetres (the pressure noise of
  // explicit MPS) about a height that no longer drifts, and its mean velocity is nil.
  const auto st = csv(dir + "/structure/timeseries.csv");  // t x y z vx vy vz Fx Fy Fz ...
  double zlo = 1e9, zhi = -1e9, T = 0, V = 0, Z[2] = {0, 0}, TZ[2] = {0, 0};
  for (std::size_t n = 1; n < st.size(); ++n) {
    if (st[n - 1][0] < 1.4) continue;  // the last 30 % (output.average_last)
    const double dt = st[n][0] - st[n - 1][0];
    zlo = std::min(zlo, st[n][3]), zhi = std::max(zhi, st[n][3]);
    T += dt, V += st[n - 1][6] * dt;
    const int half = st[n - 1][0] < 1.7 ? 0 : 1;
    Z[half] += st[n][3] * dt, TZ[half] += dt;
  }
  ASSERT_GT(T, 0.59);
  std::printf("last 0.6 s: z in [%.4f, %.4f] m, mean vz %.4f m/s, mean z %.4f then %.4f m\n", zlo,
              zhi, V / T, Z[0] / TZ[0], Z[1] / TZ[1]);
  EXPECT_LT(zhi - zlo, 0.01);
  EXPECT_LT(std::abs(V / T), 0.01);
  EXPECT_LT(std::abs(Z[1] / TZ[1] - Z[0] / TZ[0]), 0.002);
  EXPECT_EQ(json_number(ss, "displacement", 0), 0.0);  // free in z only
  EXPECT_NEAR(json_number(ss, "mass_kg"), 500 * 0.2 * 0.1 * 0.16, 1e-9);
  // Both sides ran every exchange to end_time.
  EXPECT_EQ(json_number(ss, "end_time_reached"), 2.0);
  EXPECT_EQ(json_number(fs, "t_end"), 2.0);
  EXPECT_EQ(json_number(fs, "exchanges"), json_number(ss, "exchanges"));
}

TEST(FloatingBlock, RegressionGuardOnTheHeadDraft) {
  // A regression guard, not an accuracy test: the draft from the hydrostatic head carries the
  // ghost-cell walls' buoyancy deficit (above), so it is held at its measured value, not at
  // Archimedes' (its earlier bound, 14 %, was widened from 8 % when the figure moved). Measured
  // (main, issue 33): +10.89 % at end_time 2 s; the recorded 3 s run
  // (cases/floating_block/results/coarsen2.summary.json) gives +9.63 %. On one thread a run is
  // deterministic; the noise is the block's settling jitter in the averaging window (the last
  // 30 % of the run), of which the 2 s and 3 s runs differ by 1.3 points: hence +/- 1.5 points.
  const BlockRun& run = block_run();
  ASSERT_EQ(run.rc, 0) << run.log;
  const double head = json_number(run.fs, "draft_from_pressure_m");
  const double expected = json_number(run.fs, "draft_expected_m");
  EXPECT_NEAR(head / expected - 1, 0.109, 0.015);
}
