// Adaptive particle refinement (issue 22, particle_refinement.hpp): the split and merge operators
// and the refinement stage, each against what it must conserve or equal.
//  - split and merge conserve mass, momentum and volume to round-off (2D and 3D, 2:1 and 3:1),
//    and a split followed by a merge gives the parent back;
//  - children of a lattice of parents are the fine lattice: n = n0 of the fine level (Eq. 5, 16)
//    for every child, also next to the coarse particles (Eq. 14-15's sub-cube points);
//  - hysteresis: a particle that oscillates across a zone's face within the band splits once
//    and is not merged back; beyond the band it is;
//  - a group that is not compact is not merged (the particles stay fine);
//  - a free block of water that translates through a zone splits on entry and merges back on
//    exit, with the particle count, mass and momentum kept by the solver's step;
//  - refused input: levels that are not integer multiples of a zone's spacing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <set>

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"
#include "fsi/state.hpp"
#include "mps/hex_body.hpp"
#include "mps/particle_refinement.hpp"
#include "mps/scene.hpp"
#include "mps/solver.hpp"

using namespace mps;

namespace {

struct Totals {
  double mass = 0, volume = 0, px = 0, py = 0, pz = 0, cx = 0, cy = 0, cz = 0;
};

// Mass rho_0 V_i (the solver's, Dimension::mass), momentum and mass-weighted centroid, summed in
// long double: a plain sum of 500 terms drifts by 1e-14, which would hide the operators' own
// round-off (a few ulps per particle).
Totals totals(const Particles& p, Dimension dim, double rho0 = 1000.0) {
  long double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const long double m = dim.mass(rho0, p.l[i]);
    s[0] += m, s[1] += dim.volume(p.l[i]);
    s[2] += m * p.vx[i], s[3] += m * p.vy[i], s[4] += m * p.vz[i];
    s[5] += m * p.x[i], s[6] += m * p.y[i], s[7] += m * p.z[i];
  }
  Totals t;
  double* out[8] = {&t.mass, &t.volume, &t.px, &t.py, &t.pz, &t.cx, &t.cy, &t.cz};
  for (int k = 0; k < 8; ++k) *out[k] = static_cast<double>(s[k]);
  return t;
}

void expect_same(const Totals& a, const Totals& b, const char* what) {
  // Round-off: a few ulps of the sums (the masses are equal within a level).
  const double tol = 1e-14;
  EXPECT_NEAR(b.mass / a.mass, 1.0, tol) << what;
  EXPECT_NEAR(b.volume / a.volume, 1.0, tol) << what;
  const double pref = std::max({std::fabs(a.px), std::fabs(a.py), std::fabs(a.pz), 1e-300});
  EXPECT_NEAR(b.px, a.px, tol * pref) << what;
  EXPECT_NEAR(b.py, a.py, tol * pref) << what;
  EXPECT_NEAR(b.pz, a.pz, tol * pref) << what;
  const double cref = std::max({std::fabs(a.cx), std::fabs(a.cy), std::fabs(a.cz), 1e-300});
  EXPECT_NEAR(b.cx, a.cx, tol * cref) << what;
  EXPECT_NEAR(b.cy, a.cy, tol * cref) << what;
  EXPECT_NEAR(b.cz, a.cz, tol * cref) << what;
}

// Particles with random velocities and pressures at random places of a box, all of spacing l
// at `level` (home = level).
Particles random_particles(int count, double l, int level, Dimension dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  for (int k = 0; k < count; ++k) {
    p.add(u(rng), dim.plane() ? 0.0 : u(rng), u(rng), l);
    p.vx.back() = u(rng), p.vy.back() = dim.plane() ? 0.0 : u(rng), p.vz.back() = u(rng);
    p.p.back() = 1000.0 * (1.0 + u(rng));
    p.rho.back() = 1000.0 + u(rng);
    p.level.back() = p.home.back() = level;
  }
  return p;
}

}  // namespace

TEST(ParticleRefinement, SplitAndMergeConserveMassMomentumAndVolume) {
  // For 2D and 3D, 2:1 and 3:1: split every particle, check the totals, perturb the children a
  // little (within a compact group) and merge each family back, check again.
  for (int d : {2, 3})
    for (double ratio : {2.0, 3.0}) {
      const Dimension dim{d};
      const double s = 0.01, L = ratio * s;
      const ParticleRefinement r({}, {s, L}, dim, 1000.0, 20.0, true);
      Particles p = random_particles(20, L, 1, dim, 7u + d);
      const Totals before = totals(p, dim);
      std::int64_t next = 20;
      const std::array<double, 3> g{0, 0, -9.8};
      std::vector<std::vector<std::int32_t>> families;
      for (std::size_t i = 0; i < 20; ++i) {
        const std::size_t first_new = p.size();
        // Parent pressure and continuity density: the children's means must be these.
        const double P = p.p[i], rho = p.rho[i];
        r.split(p, i, 0, g, next);
        std::vector<std::int32_t> fam{static_cast<std::int32_t>(i)};
        for (std::size_t k = first_new; k < p.size(); ++k) fam.push_back(static_cast<int>(k));
        ASSERT_EQ(fam.size(), static_cast<std::size_t>(dim.split_points(int(ratio))));
        double mp = 0, mr = 0;
        for (auto k : fam) mp += p.p[k], mr += p.rho[k];
        EXPECT_NEAR(mp / fam.size(), P, 1e-12 * P);
        EXPECT_NEAR(mr / fam.size(), rho, 1e-13 * rho);
        families.push_back(fam);
      }
      EXPECT_EQ(p.size(), 20u * dim.split_points(int(ratio)));
      EXPECT_EQ(next, static_cast<std::int64_t>(p.size()));  // every id handed out once
      std::set<std::int64_t> ids(p.id.begin(), p.id.end());
      EXPECT_EQ(ids.size(), p.size());
      expect_same(before, totals(p, dim), "split");
      // The children sit at the parent's sub-cell centres: spacing s apart, +/- (L - s)/2.
      const auto& f0 = families[0];
      for (auto k : f0) EXPECT_EQ(p.l[k], s);
      // Perturb positions (a quarter of a child spacing) and velocities, then merge.
      std::mt19937 rng(3);
      std::uniform_real_distribution<double> u(-0.25 * s, 0.25 * s);
      for (std::size_t k = 0; k < p.size(); ++k) {
        p.x[k] += u(rng), p.z[k] += u(rng), p.vx[k] += 100 * u(rng), p.vz[k] += 100 * u(rng);
        if (!dim.plane()) p.y[k] += u(rng), p.vy[k] += 100 * u(rng);
      }
      const Totals perturbed = totals(p, dim);
      std::vector<std::uint8_t> removed(p.size(), 0);
      for (const auto& fam : families) r.merge(p, fam, 1, removed);
      std::vector<std::int32_t> keep;
      for (std::size_t k = 0; k < p.size(); ++k)
        if (!removed[k]) keep.push_back(static_cast<std::int32_t>(k));
      p.permute(keep);
      ASSERT_EQ(p.size(), 20u);
      expect_same(perturbed, totals(p, dim), "merge");
      for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_EQ(p.level[i], 1);
        EXPECT_EQ(p.l[i], L);
        EXPECT_EQ(p.id[i], static_cast<std::int64_t>(i));  // the family's smallest id: the parent's
      }
    }
}

