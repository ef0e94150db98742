// fluid_mps on several MPI ranks (mpi_domain.hpp), in-process under mpirun -n 2 and -n 3
// (ctest: test_fluid_mpi_domain_2, _3): every rank steps its slab of the coarsened 3D dam break
// and, beside it, the whole scene alone, for reference.
//   - no particle lost or duplicated through migration: the owned rows over the ranks are the
//     scene's ids, each once, and the total mass is the scene's, every step;
//   - the decomposed run is the run alone up to the order of summation: the pair sums of a
//     particle visit its neighbours in another order (the rows are ordered per rank), which
//     changes results by round-off (1e-16 relative per step), and the flow amplifies it; 200
//     steps keep it below 1e-9 m (1e-7 of the spacing) for positions and 1e-9 relative for the
//     walls' Eq. 41 forces;
//   - a NaN on one rank stops every rank in the same step with the same error, naming the
//     (first) failing rank.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"
#include "mps/mpi_domain.hpp"
#include "mps/scene.hpp"
#include "mps/solver.hpp"

namespace {

int rank_of(MPI_Comm c) {
  int r = 0;
  MPI_Comm_rank(c, &r);
  return r;
}

mps::Scene dam_break() {
  const auto cf = fsi::CaseFile::load(
      std::string(FSI_SOURCE_DIR) + "/cases/dam_break/dam_break.toml", {"coarsen=2"});
  return mps::build_scene(cf);
}

double owned_mass(const mps::Solver& s) {
  double m = 0.0;
  const auto& p = s.particles();
  for (std::size_t i = 0; i < s.owned_rows(); ++i)
    m += s.params().dimension.mass(s.params().density, p.l[i]);
  return m;
}

}  // namespace

TEST(MpiDomain, MigrationNeitherLosesNorDuplicatesAParticle) {
  auto scene = dam_break();
  mps::Solver& s = *scene.solver;
  const std::size_t n = s.particles().size();
  const double mass = s.total_mass();
  mps::MpiDomain d(MPI_COMM_WORLD, s);
  for (int step = 0; step < 600; ++step) {
    s.step();
    long long own = static_cast<long long>(d.owned());
    MPI_Allreduce(MPI_IN_PLACE, &own, 1, MPI_LONG_LONG, MPI_SUM, d.comm());
    ASSERT_EQ(own, static_cast<long long>(n)) << "step " << step;
    double m = owned_mass(s);
    MPI_Allreduce(MPI_IN_PLACE, &m, 1, MPI_DOUBLE, MPI_SUM, d.comm());
    ASSERT_NEAR(m, mass, 1e-12 * mass) << "step " << step;
    if (step % 50 == 49) {  // every id once (gathered into rank 0)
      d.gather(s);
      if (d.rank() == 0) {  // no ASSERT between collectives: a rank leaving early would hang
        std::vector<std::int64_t> ids = s.particles().id;
        std::sort(ids.begin(), ids.end());
        bool each_once = ids.size() == n;
        for (std::size_t k = 0; each_once && k < n; ++k)
          each_once = ids[k] == static_cast<std::int64_t>(k);
        EXPECT_TRUE(each_once) << "step " << step;
      }
      d.restore(s);
    }
  }
  // The test crossed slabs: particles migrated and the halo was rebuilt.
  long long moved = d.migrated(), dist = d.distributions();
  MPI_Allreduce(MPI_IN_PLACE, &moved, 1, MPI_LONG_LONG, MPI_SUM, d.comm());
  MPI_Allreduce(MPI_IN_PLACE, &dist, 1, MPI_LONG_LONG, MPI_MAX, d.comm());
  EXPECT_GT(moved, 0);
  EXPECT_GT(dist, 2);
  EXPECT_GT(d.halo_rows(), 0u);
}

