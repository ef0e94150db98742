// A hydrostatic 2D tank with a refinement zone (issue 22): cases/hydrostatic_2d/tank_zone.toml at
// coarsen 4 (40 mm water, 20 mm inside the zone), run in-process through build_scene so that the
// test reads every particle, against the same tank with the zone's cells as a fixed fine region
// (the seed's multi-resolution, no refinement; the same particles at the start). What it checks,
// and why:
//  - no pressure step at the zone's edge (nor at the fixed interface's): on each of the four faces,
//    the mean of P - rho g (H - z) over the fine particles within two coarse spacings inside the
//    face minus that over the coarse ones within two coarse spacings outside it, sampled over the
//    settled 1.5-2 s, is within 2 % of rho g H (the bound) in both runs and in the zone
//    run within 2 % of the fixed-level run's. A split
//    that put the children off the sub-cell lattice, gave them the wrong volume, or a continuity
//    density without the hydrostatic correction would show as a step of its own;
//  - bookkeeping: every particle inside the zone at the start split (2 x 2 children; more enter
//    as the column settles), the count is the start's plus the stages' net, the mass is the
//    start's to round-off, and the tank carries the water's weight and what the fixed-level tank
//    carries (Eq. 41 with the children's masses).
// About 55 s of CPU (two 2 s runs of about 1,000 particles).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fsi/case_file.hpp"
#include "mps/scene.hpp"

using namespace mps;

namespace {

struct FaceStats {
  double fine = 0, coarse = 0;
  long nf = 0, nc = 0;
  void add(bool is_fine, double r) { is_fine ? (fine += r, ++nf) : (coarse += r, ++nc); }
  double step() const { return fine / nf - coarse / nc; }
};

struct TankRun {
  FaceStats left, right, bottom, top;
  double weight_ratio = 0;  // tank force over the water's weight, mean of the samples
  std::size_t n_start = 0;
  std::int64_t inside = 0;  // particles inside the zone's box at the start
  double m_start = 0;
  std::unique_ptr<Scene> scene;
};

// Extra overrides for studies ("fluid.scheme=seed;coarsen=2"), not used by ctest.
std::vector<std::string> study_sets() {
  std::vector<std::string> sets{"coarsen=4"};
  if (const char* e = std::getenv("FSI_REFINEMENT_TANK_SET")) {
    std::stringstream ss(e);
    for (std::string s; std::getline(ss, s, ';');)
      if (!s.empty()) sets.push_back(s);
  }
  return sets;
}

// Runs a tank case and samples the four faces of the box `z` (the zone, or in the fixed-level
// control the fine region) over 1.5-2 s: level 0 is fine, every other level coarse.
TankRun run_tank(const std::string& path, const RefinementZone& z) {
  // One thread, as the suite's runs of the executable (run_helpers.hpp): the Eq. 41 forces are
  // summed per thread, so another count would be another (equally valid) trajectory, and the
  // figures below are those measured with one.
  omp_set_num_threads(1);
  TankRun t;
  const auto cf = fsi::CaseFile::load(path, study_sets());
  t.scene = std::make_unique<Scene>(build_scene(cf));
  Scene& sc = *t.scene;
  Solver& s = *sc.solver;
  const double Lc = s.spacings().back();
  for (std::size_t i = 0; i < s.particles().size(); ++i) {
    const auto& p = s.particles();
    if (p.x[i] >= z.lo[0] && p.x[i] <= z.hi[0] && p.z[i] >= z.lo[2] && p.z[i] <= z.hi[2])
      ++t.inside;
  }
  t.n_start = s.particles().size();
  t.m_start = s.total_mass();
  const double rho = s.params().density, g = -s.params().gravity[2], H = 1.0;  // 1 m of water
  const double rho_g_h = rho * g * H;
  int samples = 0;
  double next = 1.5;
  while (s.time() < sc.end_time - 1e-12) {
    s.step(sc.end_time - s.time());
    if (s.time() + 1e-12 < next) continue;
    next += 0.01;
    const auto& p = s.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.surface[i]) continue;
      const bool fine = p.level[i] == 0;
      const double r = (p.p[i] - rho * g * (H - p.z[i])) / rho_g_h;
      const double x = p.x[i], zz = p.z[i];
      // Within the box's span along the face, one coarse spacing away from its corners.
      const bool along_x = x > z.lo[0] + Lc && x < z.hi[0] - Lc;
      const bool along_z = zz > z.lo[2] + Lc && zz < z.hi[2] - Lc;
      const auto near = [&](double d) { return fine ? d > 0 && d < 2 * Lc : d < 0 && d > -2 * Lc; };
      if (along_z && near(x - z.lo[0])) t.left.add(fine, r);
      if (along_z && near(z.hi[0] - x)) t.right.add(fine, r);
      if (along_x && near(zz - z.lo[2])) t.bottom.add(fine, r);
      if (along_x && near(z.hi[2] - zz)) t.top.add(fine, r);
    }
    t.weight_ratio += -s.wall_force(0)[2] / (s.total_mass() * g);
    ++samples;
  }
  t.weight_ratio /= samples;
  std::printf("%s: steps %lld, particles %zu -> %zu\n", path.c_str(),
              static_cast<long long>(s.steps()), t.n_start, s.particles().size());
  std::printf(
      "pressure step fine - coarse / rho g H: left %+.4f right %+.4f bottom %+.4f top %+.4f"
      " (%ld / %ld, %ld / %ld, %ld / %ld, %ld / %ld samples); tank / weight %.4f\n",
      t.left.step(), t.right.step(), t.bottom.step(), t.top.step(), t.left.nf, t.left.nc,
      t.right.nf, t.right.nc, t.bottom.nf, t.bottom.nc, t.top.nf, t.top.nc, t.weight_ratio);
  return t;
}

