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
#include <string>
#include <vector>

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
  /// Refinement zones: the stage splits and merges owned particles only, so it drops the halo
  /// first (rows [0, owned()) stay) and redistributes after (every row is then this rank's,
  /// some of them maybe another rank's slab's). Both collective.
  virtual void drop_halo(Solver& s) = 0;
  virtual void redistribute(Solver& s) = 0;
  /// Moves the rows flagged in `move` (of rows [0, owned()), the halo dropped) to the first
  /// rank, appended there in id order. Collective; the first rank is the one that returns true.
  virtual bool move_to_first(Solver& s, const std::vector<std::uint8_t>& move) = 0;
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