TEST(MpiDomain, TheDecomposedRunIsTheRunAloneUpToSummationOrder) {
  auto alone = dam_break();
  auto split = dam_break();
  mps::Solver& a = *alone.solver;
  mps::Solver& s = *split.solver;
  mps::MpiDomain d(MPI_COMM_WORLD, s);
  const int me = d.rank();
  for (int step = 0; step < 200; ++step) {
    a.step();
    s.step();
    // The same CFL minimum, up to the velocities' round-off (the same on every rank).
    EXPECT_NEAR(s.last_dt(), a.last_dt(), 1e-9 * a.last_dt()) << "step " << step;
  }
  // Wall forces (summed over the ranks on every rank).
  for (std::size_t w = 0; w < a.walls().size(); ++w) {
    const auto fa = a.wall_force(static_cast<int>(w)), fs = s.wall_force(static_cast<int>(w));
    const double scale = std::max(1.0, std::hypot(fa[0], fa[1], fa[2]));
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(fs[k], fa[k], 1e-9 * scale) << a.walls()[w].name << " component " << k;
  }
  d.gather(s);
  if (me == 0) {
    const auto& pa = a.particles();
    const auto& ps = s.particles();
    ASSERT_EQ(ps.size(), pa.size());
    std::map<std::int64_t, std::size_t> row;
    for (std::size_t i = 0; i < pa.size(); ++i) row[pa.id[i]] = i;
    double dx = 0.0, dv = 0.0, dp = 0.0, pmax = 0.0;
    for (std::size_t k = 0; k < ps.size(); ++k) {
      const std::size_t i = row.at(ps.id[k]);
      dx = std::max({dx, std::fabs(ps.x[k] - pa.x[i]), std::fabs(ps.z[k] - pa.z[i])});
      dv = std::max({dv, std::fabs(ps.vx[k] - pa.vx[i]), std::fabs(ps.vz[k] - pa.vz[i])});
      dp = std::max(dp, std::fabs(ps.p[k] - pa.p[i]));
      pmax = std::max(pmax, std::fabs(pa.p[i]));
    }
    std::printf("200 steps: max |dx| %.3g m, |dv| %.3g m/s, |dP| %.3g Pa (of %.3g)\n", dx, dv, dp,
                pmax);
    EXPECT_LT(dx, 1e-9);
    EXPECT_LT(dv, 1e-6);
    EXPECT_LT(dp, 1e-6 * pmax);
    EXPECT_GT(dx, 0.0) << "bit for bit: the test would not see a reduction-order change";
  }
  d.restore(s);
}

TEST(MpiDomain, ANanOnOneRankStopsEveryRankNamingIt) {
  auto scene = dam_break();
  mps::Solver& s = *scene.solver;
  mps::MpiDomain d(MPI_COMM_WORLD, s);
  for (int step = 0; step < 5; ++step) s.step();
  // The last rank's first particle: within a step its NaN reaches the neighbours' halo copies
  // on the next rank too, and the message is then the lowest failing rank's.
  if (d.rank() == d.size() - 1) s.particles().vx[0] = std::numeric_limits<double>::quiet_NaN();
  int caught = 0, length = 0;
  try {
    s.step();
  } catch (const fsi::RunError& e) {
    const std::string what = e.what();
    caught = 1;
    length = static_cast<int>(what.size());
    EXPECT_NE(what.find("non-finite"), std::string::npos) << what;
    EXPECT_NE(what.find(" of " + std::to_string(d.size()) + ")"), std::string::npos) << what;
  }
  // Every rank stopped at the same step, with the same message.
  int all[2] = {caught, -length}, any[2] = {caught, length};
  MPI_Allreduce(MPI_IN_PLACE, all, 2, MPI_INT, MPI_MIN, d.comm());
  MPI_Allreduce(MPI_IN_PLACE, any, 2, MPI_INT, MPI_MAX, d.comm());
  EXPECT_EQ(all[0], 1) << "a rank went on";
  EXPECT_EQ(-all[1], any[1]) << "the ranks' messages differ";
}

