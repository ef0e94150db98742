#include "mps/neighbor_list.hpp"

#include <omp.h>

#include <algorithm>

namespace mps {

void LevelGrids::build(const double* x, const double* y, const double* z, const double* l,
                       std::size_t n, double k, double skin) {
  // Size classes: sorted distinct spacings, a new class whenever a spacing exceeds 1.2 x the
  // smallest of the current class (the fluid's levels differ by 1.5:1 or more; hexahedral cells
  // of a deforming body vary a little and share a class).
  std::vector<double> s(l, l + n);
  std::sort(s.begin(), s.end());
  std::vector<double> bounds;  // upper bound (inclusive) of each class
  lmax_.clear();
  for (std::size_t q = 0; q < s.size();) {
    const double lo = s[q];
    std::size_t e = q;
    while (e < s.size() && s[e] <= 1.2 * lo) ++e;
    lmax_.push_back(s[e - 1]);
    q = e;
  }
  std::vector<std::vector<std::int32_t>> members(lmax_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = std::lower_bound(lmax_.begin(), lmax_.end(), l[i]) - lmax_.begin();
    members[c].push_back(static_cast<std::int32_t>(i));
  }
  grids_.resize(lmax_.size());
  for (std::size_t c = 0; c < lmax_.size(); ++c)
    grids_[c].build(x, y, z, members[c], k * lmax_[c] + skin);
}

void build_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                      std::size_t nq, const double* tx, const double* ty, const double* tz,
                      const double* tl, const LevelGrids& grids, double k, double skin,
                      bool exclude_self, NeighborList& out) {
  out.start.assign(nq + 1, 0);
  const int nthreads = omp_get_max_threads();
  // Each thread fills a contiguous block of rows into its own buffer; the buffers are then
  // concatenated. One distance test per candidate, no second counting pass.
  std::vector<std::vector<std::int32_t>> buf(nthreads);
  std::vector<std::size_t> first(nthreads + 1, 0), last(nthreads, 0);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    const std::size_t b = nq * t / nthreads, e = nq * (t + 1) / nthreads;
    auto& mine = buf[t];
    mine.clear();
    mine.reserve((e - b) * 64);
    for (std::size_t i = b; i < e; ++i) {
      const double xi = qx[i], yi = qy[i], zi = qz[i], li = ql[i];
      for (std::size_t c = 0; c < grids.levels(); ++c) {
        const double search = k * std::max(li, grids.max_spacing(c)) + skin;
        grids.grid(c).for_each_candidate(xi, yi, zi, search, [&](std::int32_t j) {
          if (exclude_self && static_cast<std::size_t>(j) == i) return;
          const double dx = tx[j] - xi, dy = ty[j] - yi, dz = tz[j] - zi;
          const double rc = k * std::max(li, tl[j]) + skin;
          if (dx * dx + dy * dy + dz * dz < rc * rc) mine.push_back(j);
        });
      }
      out.start[i + 1] = static_cast<std::int64_t>(mine.size());  // local count, fixed below
    }
    first[t] = b;
    last[t] = e;
  }
  std::size_t total = 0;
  for (int t = 0; t < nthreads; ++t) total += buf[t].size();
  out.idx.resize(total);
  std::size_t base = 0;
  for (int t = 0; t < nthreads; ++t) {
    for (std::size_t i = first[t]; i < last[t]; ++i) out.start[i + 1] += base;
    std::copy(buf[t].begin(), buf[t].end(), out.idx.begin() + base);
    base += buf[t].size();
  }
}

void brute_force_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                            std::size_t nq, const double* tx, const double* ty, const double* tz,
                            const double* tl, std::size_t nt, double k, double skin,
                            bool exclude_self, NeighborList& out) {
  out.start.assign(nq + 1, 0);
  out.idx.clear();
  for (std::size_t i = 0; i < nq; ++i) {
    for (std::size_t j = 0; j < nt; ++j) {
      if (exclude_self && i == j) continue;
      const double dx = tx[j] - qx[i], dy = ty[j] - qy[i], dz = tz[j] - qz[i];
      const double rc = k * std::max(ql[i], tl[j]) + skin;
      if (dx * dx + dy * dy + dz * dz < rc * rc) out.idx.push_back(static_cast<std::int32_t>(j));
    }
    out.start[i + 1] = static_cast<std::int64_t>(out.idx.size());
  }
}

}  // namespace mps