TEST(ParticleRefinement, SplitThenMergeGivesTheParentBack) {
  // Through the whole stage (apply): a zone over all particles splits them; the same zone moved
  // far away merges every family back into its parent, to round-off.
  for (int d : {2, 3}) {
    const Dimension dim{d};
    const double s = 0.01, L = 0.02;
    // A coarse lattice of 4 x 4 (x 4) parents.
    Particles p;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < (dim.plane() ? 1 : 4); ++b)
        for (int c = 0; c < 4; ++c) {
          p.add((a + 0.5) * L, dim.plane() ? 0.0 : (b + 0.5) * L, (c + 0.5) * L, L);
          p.level.back() = p.home.back() = 1;
          p.vx.back() = 0.1 * a - 0.2 * c, p.vz.back() = 0.3 * b + 0.1;
        }
    const Particles parent = p;
    RefinementZone in = RefinementZone::box({-1, -1, -1}, {1, 1, 1}, s, 0.02);
    RefinementZone away = RefinementZone::box({5, 5, 5}, {6, 6, 6}, s, 0.02);
    std::int64_t next = static_cast<std::int64_t>(p.size());
    const std::array<double, 3> g{0, 0, -9.8};
    const auto c1 = ParticleRefinement({in}, {s, L}, dim, 1000, 20, false).apply(p, g, next);
    EXPECT_EQ(c1.splits, static_cast<std::int64_t>(parent.size()));
    EXPECT_EQ(p.size(), parent.size() * dim.split_points(2));
    EXPECT_EQ(c1.net(), static_cast<std::int64_t>(p.size() - parent.size()));
    const auto c2 = ParticleRefinement({away}, {s, L}, dim, 1000, 20, false).apply(p, g, next);
    EXPECT_EQ(c2.merges, static_cast<std::int64_t>(parent.size()));
    ASSERT_EQ(p.size(), parent.size());
    // Each merged particle is its parent (same id), at its place with its velocity.
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::size_t q = static_cast<std::size_t>(p.id[i]);
      ASSERT_LT(q, parent.size());
      EXPECT_NEAR(p.x[i], parent.x[q], 1e-15);
      EXPECT_NEAR(p.y[i], parent.y[q], 1e-15);
      EXPECT_NEAR(p.z[i], parent.z[q], 1e-15);
      EXPECT_NEAR(p.vx[i], parent.vx[q], 1e-15);
      EXPECT_NEAR(p.vz[i], parent.vz[q], 1e-15);
      EXPECT_EQ(p.level[i], 1);
    }
  }
}

TEST(ParticleRefinement, ChildrenOfALatticeHaveTheFineN0) {
  // A coarse square (2D) / cubic (3D) lattice, a zone over its middle: after the refinement stage
  // every child's number density (Eq. 16, its own level's n0, Eq. 5) is n0 to round-off, the
  // children next to the coarse particles included: children of a lattice of parents are the
  // fine lattice, and the coarse neighbours' virtual points (Eq. 14-15, the sub-cube centres) are
  // where the fine lattice would continue.
  for (int d : {2, 3}) {
    const Dimension dim{d};
    const double L = 0.02, s = 0.01;
    const int n = d == 2 ? 40 : 16;  // parents per axis
    Particles p;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < (dim.plane() ? 1 : n); ++b)
        for (int c = 0; c < n; ++c)
          p.add((a + 0.5) * L, dim.plane() ? 0.0 : (b + 0.5) * L, (c + 0.5) * L, L);
    SolverParams prm;
    prm.dimension = dim;
    prm.gravity = {0, 0, 0};
    const double mid = 0.5 * n * L, half = (d == 2 ? 0.2 : 0.08);
    prm.refinement_zones.push_back(RefinementZone::box({mid - half, mid - half, mid - half},
                                                       {mid + half, mid + half, mid + half}, s, L));
    GhostCells none;
    none.dim = dim;
    Solver solver(prm, p, {}, none);
    ASSERT_EQ(solver.spacings().size(), 2u);
    const auto c = solver.refinement_stage();
    EXPECT_GT(c.splits, 0);
    solver.compute_number_density();
    const auto& q = solver.particles();
    // Away from the lattice's outer surface (k L) every child is at n0; the coarse particles
    // next to the children see them through Eq. 13 (V_j / V_i weights at the children's own
    // distances): not exact, reported.
    const double k = solver.params().radius_factor, lo = k * L, hi = n * L - k * L;
    double child_err = 0, coarse_err = 0;
    int children = 0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      bool inner = q.x[i] > lo && q.x[i] < hi && q.z[i] > lo && q.z[i] < hi;
      if (!dim.plane()) inner = inner && q.y[i] > lo && q.y[i] < hi;
      if (!inner) continue;
      const double e = std::fabs(q.n[i] / solver.n0(q.level[i]) - 1.0);
      if (q.level[i] == 0)
        child_err = std::max(child_err, e), ++children;
      else
        coarse_err = std::max(coarse_err, e);
    }
    std::printf("%dD: %d children, max |n/n0 - 1| %.2e; coarse next to them %.2e\n", d, children,
                child_err, coarse_err);
    EXPECT_EQ(children, c.children);
    EXPECT_LT(child_err, 1e-12);
  }
}

