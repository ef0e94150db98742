// The fluid on several processes: the interface through which a Solver meets a spatial
// decomposition (mpi_domain.hpp implements it over MPI; a run on one process has none).
//
// Owner computes, halo copies: a rank's Solver holds its own particles in rows [0, owned()) and,
// after them, copies of the other ranks' particles within the halo width (k l_max plus a
// margin, mpi_domain.hpp). Only owned rows search for candidates: a halo row has an empty row
// in both candidate lists, so every pass runs over all rows without knowing about ranks, and
// passes through a halo row at once; its fields take the owner's values at the next refresh,
// before any owned row reads them. The Eq. 41 wall forces thus come from owned rows only, and
// are summed over the ranks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mps/particles.hpp"

namespace mps {

class Solver;

/// The points of a step (solver.hpp) after which the halo rows take their owners' values: the
/// fields that the next pass reads of a neighbour j.
enum class HaloStage {
  Predicted,  // after the predictor: x*, u* (the density pass reads x_j, u_j)
  Pressure,   // after the density pass: P, n*, the surface flag, rho, C_i (the gradient reads them)
  Corrected,  // after the corrector, before shifting (which reads x_j): x^{n+1}, u^{n+1}, rho
  Stepped,    // after shifting and collisions: x^{n+1}, u^{n+1}, rho (the next step reads them)
};

/// One per-particle array of the solver that a halo refresh copies: `bytes` per row.
struct HaloField {
  void* data;
  std::size_t bytes;
};

class Domain {
 public:
  virtual ~Domain() = default;
  /// Rows [0, owned()) of the solver's particles are this rank's; the rest are halo copies.
  virtual std::size_t owned() const = 0;
  /// At the start of every step: migrates particles that crossed into another rank's part and
  /// rebuilds the halo when a particle may have moved far enough for a pair to be missed (then
  /// calls Solver::particles_replaced()). Collective.
  virtual void before_step(Solver& s) = 0;
  /// Refinement zones (Solver::refinement_stage_on_ranks): copies of the rows flagged in `flags`
  /// on the first rank (its own first, then every other rank's in rank order; empty elsewhere);
  /// the first rank's `ids` on every rank; whether this is the first rank; and, once the caller
  /// has changed the rows (every row is then this rank's: no halo), a new distribution.
  /// Collective, all but first().
  virtual Particles copy_to_first(const Particles& p, const std::vector<std::uint8_t>& flags) = 0;
  virtual std::vector<std::int64_t> share_ids(std::vector<std::int64_t> ids) = 0;
  virtual bool first() const = 0;
  virtual void redistribute(Solver& s) = 0;
  /// The sum of `v` over the ranks before this one, and (total) over all: a refinement stage's
  /// new ids, numbered rank after rank, so that ids stay unique and compact (probes index by id).
  virtual long long exclusive_prefix(long long v, long long& total) = 0;
  /// Copies the owners' values of the stage's fields into the halo rows. Collective.
  virtual void refresh(Solver& s, HaloStage stage) = 0;
  /// Reductions over the ranks (collective).
  virtual double global_min(double v) = 0;
  virtual void global_sum(std::vector<double>& v) = 0;
  /// Whether `b` holds on any rank.
  virtual bool any(bool b) = 0;
  /// Collective: throws fsi::RunError on every rank when any rank's `error` is not empty (the
  /// first such rank's message, with its number), so that a NaN on one rank ends them all
  /// through the same error path.
  virtual void agree(const std::string& error) = 0;
};

}  // namespace mps
