// HydrostaticProbe (output.analysis = "hydrostatic") on a synthetic 2D column of two levels whose
// pressures are the hydrostatic field plus a known offset per level: the summary's
// "pressure_rel_error_by_level" must give each level's offset (the level interface's pressure
// step is the difference of two entries), the bottom layer its definition, and a checkpoint keeps
// the per-level sums.
#include <gtest/gtest.h>

#include <cmath>
#include <variant>

#include "fsi/output.hpp"
#include "fsi/state.hpp"
#include "mps/probes.hpp"

using namespace mps;

TEST(HydrostaticProbe, PressureErrorByLevelIsEachLevelsOffset) {
  // 0.4 m of water: 10 mm particles in the upper half (level 0), 20 mm below (level 1).
  const Dimension dim{2};
  Particles p;
  for (double z = 0.01; z < 0.2; z += 0.02)
    for (double x = 0.01; x < 0.4; x += 0.02) p.add(x, 0, z, 0.02);
  for (double z = 0.205; z < 0.4; z += 0.01)
    for (double x = 0.005; x < 0.4; x += 0.01) p.add(x, 0, z, 0.01);
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, -9.8};
  GhostCells none;
  none.dim = dim;
  Solver s(prm, p, {}, none);
  s.compute_number_density();  // surface flags
  HydrostaticProbe probe(s, 0.0);
  ASSERT_NEAR(probe.depth(), 0.4, 1e-12);
  const double rho_g_h = 1000.0 * 9.8 * 0.4, off_fine = -0.03, off_coarse = 0.01;
  auto& q = s.particles();
  for (std::size_t i = 0; i < q.size(); ++i)
    q.p[i] = 1000.0 * 9.8 * (0.4 - q.z[i]) + (q.level[i] == 0 ? off_fine : off_coarse) * rho_g_h;
  for (int k = 0; k < 3; ++k) probe.sample(s);  // three samples of the same state
  fsi::Json j;
  probe.summarise(j);
  const auto& by = std::get<std::vector<double>>(j.at("pressure_rel_error_by_level"));
  ASSERT_EQ(by.size(), 2u);
  EXPECT_NEAR(by[0], off_fine, 1e-12);  // spacings in increasing order: 10 mm first
  EXPECT_NEAR(by[1], off_coarse, 1e-12);
  // The bottom layer (20 mm particles within a spacing of the floor) carries the coarse offset:
  // sum P / sum rho g (H - z) - 1 over that layer.
  const double bottom = std::get<double>(j.at("bottom_pressure_rel_error"));
  EXPECT_NEAR(bottom, off_coarse * rho_g_h / (1000.0 * 9.8 * (0.4 - 0.01)), 1e-12);
  // A restart (checkpoint.cc) carries the per-level sums: a probe loaded from the saved state and
  // given one more sample of a shifted field averages all four samples.
  fsi::State st;
  probe.save(st, "probe");
  HydrostaticProbe again(s, 0.0);
  again.load(st, "probe");
  for (std::size_t i = 0; i < q.size(); ++i) q.p[i] += (q.level[i] == 0 ? 0.04 : 0.0) * rho_g_h;
  again.sample(s);
  fsi::Json k;
  again.summarise(k);
  const auto& by2 = std::get<std::vector<double>>(k.at("pressure_rel_error_by_level"));
  ASSERT_EQ(by2.size(), 2u);
  EXPECT_NEAR(by2[0], (3 * off_fine + (off_fine + 0.04)) / 4, 1e-12);
  EXPECT_NEAR(by2[1], off_coarse, 1e-12);
}