TEST(ParticleRefinement, HysteresisKeepsAParticleOscillatingWithinTheBandFine) {
  // One coarse particle just inside a zone's face at x = 0 (zone x < 0): it splits once. Its
  // children then swing out past the face by up to 0.8 band and back, ten times: no merge, no
  // new split. Swung out beyond the band they merge. With band 0 the same swing merges at once
  // (what the band prevents).
  const Dimension dim{2};
  const double s = 0.01, L = 0.02, band = 0.02;
  for (double b : {band, 0.0}) {
    const ParticleRefinement r({RefinementZone::box({-1, 0, -1}, {0, 0, 1}, s, b)}, {s, L}, dim,
                               1000, 20, false);
    Particles p;
    p.add(-0.3 * L, 0, 0, L);
    p.level.back() = p.home.back() = 1;
    std::int64_t next = 1;
    const std::array<double, 3> g{0, 0, -9.8};
    RefinementCounts sum = r.apply(p, g, next);
    ASSERT_EQ(sum.splits, 1);
    ASSERT_EQ(p.size(), 4u);
    const std::vector<double> x0 = p.x;
    for (int cycle = 0; cycle < 10; ++cycle)
      for (double phase : {0.25, 0.5, 0.75, 1.0}) {
        // Out and back: the outer child from the face to 0.8 band beyond it (x0 = -0.001 m).
        const double shift =
            -*std::max_element(x0.begin(), x0.end()) + 0.8 * band * std::sin(M_PI * phase);
        for (std::size_t k = 0; k < p.size(); ++k) p.x[k] = x0[k] + shift;
        sum += r.apply(p, g, next);
        if (b == 0.0) break;
      }
    if (b == 0.0) {
      EXPECT_EQ(sum.merges, 1) << "without a band the children merge as soon as they are out";
      continue;
    }
    EXPECT_EQ(sum.splits, 1);
    EXPECT_EQ(sum.merges, 0);
    EXPECT_EQ(p.size(), 4u);
    // Beyond the band: merged back into one coarse particle.
    for (std::size_t k = 0; k < p.size(); ++k) p.x[k] = x0[k] + 0.3 * L + band + L;
    sum += r.apply(p, g, next);
    EXPECT_EQ(sum.merges, 1);
    ASSERT_EQ(p.size(), 1u);
    EXPECT_EQ(p.level[0], 1);
    EXPECT_EQ(p.id[0], 0);
  }
}

TEST(ParticleRefinement, NestedZonesSplitToTheFinestAndMergeOneLevelAtATime) {
  // Levels 5, 10, 20 mm; a 10 mm zone with a 5 mm zone inside it. A 20 mm particle in the inner
  // zone splits at once into 4 x 4 children of 5 mm (m = 4). Carried out of the inner zone's band
  // but still in the outer zone, they merge into 10 mm particles (4 groups of 2 x 2), not into
  // the 20 mm home; carried beyond the outer band, those merge into one 20 mm particle again.
  const Dimension dim{2};
  const RefinementZone outer = RefinementZone::box({-1, 0, -1}, {1, 0, 1}, 0.010, 0.02);
  const RefinementZone inner = RefinementZone::box({-0.1, 0, -0.1}, {0.1, 0, 0.1}, 0.005, 0.02);
  const ParticleRefinement r({outer, inner}, {0.005, 0.010, 0.020}, dim, 1000, 20, false);
  EXPECT_EQ(r.ratio(0, 2), 4);
  EXPECT_EQ(r.split_level(0, 0, 0, 2), 0);        // inner zone: 5 mm
  EXPECT_EQ(r.split_level(0.5, 0, 0, 2), 1);      // outer only: 10 mm
  EXPECT_EQ(r.merge_level(0.11, 0, 0, 0, 2), 0);  // within the inner band: stays 5 mm
  EXPECT_EQ(r.merge_level(0.5, 0, 0, 0, 2), 1);   // in the outer zone: 10 mm at most
  EXPECT_EQ(r.merge_level(1.5, 0, 0, 0, 2), 2);   // beyond both: home
  Particles p;
  p.add(0.0, 0, 0.0, 0.020);
  p.level.back() = p.home.back() = 2;
  p.vx.back() = 0.3;
  std::int64_t next = 1;
  const std::array<double, 3> g{0, 0, -9.8};
  const Totals t0 = totals(p, dim);
  auto c = r.apply(p, g, next);
  EXPECT_EQ(c.splits, 1);
  ASSERT_EQ(p.size(), 16u);
  for (std::size_t k = 0; k < p.size(); ++k) EXPECT_EQ(p.level[k], 0);
  const auto shift = [&](double dx) {
    for (std::size_t k = 0; k < p.size(); ++k) p.x[k] += dx;
  };
  shift(0.5);  // into the outer zone only
  c = r.apply(p, g, next);
  EXPECT_EQ(c.merges, 4);
  ASSERT_EQ(p.size(), 4u);
  for (std::size_t k = 0; k < p.size(); ++k) EXPECT_EQ(p.level[k], 1);
  shift(1.0);  // beyond the outer zone's band
  c = r.apply(p, g, next);
  EXPECT_EQ(c.merges, 1);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.level[0], 2);
  EXPECT_EQ(p.id[0], 0);
  EXPECT_NEAR(p.x[0], 1.5, 1e-14);
  EXPECT_NEAR(p.z[0], 0.0, 1e-15);
  Totals t1 = totals(p, dim);
  t1.cx = t0.cx, t1.cy = t0.cy, t1.cz = t0.cz;  // moved by hand
  expect_same(t0, t1, "nested");
}