// The fixed-level control: tank_zone.toml with the zone replaced by a fine region over the cells
// of the parents the zone splits at the start ([0.32, 0.68]^2, the cells whose centres the box
// [0.315, 0.685]^2 holds at coarsen 1, 2 and 4 alike), so that both runs start from the same
// particles and differ only by the refinement stage.
std::string write_fixed_level_case() {
  std::ifstream in(std::string(FSI_SOURCE_DIR) + "/cases/hydrostatic_2d/tank_zone.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto a = text.find("[[fluid.refinement_zone]]"), b = text.find("[[fluid.wall]]");
  if (a == std::string::npos || b == std::string::npos || b < a) return "";
  text = text.substr(0, a) + text.substr(b);
  // Earlier regions take precedence: the fine one first.
  const auto r = text.find("[[fluid.region]]");
  text = text.substr(0, r) +
         "[[fluid.region]]\nmin = [0.32, 0.32]\nmax = [0.68, 0.68]\nspacing = 0.005\n\n" +
         text.substr(r);
  const std::string path = std::string(FSI_BINARY_DIR) + "/refinement_tank_fixed.toml";
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(RefinementTank, NoPressureStepAtTheZoneEdgeBeyondTheFixedInterfaceAndTheBookkeepingHolds) {
  const std::string path = std::string(FSI_SOURCE_DIR) + "/cases/hydrostatic_2d/tank_zone.toml";
  // The faces sampled: those of the cells the zone splits at the start, [0.32, 0.68]^2 (the case's
  // zone box is [0.315, 0.685]^2).
  const RefinementZone box = RefinementZone::box({0.32, 0, 0.32}, {0.68, 0, 0.68}, 0, 0);
  TankRun t = run_tank(path, box);
  Solver& s = *t.scene->solver;
  ASSERT_TRUE(s.refining());
  const auto& z = s.params().refinement_zones.at(0);
  EXPECT_NEAR(z.lo[0], 0.315, 1e-12);
  EXPECT_NEAR(s.spacings().back() / s.spacings().front(), 2.0, 1e-12);
  const double g = -s.params().gravity[2];
  (void)g;
  const auto& c = s.refinement_counts();
  std::printf("%lld splits, %lld merges\n", static_cast<long long>(c.splits),
              static_cast<long long>(c.merges));
  const std::string fixed_path = write_fixed_level_case();
  ASSERT_FALSE(fixed_path.empty());
  const TankRun f = run_tank(fixed_path, box);
  ASSERT_FALSE(f.scene->solver->refining());
  EXPECT_EQ(f.n_start, static_cast<std::size_t>(t.n_start + 3 * t.inside));  // the same start
  // The pressure step at the zone's faces: within 2 % of rho g H (the bound), and the
  // refinement stage adds none beyond the fixed-level interface's (also 2 %). Measured at coarsen
  // 4 with the enhanced scheme: -0.08 ... -0.24 % for both runs (fluid_mps/README.md, "The level
  // interface"); with fluid.cross_level_gradient = "symmetric" the fixed 2:1 interface has a step
  // of its own, -3.2 ... -4.0 % (and the seed scheme's -7.5 ... -10.2 %), which this bound
  // catches.
  const FaceStats* zf[4] = {&t.left, &t.right, &t.bottom, &t.top};
  const FaceStats* ff[4] = {&f.left, &f.right, &f.bottom, &f.top};
  for (int k = 0; k < 4; ++k) {
    ASSERT_GT(zf[k]->nf, 0);
    ASSERT_GT(zf[k]->nc, 0);
    ASSERT_GT(ff[k]->nf, 0);
    ASSERT_GT(ff[k]->nc, 0);
    EXPECT_LT(std::fabs(zf[k]->step() - ff[k]->step()), 0.02) << "face " << k;
    EXPECT_LT(std::fabs(zf[k]->step()), 0.02) << "face " << k;
    EXPECT_LT(std::fabs(ff[k]->step()), 0.02) << "face " << k;
  }
  // Bookkeeping.
  EXPECT_GE(c.splits, t.inside);
  EXPECT_EQ(c.children, 4 * c.splits);
  EXPECT_EQ(static_cast<std::int64_t>(s.particles().size()),
            static_cast<std::int64_t>(t.n_start) + c.net());
  EXPECT_NEAR(s.total_mass() / t.m_start, 1.0, 1e-12);
  // The tank carries the water's weight within 1 %, and what the fixed-level tank carries within
  // 1 %: measured 1.0009 for both (the pair forces across the 2:1 interface are not equal and
  // opposite, Eq. 13 against Eq. 14-15 and the difference form; with the symmetric form at the
  // interface 1.014-1.028, depending on the fine box's place).
  EXPECT_NEAR(t.weight_ratio, 1.0, 0.01);
  EXPECT_NEAR(t.weight_ratio, f.weight_ratio, 0.01);
  // Fine particles beyond the band that found no compact group to merge with stay fine (by
  // design): reported.
  const auto& p = s.particles();
  int waiting = 0, fine = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.level[i] != 0) continue;
    ++fine;
    if (p.x[i] < z.lo[0] - z.band || p.x[i] > z.hi[0] + z.band || p.z[i] < z.lo[2] - z.band ||
        p.z[i] > z.hi[2] + z.band)
      ++waiting;
  }
  std::printf("%d fine particles, %d of them beyond the band (no compact group yet)\n", fine,
              waiting);
}
