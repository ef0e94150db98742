// fluid_mps on several MPI ranks (domain.hpp): slabs along one axis, cut where the particles'
// measured pair cost balances, a halo of copies, migration of the particles that cross.
//
// - The slabs: along the longest axis of the water's bounding box; the cuts are the quantiles
//   of each particle's cost, its candidate-list rows (fluid and wall pairs) of the last build,
//   so that a multi-resolution scene, whose fine particles have (l_c / l_f)^d times the pairs
//   per volume, balances its work rather than its particle count. Cuts are kept while the
//   ranks' costs stay within `imbalance` of their mean, and drawn again when they do not.
// - The halo: every particle within h = k l_max + margin of another rank's slab is copied
//   there. Between two distributions no particle moves more than margin / 2 (checked at every
//   step: a distribution follows when the largest displacement since the last one, plus two
//   steps' travel bound 2 cfl l_min, reaches margin / 2), so every pair within k max(l_i, l_j)
//   of an owned particle has both members on that rank, and the solver's own candidate lists
//   stay exact on each rank.
// - Ghost cells and bodies are on every rank (the walls are small beside the water); each
//   cell's Eq. 41 force is the sum over the ranks of their owned particles' reactions.
// - Output: gather() collects every rank's owned particles (in rank order) into rank 0's
//   solver for the frames, probes and summary, and restore() puts rank 0's own rows back.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <vector>

#include "mps/domain.hpp"
#include "mps/particles.hpp"

namespace mps {

class Solver;

struct MpiDomainOptions {
  /// Halo margin beyond k l_max, in units of the finest spacing: the larger, the rarer the
  /// distributions and the larger the halo.
  double margin = 2.0;
  /// Redraw the cuts when the largest rank cost exceeds the mean by this fraction.
  double imbalance = 0.05;
};

class MpiDomain final : public Domain {
 public:
  /// Every rank has built the whole scene into `s` (the same particles in the same order):
  /// keeps this rank's slab and its halo, and attaches itself to `s`.
  MpiDomain(MPI_Comm comm, Solver& s, MpiDomainOptions opt = {});
  ~MpiDomain() override;
  MpiDomain(const MpiDomain&) = delete;
  MpiDomain& operator=(const MpiDomain&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  MPI_Comm comm() const { return comm_; }

  std::size_t owned() const override { return owned_; }
  void before_step(Solver& s) override;
  Particles copy_to_first(const Particles& p, const std::vector<std::uint8_t>& flags) override;
  std::vector<std::int64_t> share_ids(std::vector<std::int64_t> ids) override;
  bool first() const override { return rank_ == 0; }
  void redistribute(Solver& s) override;
  long long exclusive_prefix(long long v, long long& total) override;
  void refresh(Solver& s, HaloStage stage) override;
  double global_min(double v) override;
  void global_sum(std::vector<double>& v) override;
  bool any(bool b) override;
  void agree(const std::string& error) override;

  /// Collective: rank 0's solver holds every rank's owned particles (its own first, then the
  /// others' in rank order) until restore(); the other ranks' solvers are untouched.
  void gather(Solver& s);
  void restore(Solver& s);
  /// Collective: `v` of every rank, on rank 0 (empty elsewhere).
  std::vector<double> gather_values(double v) const;

  // ---- figures (this rank) ----
  std::size_t halo_rows() const { return halo_; }
  std::int64_t distributions() const { return distributions_; }
  std::int64_t rebalances() const { return rebalances_; }
  std::int64_t migrated() const { return migrated_; }
  /// Seconds in distributions and in halo refreshes.
  double distribute_seconds() const { return distribute_s_; }
  double refresh_seconds() const { return refresh_s_; }
  int axis() const { return axis_; }
  const std::vector<double>& cuts() const { return cuts_; }

 private:
  void distribute(Solver& s, bool first);
  void draw_cuts(const Particles& p, const std::vector<double>& cost);
  int slab_of(double coordinate) const;
  double coordinate(const Particles& p, std::size_t i) const;

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  MpiDomainOptions opt_;
  int axis_ = 0;
  std::vector<double> cuts_;  // size_ - 1 interior cuts along axis_, increasing
  double halo_width_ = 0.0, margin_ = 0.0, step_bound_ = 0.0;
  std::size_t owned_ = 0, halo_ = 0;
  std::vector<std::vector<std::int32_t>> send_rows_;  // per rank: owned rows copied there
  std::vector<int> recv_count_, recv_first_;          // per rank: its halo rows here
  std::vector<double> x0_, y0_, z0_;                  // owned positions at the distribution
  std::vector<double> xp_, yp_, zp_;                  // owned positions at the last step's start
  double last_step_ = 0.0;                            // largest move of the last step (m)
  Particles saved_;                                   // rank 0's rows while gathered
  bool gathered_ = false;
  std::int64_t distributions_ = 0, rebalances_ = 0, migrated_ = 0;
  double distribute_s_ = 0.0, refresh_s_ = 0.0;
  std::vector<char> sbuf_, rbuf_;
};

}  // namespace mps