TEST(ParticleRefinement, ANonCompactGroupStaysFine) {
  // Four fine particles (home coarse) beyond every zone, in a row of spacing s: no 2 x 2 group
  // fits the cell of side L about their centroid, so none merges; spread as a square of side L
  // they do not either; as the children of one parent they do.
  const Dimension dim{2};
  const double s = 0.01, L = 0.02;
  const ParticleRefinement r({RefinementZone::box({5, 0, 5}, {6, 0, 6}, s, L)}, {s, L}, dim, 1000,
                             20, false);
  const std::array<double, 3> g{0, 0, -9.8};
  const auto make = [&](const std::vector<std::array<double, 2>>& xz) {
    Particles p;
    for (const auto& q : xz) {
      p.add(q[0], 0, q[1], s);
      p.level.back() = 0, p.home.back() = 1;
    }
    return p;
  };
  std::int64_t next = 10;
  Particles row = make({{0, 0}, {s, 0}, {2 * s, 0}, {3 * s, 0}});
  EXPECT_EQ(r.apply(row, g, next).merges, 0);
  Particles wide = make({{0, 0}, {2 * L, 0}, {0, 2 * L}, {2 * L, 2 * L}});
  EXPECT_EQ(r.apply(wide, g, next).merges, 0);
  Particles fam = make({{0, 0}, {s, 0}, {0, s}, {s, s}});
  EXPECT_EQ(r.apply(fam, g, next).merges, 1);
  EXPECT_EQ(fam.size(), 1u);
  EXPECT_NEAR(fam.x[0], 0.5 * s, 1e-17);
  EXPECT_NEAR(fam.z[0], 0.5 * s, 1e-17);
}

// A free block of n x n (3D: n^3) parents of spacing L moving at U along x, no walls, no
// gravity, the continuity density (the enhanced scheme's), with `zone` across its path.
constexpr double kBlockL = 0.02, kBlockU = 1.0;
std::unique_ptr<Solver> crossing_block(Dimension dim, int n, const RefinementZone& zone) {
  Particles p;
  const int ny = dim.plane() ? 1 : n;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < ny; ++b)
      for (int c = 0; c < n; ++c) {
        p.add((a + 0.5) * kBlockL, dim.plane() ? 0.0 : (b + 0.5) * kBlockL, (c + 0.5) * kBlockL,
              kBlockL);
        p.vx.back() = kBlockU;
      }
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, 0};
  prm.sound_speed = 10.0;
  prm.density_model = SolverParams::DensityModel::Continuity;
  prm.refinement_zones.push_back(zone);
  GhostCells none;
  none.dim = dim;
  return std::make_unique<Solver>(prm, p, std::vector<WallInfo>{}, none);
}

TEST(ParticleRefinement, ABlockOfWaterThatCrossesAZoneSplitsAndMergesBack) {
  // A free 2D block of water (no walls, no gravity) translating at 1 m/s through a zone, with
  // the continuity density (the enhanced scheme's): the solver's refinement stage splits every
  // particle on entry and merges every family back on exit. Each stage conserves mass and
  // momentum to round-off; at the end the count is the initial one, every particle is coarse
  // again, and the block still moves as one (|v - U| at round-off: splitting a lattice of
  // parents leaves the fine lattice, and the continuity density carries no jump).
  // (With the seed's summation density the same block is kicked apart where the zone's face
  // meets the coarse lattice: fluid_mps/README.md, "Adaptive refinement".)
  const Dimension dim{2};
  const double U = kBlockU;
  auto block =
      crossing_block(dim, 10, RefinementZone::box({0.3, 0, -1}, {0.5, 0, 1}, 0.01, kBlockL));
  Solver& solver = *block;
  const Totals t0 = totals(solver.particles(), dim);
  std::size_t most = 0;
  double dv = 0;
  while (solver.time() < 0.6) {
    const Totals a = totals(solver.particles(), dim);
    const auto c = solver.refinement_stage();
    const Totals b = totals(solver.particles(), dim);
    if (c.splits + c.merges > 0) expect_same(a, b, "stage");
    ASSERT_EQ(solver.refinement_stage().splits + solver.refinement_stage().merges, 0)
        << "a second stage at the same positions changes nothing";
    solver.step();
    const auto& q = solver.particles();
    most = std::max(most, q.size());
    for (std::size_t i = 0; i < q.size(); ++i) dv = std::max(dv, std::hypot(q.vx[i] - U, q.vz[i]));
  }
  const auto& q = solver.particles();
  const auto& c = solver.refinement_counts();
  std::printf("block: %lld splits, %lld merges, at most %zu particles, now %zu, max |v - U| %.1e\n",
              static_cast<long long>(c.splits), static_cast<long long>(c.merges), most, q.size(),
              dv);
  EXPECT_EQ(c.splits, 100);  // every particle crossed the zone
  EXPECT_EQ(most, 400u);     // all of them fine at once (the zone is as wide as the block)
  EXPECT_EQ(c.merges, 100);
  EXPECT_EQ(c.net(), 0);
  EXPECT_EQ(q.size(), 100u);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(q.level[i], 1);
  expect_same(
      t0,
      [&] {
        // The centroid moved by U t: compare momentum and mass only.
        Totals t = totals(q, dim);
        t.cx = t0.cx, t.cy = t0.cy, t.cz = t0.cz;
        return t;
      }(),
      "crossing");
  EXPECT_LT(dv, 1e-9);
}