TEST(MpiDomain, AZoneSplitsAndMergesABlockOnEveryRank) {
  // Refinement zones on several ranks: a free 2D block of water (10 x 10 particles of 20 mm, no
  // walls, no gravity, the continuity density) translating at 1 m/s through a zone of 10 mm
  // (x in 0.3-0.5 m), as test_fluid_particle_refinement's block alone. Each rank splits and
  // merges its own particles; every step the ranks together hold the particles the run alone
  // holds, with the total mass and momentum to round-off and every id once; at the end every
  // particle is coarse again (100 splits, 100 merges over the ranks) and the block moves as one.
  using namespace mps;
  const Dimension dim{2};
  const double l = 0.02, u = 1.0;
  Particles p;
  for (int a = 0; a < 10; ++a)
    for (int c = 0; c < 10; ++c) {
      p.add((a + 0.5) * l, 0.0, (c + 0.5) * l, l);
      p.vx.back() = u;
    }
  SolverParams prm;
  prm.dimension = dim;
  prm.gravity = {0, 0, 0};
  prm.sound_speed = 10.0;
  prm.density_model = SolverParams::DensityModel::Continuity;
  prm.refinement_zones.push_back(RefinementZone::box({0.3, 0, -1}, {0.5, 0, 1}, 0.01, l));
  GhostCells none;
  none.dim = dim;
  Solver alone(prm, p, {}, none), s(prm, p, {}, none);
  MpiDomain d(MPI_COMM_WORLD, s);
  const auto sums = [&](const Solver& q, std::size_t rows) {
    std::array<double, 3> m{0, 0, 0};  // mass, x momentum, |v - U| max
    for (std::size_t i = 0; i < rows; ++i) {
      const double mi = dim.mass(1000.0, q.particles().l[i]);
      m[0] += mi, m[1] += mi * q.particles().vx[i];
      m[2] = std::max(m[2], std::hypot(q.particles().vx[i] - u, q.particles().vz[i]));
    }
    return m;
  };
  const auto m0 = sums(alone, alone.particles().size());
  int bad_count = 0, bad_ids = 0;
  double dm = 0.0, dp = 0.0, dv = 0.0;
  long long most = 0;
  while (alone.time() < 0.6) {
    alone.step();
    s.step();
    long long own = static_cast<long long>(d.owned());
    MPI_Allreduce(MPI_IN_PLACE, &own, 1, MPI_LONG_LONG, MPI_SUM, d.comm());
    most = std::max(most, own);
    bad_count += own != static_cast<long long>(alone.particles().size());
    auto m = sums(s, d.owned());
    MPI_Allreduce(MPI_IN_PLACE, m.data(), 2, MPI_DOUBLE, MPI_SUM, d.comm());
    MPI_Allreduce(MPI_IN_PLACE, &m[2], 1, MPI_DOUBLE, MPI_MAX, d.comm());
    dm = std::max(dm, std::fabs(m[0] / m0[0] - 1.0));
    dp = std::max(dp, std::fabs(m[1] / m0[1] - 1.0));
    dv = std::max(dv, m[2]);
    if (s.steps() % 20 == 0) {
      d.gather(s);
      if (d.rank() == 0) {
        std::vector<std::int64_t> ids = s.particles().id;
        std::sort(ids.begin(), ids.end());
        bad_ids += std::adjacent_find(ids.begin(), ids.end()) != ids.end();
      }
      d.restore(s);
    }
  }
  long long counts[2] = {s.refinement_counts().splits, s.refinement_counts().merges};
  MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_LONG_LONG, MPI_SUM, d.comm());
  if (d.rank() == 0)
    std::printf("block: up to %lld particles, mass %.2g, momentum %.2g, |v - U| %.2g\n", most, dm,
                dp, dv);
  EXPECT_EQ(bad_count, 0) << "steps where the ranks held another count than the run alone";
  EXPECT_EQ(bad_ids, 0) << "an id held twice";
  EXPECT_EQ(most, 400);  // every parent split into 4 at once
  EXPECT_EQ(counts[0], 100);
  EXPECT_EQ(counts[1], 100);
  EXPECT_LT(dm, 1e-14);
  EXPECT_LT(dp, 1e-13);
  EXPECT_LT(dv, 1e-9);
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  // Only rank 0 prints: the others' results enter through the collective assertions.
  if (rank_of(MPI_COMM_WORLD) != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int rc = RUN_ALL_TESTS();
  MPI_Allreduce(MPI_IN_PLACE, &rc, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return rc;
}
