#include "mps/point_grid.hpp"

#include <algorithm>
#include <limits>

namespace mps {

void PointGrid::build(const double* x, const double* y, const double* z,
                      const std::vector<std::int32_t>& ids, double h) {
  ids_.clear();
  start_.clear();
  nx_ = ny_ = nz_ = 0;
  if (ids.empty()) return;
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (auto i : ids) {
    lo[0] = std::min(lo[0], x[i]), hi[0] = std::max(hi[0], x[i]);
    lo[1] = std::min(lo[1], y[i]), hi[1] = std::max(hi[1], y[i]);
    lo[2] = std::min(lo[2], z[i]), hi[2] = std::max(hi[2], z[i]);
  }
  // A sparse cloud in a large box must not allocate a huge grid: coarser cells only add
  // candidates (the caller checks distances), so growing h keeps the search exact.
  const double max_cells = 8.0 * static_cast<double>(ids.size()) + 1.0e6;
  for (;;) {
    const double cells = (std::floor((hi[0] - lo[0]) / h) + 1) *
                         (std::floor((hi[1] - lo[1]) / h) + 1) *
                         (std::floor((hi[2] - lo[2]) / h) + 1);
    if (cells <= max_cells) break;
    h *= 1.25;
  }
  h_ = h;
  inv_h_ = 1.0 / h;
  ox_ = lo[0], oy_ = lo[1], oz_ = lo[2];
  nx_ = static_cast<int>(std::floor((hi[0] - lo[0]) * inv_h_)) + 1;
  ny_ = static_cast<int>(std::floor((hi[1] - lo[1]) * inv_h_)) + 1;
  nz_ = static_cast<int>(std::floor((hi[2] - lo[2]) * inv_h_)) + 1;
  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_ * nz_;
  // Counting sort of the points by linear cell index (x fastest).
  auto& cell = cell_;
  cell.resize(ids.size());
  start_.assign(ncell + 1, 0);
  for (std::size_t q = 0; q < ids.size(); ++q) {
    const auto i = ids[q];
    cell[q] = static_cast<std::int32_t>(cell_of(x[i], y[i], z[i]));
    ++start_[cell[q] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  auto& fill = fill_;
  fill.assign(start_.begin(), start_.end() - 1);
  ids_.resize(ids.size());
  for (std::size_t q = 0; q < ids.size(); ++q) ids_[fill[cell[q]]++] = ids[q];
}

std::int64_t PointGrid::cell_of(double px, double py, double pz) const {
  const int i = clampi(static_cast<int>(std::floor((px - ox_) * inv_h_)), nx_);
  const int j = clampi(static_cast<int>(std::floor((py - oy_) * inv_h_)), ny_);
  const int k = clampi(static_cast<int>(std::floor((pz - oz_) * inv_h_)), nz_);
  return (static_cast<std::int64_t>(k) * ny_ + j) * nx_ + i;
}

}  // namespace mps
