// A uniform bucket grid over a set of points (section 3.2, "domain decomposition" and "particle
// positioning"): points are sorted into cubic cells of size h by a counting sort, so each cell's
// points are contiguous. The solver keeps one grid per resolution level with h sized for that
// level, which is exact and visits fewer non-neighbours than the seed's single grid of size k
// l_max.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace mps {

class PointGrid {
 public:
  /// Builds the grid over the points `ids` (indices into x, y, z) with cell size h.
  void build(const double* x, const double* y, const double* z,
             const std::vector<std::int32_t>& ids, double h);

  /// Calls f(j) for every point j whose cell lies within `radius` of (px, py, pz) along each
  /// axis: a superset of the points within `radius`; the caller checks the distance.
  template <class F>
  void for_each_candidate(double px, double py, double pz, double radius, F&& f) const {
    if (ids_.empty()) return;
    const int i0 = clampi(static_cast<int>(std::floor((px - radius - ox_) * inv_h_)), nx_);
    const int i1 = clampi(static_cast<int>(std::floor((px + radius - ox_) * inv_h_)), nx_);
    const int j0 = clampi(static_cast<int>(std::floor((py - radius - oy_) * inv_h_)), ny_);
    const int j1 = clampi(static_cast<int>(std::floor((py + radius - oy_) * inv_h_)), ny_);
    const int k0 = clampi(static_cast<int>(std::floor((pz - radius - oz_) * inv_h_)), nz_);
    const int k1 = clampi(static_cast<int>(std::floor((pz + radius - oz_) * inv_h_)), nz_);
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j) {
        // Cells along x are contiguous in the sorted order: one run per (j, k) row.
        const std::size_t row = (static_cast<std::size_t>(k) * ny_ + j) * nx_;
        const std::int32_t b = start_[row + i0], e = start_[row + i1 + 1];
        for (std::int32_t q = b; q < e; ++q) f(ids_[q]);
      }
  }
  bool empty() const { return ids_.empty(); }
  /// The point indices in cell order (x fastest): the permutation that sorts particles by cell.
  const std::vector<std::int32_t>& sorted_ids() const { return ids_; }
  double cell_size() const { return h_; }
  /// Linear cell index of a point (clamped into the grid), for sorting particles by cell.
  std::int64_t cell_of(double px, double py, double pz) const;

 private:
  static int clampi(int v, int n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); }
  double ox_ = 0, oy_ = 0, oz_ = 0, h_ = 1, inv_h_ = 1;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::int32_t> start_;        // nx*ny*nz + 1 offsets into ids_
  std::vector<std::int32_t> ids_;          // point indices sorted by cell
  std::vector<std::int32_t> cell_, fill_;  // scratch of build, kept between rebuilds
};

}  // namespace mps