TEST(ParticleRefinement, ABlockCrossesAZoneIn3D) {
  // The crossing block in 3D (4 x 4 x 4 parents of 20 mm, 2 x 2 x 2 children of 10 mm), through
  // the solver's step: every parent splits into 8 and every family merges back; the block moves
  // as one (no kick: the children continue the lattice, the continuity density carries no jump).
  const Dimension dim{3};
  const double U = kBlockU;
  auto block =
      crossing_block(dim, 4, RefinementZone::box({0.15, -1, -1}, {0.25, 1, 1}, 0.01, kBlockL));
  Solver& solver = *block;
  const Totals t0 = totals(solver.particles(), dim);
  std::size_t most = 0;
  double dv = 0;
  while (solver.time() < 0.32) {
    solver.step();
    const auto& q = solver.particles();
    most = std::max(most, q.size());
    for (std::size_t i = 0; i < q.size(); ++i)
      dv = std::max(dv, std::hypot(q.vx[i] - U, std::hypot(q.vy[i], q.vz[i])));
  }
  const auto& q = solver.particles();
  const auto& c = solver.refinement_counts();
  std::printf(
      "3D block: %lld splits, %lld merges, at most %zu particles, now %zu, max |v - U| "
      "%.1e\n",
      static_cast<long long>(c.splits), static_cast<long long>(c.merges), most, q.size(), dv);
  EXPECT_EQ(c.splits, 64);
  EXPECT_EQ(c.children, 512);
  EXPECT_EQ(c.merges, 64);
  ASSERT_EQ(q.size(), 64u);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(q.level[i], 1);
  const Totals t1 = totals(q, dim);
  EXPECT_NEAR(t1.mass / t0.mass, 1.0, 1e-14);
  EXPECT_NEAR(t1.px / t0.px, 1.0, 1e-14);
  EXPECT_LT(dv, 1e-9);
}

TEST(ParticleRefinement, StagedEveryFewStepsTheBlockStillCrossesAsOne) {
  // fluid.refinement_interval = 4: the refinement stage runs only at steps 0, 4, 8, ... (the
  // particle count changes at no other step), the block still splits and merges completely,
  // each stage conserving mass and momentum, and moves as one.
  const Dimension dim{2};
  auto block =
      crossing_block(dim, 10, RefinementZone::box({0.3, 0, -1}, {0.5, 0, 1}, 0.01, kBlockL));
  // crossing_block builds with the default interval; the same block with 4.
  const Particles start = block->particles();
  SolverParams prm = block->params();
  prm.refinement_interval = 4;
  GhostCells none;
  none.dim = dim;
  Solver solver(prm, start, {}, none);
  const Totals t0 = totals(solver.particles(), dim);
  double dv = 0;
  int changed_off_interval = 0, changed = 0;
  while (solver.time() < 0.6) {
    const std::int64_t step = solver.steps();
    const auto before = solver.refinement_counts();
    solver.step();
    const auto after = solver.refinement_counts();
    if (after.splits + after.merges != before.splits + before.merges) {
      ++changed;
      changed_off_interval += step % 4 != 0;
    }
    const auto& q = solver.particles();
    for (std::size_t i = 0; i < q.size(); ++i)
      dv = std::max(dv, std::hypot(q.vx[i] - kBlockU, q.vz[i]));
  }
  const auto& c = solver.refinement_counts();
  EXPECT_GT(changed, 0);
  EXPECT_EQ(changed_off_interval, 0);
  EXPECT_EQ(c.splits, 100);
  EXPECT_EQ(c.merges, 100);
  const auto& q = solver.particles();
  ASSERT_EQ(q.size(), 100u);
  const Totals t1 = totals(q, dim);
  EXPECT_NEAR(t1.mass / t0.mass, 1.0, 1e-14);
  EXPECT_NEAR(t1.px / t0.px, 1.0, 1e-14);
  EXPECT_LT(dv, 1e-9);
}

TEST(ParticleRefinement, TheStepIsTheFinestSpacingPresent) {
  // A zone's level sets the time step only once a particle has it: the crossing block, still
  // all coarse (20 mm) before the zone, steps at the coarse CFL limit; once its first particles
  // split (10 mm) the step halves (c = 10 m/s dominates |v| = 1 m/s; no viscosity limit here).
  const Dimension dim{2};
  auto block =
      crossing_block(dim, 10, RefinementZone::box({0.3, 0, -1}, {0.5, 0, 1}, 0.01, kBlockL));
  Solver& solver = *block;
  const double coarse = solver.stable_dt();
  const double cfl = solver.params().cfl, c = solver.params().sound_speed;
  EXPECT_NEAR(coarse, cfl * kBlockL / (c + kBlockU), 1e-12 * coarse);
  while (solver.refinement_counts().splits == 0) solver.step();
  EXPECT_NEAR(solver.stable_dt() / coarse, 0.5, 0.01);
}

