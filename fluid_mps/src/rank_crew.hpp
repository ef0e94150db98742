// fluid_mps on several ranks: rank 0 runs the run loop of main.cc (case, output, probes,
// summary) and tells the other ranks, which hold the rest of the water (mpi_domain.hpp), what
// comes next: a step, a gather of every particle into rank 0 for output, the per-rank figures
// of the summary, the end. The other ranks only follow (follow()), so the run loop stays one.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "mps/mpi_domain.hpp"
#include "mps/scene.hpp"

namespace mps {

/// Per-rank figures for summary.json (on rank 0; one entry per rank).
struct RankFigures {
  std::vector<double> owned, halo, pair_evaluations, pass_s, refresh_s, distribute_s, cpu_s,
      distributions, migrated;
  std::vector<double> splits, merges, added;  // refinement zones: each rank's stages
};

class RankCrew {
 public:
  /// On every rank, once the domain holds the particles; cpu_seconds: this process's CPU time.
  RankCrew(MpiDomain& domain, Scene& scene, double (*cpu_seconds)())
      : d_(domain), scene_(scene), cpu_(cpu_seconds) {}
  /// Rank 0: ends the other ranks' follow() with the run's exit status (1 unless ok()).
  ~RankCrew();
  RankCrew(const RankCrew&) = delete;
  RankCrew& operator=(const RankCrew&) = delete;

  /// Ranks other than 0: do what rank 0 says until it says stop; returns the exit status.
  int follow();

  // ---- rank 0 ----
  /// Every rank takes the same step, with rank 0's state of every moving body (its prescribed
  /// motion, or the structure's interface that rank 0 received); returns dt.
  double step(double dt_limit = std::numeric_limits<double>::infinity());
  /// Every rank adds the body rank 0 added (a coupled run's structure, after the handshake), at
  /// rank 0's state, and evaluates the number density with it (frame 0).
  void add_body(int body, bool no_slip, const std::vector<std::uint32_t>& hexes);
  /// Runs fn with every rank's particles in rank 0's solver (MpiDomain::gather).
  template <class F>
  void gathered(F&& fn) {
    command(kGather, 0.0);
    d_.gather(*scene_.solver);
    try {
      fn();
    } catch (...) {
      d_.restore(*scene_.solver);
      throw;
    }
    d_.restore(*scene_.solver);
  }
  RankFigures figures();
  void ok() { status_ = 0; }

 private:
  enum : int { kStep = 1, kGather = 2, kFigures = 3, kExit = 4, kAddBody = 5 };
  void command(int what, double arg);
  RankFigures collect();
  /// Rank 0's vector v (sized there) on every rank.
  void share(std::vector<double>& v);
  void share(std::vector<std::uint32_t>& v);
  void share_bodies();  // every body's positions, velocities, accelerations from rank 0
  MpiDomain& d_;
  Scene& scene_;
  double (*cpu_)();
  int status_ = 1;
};

}  // namespace mps
