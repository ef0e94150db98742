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
};

/// Builds the candidate list between "query" points (qx, qy, qz with spacing ql) and "target"
/// points (tx, ty, tz, tl) held in `grids`: j is a candidate of i when
/// |x_j - x_i| < k max(l_i, l_j) + skin. `exclude_self`: skip j == i (fluid-fluid lists).
/// OpenMP-parallel over query points.
void build_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                      std::size_t nq, const double* tx, const double* ty, const double* tz,
                      const double* tl, const LevelGrids& grids, double k, double skin,
                      bool exclude_self, NeighborList& out);

/// The same pairs by an O(n^2) search with the same criterion, for tests.
void brute_force_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                            std::size_t nq, const double* tx, const double* ty, const double* tz,
                            const double* tl, std::size_t nt, double k, double skin,
                            bool exclude_self, NeighborList& out);

}  // namespace mps