TEST(ParticleRefinement, AZoneFollowsABodyIn3D) {
  // A zone of 10 mm within 30 mm of a 3D plate of hexahedra (12 x 60 x 40 mm, the dam-break
  // plate's shape) in a 20 mm lattice: the stage splits exactly the particles within the
  // distance of the plate's cells (centre less half the cell, brute force), the bounding-box
  // cull and the buckets included.
  const Dimension dim{3};
  const double L = 0.02, s = 0.01, d = 0.03;
  Particles p;
  for (int a = 0; a < 12; ++a)
    for (int b = 0; b < 8; ++b)
      for (int c = 0; c < 8; ++c) p.add((a + 0.5) * L, (b + 0.5) * L, (c + 0.5) * L, L);
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, 0};
  RefinementZone z;
  z.spacing = s, z.band = L, z.body = "plate", z.distance = d;
  prm.refinement_zones.push_back(z);
  GhostCells none;
  none.dim = dim;
  Solver solver(prm, p, {}, none);
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra({0.117, 0.05, 0.0}, {0.012, 0.06, 0.04}, {3, 15, 10}, nodes, hexes);
  const int b = solver.add_hex_body("plate", false, nodes, hexes);
  const auto distance = [&](double x, double y, double zz) {
    const auto& c = solver.cells();
    double best = 1e300;
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.wall[k] == solver.body_wall(b))
        best = std::min(best, std::sqrt((c.x[k] - x) * (c.x[k] - x) + (c.y[k] - y) * (c.y[k] - y) +
                                        (c.z[k] - zz) * (c.z[k] - zz)) -
                                  0.5 * c.l[k]);
    return best;
  };
  std::int64_t expect_splits = 0;
  for (std::size_t i = 0; i < p.size(); ++i) expect_splits += distance(p.x[i], p.y[i], p.z[i]) <= d;
  const auto c = solver.refinement_stage();
  EXPECT_EQ(c.splits, expect_splits);
  EXPECT_GT(c.splits, 20);
  EXPECT_LT(c.splits, static_cast<std::int64_t>(p.size()) / 2);
  const auto& q = solver.particles();
  for (std::size_t i = 0; i < q.size(); ++i)
    if (q.level[i] == 1) {
      EXPECT_GT(distance(q.x[i], q.y[i], q.z[i]), d) << i;
    }
}

TEST(ParticleRefinement, TheListsAfterAStageHoldEveryPair) {
  // Lists built, then a stage that splits particles in the middle of a coarse patch (new rows,
  // children within the old skin of where their parents were): every pair within
  // k max(l_i, l_j) must be in the fluid list the next step reads (update_lists: what step()
  // calls), against a brute-force search.
  const Dimension dim{2};
  const double L = 0.02, s = 0.01;
  Particles p;
  for (int a = -5; a <= 5; ++a)
    for (int c = -5; c <= 5; ++c) p.add(a * L, 0, c * L, L);
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, 0};
  prm.refinement_zones.push_back(RefinementZone::box({-0.03, 0, -0.03}, {0.03, 0, 0.03}, s, L));
  GhostCells none;
  none.dim = dim;
  Solver solver(prm, p, {}, none);
  solver.compute_number_density();  // the lists, before any split
  const auto c = solver.refinement_stage();
  ASSERT_EQ(c.splits, 9);  // the 3 x 3 parents with centres in the box
  solver.update_lists();
  const auto& q = solver.particles();
  const auto& ff = solver.fluid_list();
  ASSERT_EQ(ff.start.size(), q.size() + 1);
  const double k = solver.params().radius_factor;
  std::size_t missing = 0, pairs = 0;
  for (std::size_t i = 0; i < q.size(); ++i)
    for (std::size_t j = 0; j < q.size(); ++j) {
      if (i == j) continue;
      const double dx = q.x[j] - q.x[i], dz = q.z[j] - q.z[i];
      const double cut = k * std::max(q.l[i], q.l[j]);
      if (dx * dx + dz * dz >= cut * cut) continue;
      ++pairs;
      bool found = false;
      for (auto e = ff.start[i]; e < ff.start[i + 1]; ++e)
        found = found || ff.idx[e] == static_cast<std::int32_t>(j);
      missing += !found;
    }
  EXPECT_GT(pairs, 0u);
  EXPECT_EQ(missing, 0u);
}

