// The bucket search (section 3.2, Eq. 24-25) returns exactly the pairs of a brute-force search.
#include "mps/neighbor_list.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace mps;

namespace {
std::vector<std::vector<std::int32_t>> rows(const NeighborList& nl) {
  std::vector<std::vector<std::int32_t>> r(nl.start.size() - 1);
  for (std::size_t i = 0; i + 1 < nl.start.size(); ++i) {
    r[i].assign(nl.idx.begin() + nl.start[i], nl.idx.begin() + nl.start[i + 1]);
    std::sort(r[i].begin(), r[i].end());
  }
  return r;
}
}  // namespace

TEST(NeighborList, EqualsBruteForceOnRandomThreeLevelClouds) {
  std::mt19937 rng(42);
  const double spacings[3] = {0.01, 0.015, 0.03};
  for (int trial = 0; trial < 4; ++trial) {
    std::uniform_real_distribution<double> u(0.0, 0.25), pick(0.0, 3.0);
    const std::size_t n = 3000;
    std::vector<double> x(n), y(n), z(n), l(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = u(rng), y[i] = u(rng), z[i] = 0.4 * u(rng);
      l[i] = spacings[std::min(2, static_cast<int>(pick(rng)))];
    }
    const double k = 2.9, skin = trial * 0.001;
    LevelGrids grids;
    grids.build(x.data(), y.data(), z.data(), l.data(), n, k, skin);
    ASSERT_EQ(grids.levels(), 3u);
    NeighborList a, b;
    build_candidates(x.data(), y.data(), z.data(), l.data(), n, x.data(), y.data(), z.data(),
                     l.data(), grids, k, skin, true, a);
    brute_force_candidates(x.data(), y.data(), z.data(), l.data(), n, x.data(), y.data(), z.data(),
                           l.data(), n, k, skin, true, b);
    ASSERT_EQ(a.pairs(), b.pairs());
    EXPECT_EQ(rows(a), rows(b));
    // Symmetric: one list serves both directions (GUIDE section 2).
    const auto r = rows(a);
    for (std::size_t i = 0; i < n; i += 97)
      for (auto j : r[i]) EXPECT_TRUE(std::binary_search(r[j].begin(), r[j].end(), (int)i));
  }
}

TEST(NeighborList, QueriesAgainstCellsOfAnotherSet) {
  // Particles against ghost cells of varied sizes (hexahedra of a deforming body).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.2), s(0.008, 0.025);
  const std::size_t nq = 800, nt = 1500;
  std::vector<double> qx(nq), qy(nq), qz(nq), ql(nq), tx(nt), ty(nt), tz(nt), tl(nt);
  for (std::size_t i = 0; i < nq; ++i)
    qx[i] = u(rng), qy[i] = u(rng), qz[i] = u(rng), ql[i] = s(rng);
  for (std::size_t i = 0; i < nt; ++i)
    tx[i] = u(rng), ty[i] = u(rng), tz[i] = u(rng), tl[i] = s(rng);
  LevelGrids grids;
  grids.build(tx.data(), ty.data(), tz.data(), tl.data(), nt, 2.9, 0.0);
  NeighborList a, b;
  build_candidates(qx.data(), qy.data(), qz.data(), ql.data(), nq, tx.data(), ty.data(), tz.data(),
                   tl.data(), grids, 2.9, 0.0, false, a);
  brute_force_candidates(qx.data(), qy.data(), qz.data(), ql.data(), nq, tx.data(), ty.data(),
                         tz.data(), tl.data(), nt, 2.9, 0.0, false, b);
  EXPECT_EQ(rows(a), rows(b));
}

TEST(NeighborList, GroupedQueriesAgainstTwoGriddedSetsEqualBruteForce) {
  // The solver's wall search: one index space holding, per query group, a large set gridded
  // once and a small set gridded again after it moved; each query searches its group's sets.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 0.2), s(0.008, 0.025);
  const std::size_t nq = 600, nt = 2000;
  std::vector<double> qx(nq), qy(nq), qz(nq), ql(nq), tx(nt), ty(nt), tz(nt), tl(nt);
  std::vector<std::int32_t> group(nq);
  for (std::size_t i = 0; i < nq; ++i)
    qx[i] = u(rng), qy[i] = u(rng), qz[i] = u(rng), ql[i] = s(rng), group[i] = i % 2;
  for (std::size_t i = 0; i < nt; ++i)
    tx[i] = u(rng), ty[i] = u(rng), tz[i] = u(rng), tl[i] = s(rng);
  // Group 0 sees targets [0, 700) + [1500, 1700), group 1 [700, 1500) + [1700, 2000).
  const std::size_t bounds[2][2][2] = {{{0, 700}, {1500, 1700}}, {{700, 1500}, {1700, 2000}}};
  std::vector<LevelGrids> grids(4);
  std::vector<std::vector<CandidateTargets>> sets(2);
  for (int g = 0; g < 2; ++g)
    for (int h = 0; h < 2; ++h) {
      const std::size_t b = bounds[g][h][0], n = bounds[g][h][1] - b;
      grids[2 * g + h].build(tx.data() + b, ty.data() + b, tz.data() + b, tl.data() + b, n, 2.9,
                             0.002);
      sets[g].push_back({&grids[2 * g + h], tx.data() + b, ty.data() + b, tz.data() + b,
                         tl.data() + b, static_cast<std::int32_t>(b)});
    }
  NeighborList a;
  for (int rebuild = 0; rebuild < 2; ++rebuild)  // a rebuild into the same list reuses it
    build_candidates(qx.data(), qy.data(), qz.data(), ql.data(), nq, group.data(), sets, 2.9, 0.002,
                     false, a);
  NeighborList b;
  brute_force_candidates(qx.data(), qy.data(), qz.data(), ql.data(), nq, tx.data(), ty.data(),
                         tz.data(), tl.data(), nt, 2.9, 0.002, false, b);
  auto expected = rows(b);
  for (std::size_t i = 0; i < nq; ++i) {
    auto& r = expected[i];
    r.erase(std::remove_if(r.begin(), r.end(),
                           [&](std::int32_t j) {
                             const std::size_t g = group[i];
                             const auto in = [&](int h) {
                               return static_cast<std::size_t>(j) >= bounds[g][h][0] &&
                                      static_cast<std::size_t>(j) < bounds[g][h][1];
                             };
                             return !in(0) && !in(1);
                           }),
            r.end());
  }
  EXPECT_EQ(rows(a), expected);
  std::size_t pairs = 0;
  for (const auto& r : expected) pairs += r.size();
  EXPECT_GT(pairs, nq);  // the test sees candidates at all
}
