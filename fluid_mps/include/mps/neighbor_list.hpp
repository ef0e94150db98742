// Candidate-pair lists (the improved bucket sort of section 3.2, Eq. 24-25), built once per step
// and reused by every pass (viscosity, number density, pressure gradient).
//
// A pair (i, j) is a candidate when r_ij < k max(l_i, l_j) + skin. The list is stored for both
// directions in compressed rows (gather form: particle i reads row i and writes only its own
// values). The skin lets the list built at x^n serve the passes at the predicted positions x*; the
// solver checks that no particle moved more than skin/2 and rebuilds otherwise, so the list always
// holds every pair within k max(l_i, l_j) (tested against brute force).
#pragma once

#include <cstdint>
#include <vector>

#include "mps/point_grid.hpp"

namespace mps {

struct NeighborList {
  std::vector<std::int64_t> start;  // size n + 1
  std::vector<std::int32_t> idx;
  std::size_t pairs() const { return idx.size(); }
  /// Per-thread row buffers of build_candidates, kept between builds so that a rebuild does not
  /// reallocate (and page-fault) them every time; not part of the list.
  std::vector<std::vector<std::int32_t>> scratch;
};

/// Points grouped into size classes (spacings within 20 % of each other: the resolution levels of
/// the fluid, or ghost cells of similar size), each class with its own bucket grid of cell size
/// k * (largest spacing of the class) + skin.
class LevelGrids {
 public:
  void build(const double* x, const double* y, const double* z, const double* l, std::size_t n,
             double k, double skin);
  std::size_t levels() const { return grids_.size(); }
  const PointGrid& grid(std::size_t c) const { return grids_[c]; }
  double max_spacing(std::size_t c) const { return lmax_[c]; }

 private:
  std::vector<PointGrid> grids_;
  std::vector<double> lmax_;
  std::vector<double> sorted_;                      // scratch: the sorted spacings
  std::vector<std::vector<std::int32_t>> members_;  // scratch: the points of each class
};

/// One set of target points for build_candidates: its bucket grids, its coordinates and spacings
/// (indexed by the grids' local indices) and the offset that turns a local index into the index
/// stored in the list. Several sets can share one index space (the solver's static and moving
/// wall points: the static ones are gridded once, the moving ones on every rebuild).
struct CandidateTargets {
  const LevelGrids* grids = nullptr;
  const double *x = nullptr, *y = nullptr, *z = nullptr, *l = nullptr;
  std::int32_t offset = 0;
};

/// Builds the candidate list between "query" points (qx, qy, qz with spacing ql) and "target"
/// points (tx, ty, tz, tl) held in `grids`: j is a candidate of i when
/// |x_j - x_i| < k max(l_i, l_j) + skin. `exclude_self`: skip j == i (fluid-fluid lists).
/// OpenMP-parallel over query points.
void build_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                      std::size_t nq, const double* tx, const double* ty, const double* tz,
                      const double* tl, const LevelGrids& grids, double k, double skin,
                      bool exclude_self, NeighborList& out);

/// General form: query i searches the target sets sets[group[i]] one after the other (group ==
/// nullptr: every query searches sets[0]) and stores offset + local index of each candidate; the
/// same criterion. `exclude_self`: skip a target whose stored index equals i. Rows come out in
/// the order of the sets, then of the grids' classes and cells (the passes sum in this order).
void build_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                      std::size_t nq, const std::int32_t* group,
                      const std::vector<std::vector<CandidateTargets>>& sets, double k, double skin,
                      bool exclude_self, NeighborList& out);

/// The same pairs by an O(n^2) search with the same criterion, for tests.
void brute_force_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                            std::size_t nq, const double* tx, const double* ty, const double* tz,
                            const double* tl, std::size_t nt, double k, double skin,
                            bool exclude_self, NeighborList& out);

}  // namespace mps