TEST(ParticleRefinement, AZoneFollowsAMovingBody) {
  // A zone of 10 mm within 50 mm of a moving body (a 2D box of unit-depth hexahedra, the coupling
  // API's kind of body) over a 20 mm lattice: the stage splits exactly the particles within the
  // distance of the body's cells (centre less half the cell), none other; with the body moved
  // on, the particles at its new place split and those it left (beyond distance + band) merge
  // back into their parents; mass and momentum are kept. A zone that names no body of the run
  // stops the stage with the name.
  const Dimension dim{2};
  const double L = 0.02, s = 0.01, d = 0.05, band = 0.02;
  Particles p;
  for (int a = 0; a < 30; ++a)
    for (int c = 0; c < 30; ++c) {
      p.add((a + 0.5) * L, 0, (c + 0.5) * L, L);
      p.vx.back() = 0.1 * c;
    }
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, 0};
  RefinementZone z;
  z.spacing = s, z.band = band, z.body = "paddle", z.distance = d;
  prm.refinement_zones.push_back(z);
  GhostCells none;
  none.dim = dim;
  Solver solver(prm, p, {}, none);
  std::vector<double> nodes;
  std::vector<std::uint32_t> hexes;
  box_hexahedra({0.1, -0.5, 0.2}, {0.04, 1.0, 0.2}, {2, 1, 10}, nodes, hexes);
  const int b = solver.add_hex_body("paddle", false, nodes, hexes);
  // The distance of a point to the body, as the zone measures it.
  const auto distance = [&](double x, double zz) {
    const auto& c = solver.cells();
    double best = 1e300;
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.wall[k] == solver.body_wall(b))
        best = std::min(best, std::hypot(c.x[k] - x, c.z[k] - zz) - 0.5 * c.l[k]);
    return best;
  };
  const Totals t0 = totals(solver.particles(), dim);
  std::int64_t expect_splits = 0;
  for (std::size_t i = 0; i < p.size(); ++i) expect_splits += distance(p.x[i], p.z[i]) <= d;
  auto c = solver.refinement_stage();
  EXPECT_EQ(c.splits, expect_splits);
  EXPECT_GT(c.splits, 0);
  const auto& q = solver.particles();
  for (std::size_t i = 0; i < q.size(); ++i)
    if (q.level[i] == 1) {
      EXPECT_GT(distance(q.x[i], q.z[i]), d) << i;
    }
  // Move the body 0.3 m on.
  std::vector<double> moved = nodes, v(nodes.size(), 0.0);
  for (std::size_t k = 0; k < moved.size(); k += 3) moved[k] += 0.3;
  solver.set_body_state(b, moved, v);
  c = solver.refinement_stage();
  EXPECT_EQ(c.merges, expect_splits);  // every family it left merges back
  EXPECT_GT(c.splits, 0);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double di = distance(q.x[i], q.z[i]);
    if (q.level[i] == 1) {
      EXPECT_GT(di, d) << i;
    } else {
      EXPECT_LE(di, d + 0.5 * L) << i;  // a child of a parent within d
    }
  }
  const Totals t1 = totals(q, dim);
  EXPECT_NEAR(t1.mass / t0.mass, 1.0, 1e-14);
  EXPECT_NEAR(t1.px / t0.px, 1.0, 1e-14);
  // A zone that follows a body the run does not have.
  SolverParams other = prm;
  other.refinement_zones[0].body = "plate";
  Solver lost(other, p, {}, none);
  lost.add_hex_body("paddle", false, nodes, hexes);
  try {
    lost.refinement_stage();
    ADD_FAILURE() << "no error";
  } catch (const fsi::RunError& e) {
    EXPECT_NE(std::string(e.what()).find("'plate'"), std::string::npos) << e.what();
  }
}

TEST(ParticleRefinement, DISABLED_SummationDensityBlockStudy) {
  // The crossing block with the seed's summation density (Eq. 16, P from n*/n0): a study, not run
  // by ctest (--gtest_also_run_disabled_tests). The coarse particles next to the first children
  // see them through Eq. 13 (n + 1.8 % in 2D, ChildrenOfALatticeHaveTheFineN0), i.e. a pressure
  // c^2 rho 0.018 that the free block has nothing to balance: it prints what that does.
  const Dimension dim{2};
  const double L = 0.02, s = 0.01, U = 1.0;
  Particles p;
  for (int a = 0; a < 10; ++a)
    for (int c = 0; c < 10; ++c) {
      p.add((a + 0.5) * L, 0, (c + 0.5) * L, L);
      p.vx.back() = U;
    }
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, 0};
  prm.sound_speed = 10.0;
  prm.refinement_zones.push_back(RefinementZone::box({0.3, 0, -1}, {0.5, 0, 1}, s, L));
  GhostCells none;
  none.dim = dim;
  Solver solver(prm, p, {}, none);
  double dv = 0;
  while (solver.time() < 0.6) {
    solver.step();
    const auto& q = solver.particles();
    for (std::size_t i = 0; i < q.size(); ++i) dv = std::max(dv, std::hypot(q.vx[i] - U, q.vz[i]));
  }
  const auto& c = solver.refinement_counts();
  std::printf(
      "summation block: %lld splits, %lld merges, now %zu particles, max |v - U| %.2f m/s\n",
      static_cast<long long>(c.splits), static_cast<long long>(c.merges), solver.particles().size(),
      dv);
}

TEST(ParticleRefinement, ACheckpointWithAChangedParticleCountRestartsBitForBit) {
  // The crossing block of the test above, saved half way through the zone (more particles than
  // the case has, some merged back already), restored into a solver built from the case, and
  // both stepped on: the same particles, bit for bit (issue 18's checkpoint, with the home
  // levels and the next id of the refinement stage).
  const Dimension dim{2};
  const double L = 0.02, s = 0.01;
  Particles p;
  for (int a = 0; a < 10; ++a)
    for (int c = 0; c < 10; ++c) {
      p.add((a + 0.5) * L, 0, (c + 0.5) * L, L);
      p.vx.back() = 1.0;
    }
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, -9.8};  // gravity too: the children's hydrostatic correction
  prm.sound_speed = 10.0;
  prm.density_model = SolverParams::DensityModel::Continuity;
  prm.refinement_zones.push_back(RefinementZone::box({0.3, 0, -1}, {0.5, 0, 1}, s, L));
  GhostCells none;
  none.dim = dim;
  Solver a(prm, p, {}, none);
  while (a.time() < 0.4) a.step();
  ASSERT_GT(a.refinement_counts().merges, 0);
  ASSERT_NE(a.particles().size(), p.size());
  fsi::State st;
  a.save_state(st);
  Solver b(prm, p, {}, none);
  b.load_state(st);
  ASSERT_EQ(b.particles().size(), a.particles().size());
  for (int k = 0; k < 300; ++k) {
    a.step();
    b.step();
  }
  const auto &qa = a.particles(), &qb = b.particles();
  ASSERT_EQ(qa.size(), qb.size());
  EXPECT_EQ(a.refinement_counts().splits, b.refinement_counts().splits);
  EXPECT_EQ(a.refinement_counts().merges, b.refinement_counts().merges);
  for (std::size_t i = 0; i < qa.size(); ++i) {
    ASSERT_EQ(qa.id[i], qb.id[i]);
    EXPECT_EQ(qa.x[i], qb.x[i]);
    EXPECT_EQ(qa.z[i], qb.z[i]);
    EXPECT_EQ(qa.vx[i], qb.vx[i]);
    EXPECT_EQ(qa.rho[i], qb.rho[i]);
    EXPECT_EQ(qa.home[i], qb.home[i]);
  }
  // Without zones a checkpoint of another particle count is still refused.
  SolverParams plain = prm;
  plain.refinement_zones.clear();
  Solver c(plain, p, {}, none);
  EXPECT_THROW(c.load_state(st), fsi::InputError);
}

TEST(ParticleRefinement, RefusesLevelsThatDoNotDivide) {
  // Solver: a level of 0.025 m is not a multiple of a zone's 0.01 m.
  const Dimension dim{2};
  Particles p;
  p.add(0, 0, 0, 0.025);
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, 0};
  prm.refinement_zones.push_back(RefinementZone::box({-1, 0, -1}, {1, 0, 1}, 0.01, 0.02));
  GhostCells none;
  none.dim = dim;
  EXPECT_THROW(Solver(prm, p, {}, none), std::invalid_argument);
}

TEST(ParticleRefinement, CaseKeysAreCheckedWithTheKeyNamed) {
  const std::string base = R"(
dimension = 2
end_time = 0.1
gravity = [0.0, -9.8]
[fluid]
sound_speed = 10.0
[[fluid.region]]
min = [0.0, 0.0]
max = [0.2, 0.2]
spacing = 0.02
[[fluid.wall]]
shape = "tank"
min = [0.0, 0.0]
max = [0.2, 0.3]
)";
  const auto error = [&](const std::string& zone) {
    try {
      const auto cf =
          fsi::CaseFile::parse(base + "[[fluid.refinement_zone]]\n" + zone, "zone.toml");
      build_scene(cf);
      cf.check_all_used();
    } catch (const fsi::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string ok = error("min = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.01\n");
  EXPECT_EQ(ok, "");
  const auto expect_key = [&](const std::string& zone, const std::string& key) {
    const std::string e = error(zone);
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;  // one line
  };
  expect_key("min = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.015\n",
             "fluid.refinement_zone[0].spacing");  // 0.02 / 0.015 is not an integer
  expect_key("min = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.02\n",
             "fluid.refinement_zone[0].spacing");  // not finer than the regions
  expect_key("min = [0.05, 0.05]\nmax = [0.04, 0.15]\nspacing = 0.01\n",
             "fluid.refinement_zone[0].max");
  expect_key("min = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.01\nband = -0.01\n",
             "fluid.refinement_zone[0].band");
  expect_key("min = [0.05, 0.05]\nmax = [0.15, 0.15]\n", "fluid.refinement_zone[0].spacing");
  // The stage's interval: a whole number of steps, at least 1.
  for (const char* bad : {"0", "-2", "1.5"}) {
    std::string e;
    try {
      std::string text = base;
      text.replace(text.find("sound_speed"), 0, std::string("refinement_interval = ") + bad + "\n");
      const auto cf = fsi::CaseFile::parse(
          text +
              "[[fluid.refinement_zone]]\nmin = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.01\n",
          "zone.toml");
      build_scene(cf);
      cf.check_all_used();
    } catch (const fsi::InputError& x) {
      e = x.what();
    }
    EXPECT_NE(e.find("fluid.refinement_interval"), std::string::npos) << bad << ": " << e;
  }
  // A zone that would hold more children than memory allows (1e8 here) is refused up front.
  expect_key("min = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.00001\n",
             "fluid.refinement_zone[0].spacing");
  expect_key("min = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.01\nspacin = 2\n", "spacin");
  expect_key("min = [0.05, 0.05]\nmax = [0.15, 0.15]\nspacing = 0.01\ndistance = 0.05\n",
             "fluid.refinement_zone[0].distance");  // distance is for body zones
  // Zones that follow a body: a moving wall's name (or "structure"), a distance.
  const std::string paddle = R"(
[[fluid.wall]]
name = "paddle"
shape = "box"
min = [0.05, 0.22]
max = [0.1, 0.26]
motion = "translate"
velocity = [0.1, 0.0]
)";
  const auto body_error = [&](const std::string& zone) {
    try {
      const auto cf =
          fsi::CaseFile::parse(base + paddle + "[[fluid.refinement_zone]]\n" + zone, "zone.toml");
      Scene sc = build_scene(cf);
      cf.check_all_used();
      EXPECT_EQ(sc.solver->params().refinement_zones.at(0).body, "paddle");
      sc.solver->step();  // the stage finds the body
      EXPECT_GT(sc.solver->refinement_counts().splits, 0);
    } catch (const fsi::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(body_error("body = \"paddle\"\ndistance = 0.05\nspacing = 0.01\n"), "");
  const auto expect_body_key = [&](const std::string& zone, const std::string& key) {
    const std::string e = body_error(zone);
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  };
  expect_body_key("body = \"plate\"\ndistance = 0.05\nspacing = 0.01\n",
                  "fluid.refinement_zone[0].body");
  expect_body_key("body = \"paddle\"\nspacing = 0.01\n", "fluid.refinement_zone[0].distance");
  expect_body_key("body = \"paddle\"\ndistance = 0.05\nmin = [0.0, 0.0]\nspacing = 0.01\n",
                  "fluid.refinement_zone[0].body");
}
