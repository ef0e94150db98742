#include "mps/neighbor_list.hpp"

#include <omp.h>

#include <algorithm>

namespace mps {

void LevelGrids::build(const double* x, const double* y, const double* z, const double* l,
                       std::size_t n, double k, double skin) {
  // Size classes: sorted distinct spacings, a new class whenever a spacing exceeds 1.2 x the
  // smallest of the current class (the fluid's levels differ by 1.5:1 or more; hexahedral cells
  // of a deforming body vary a little and share a class).
  sorted_.assign(l, l + n);
  std::sort(sorted_.begin(), sorted_.end());
  const auto& s = sorted_;
  lmax_.clear();
  for (std::size_t q = 0; q < s.size();) {
    const double lo = s[q];
    std::size_t e = q;
    while (e < s.size() && s[e] <= 1.2 * lo) ++e;
    lmax_.push_back(s[e - 1]);
    q = e;
  }
  // The member lists keep their storage from one rebuild to the next.
  members_.resize(lmax_.size());
  for (auto& m : members_) m.clear();
  if (lmax_.size() == 1) {
    members_[0].resize(n);
    for (std::size_t i = 0; i < n; ++i) members_[0][i] = static_cast<std::int32_t>(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const auto c = std::lower_bound(lmax_.begin(), lmax_.end(), l[i]) - lmax_.begin();
      members_[c].push_back(static_cast<std::int32_t>(i));
    }
  }
  grids_.resize(lmax_.size());
  for (std::size_t c = 0; c < lmax_.size(); ++c)
    grids_[c].build(x, y, z, members_[c], k * lmax_[c] + skin);
}

void build_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                      std::size_t nq, const double* tx, const double* ty, const double* tz,
                      const double* tl, const LevelGrids& grids, double k, double skin,
                      bool exclude_self, NeighborList& out) {
  const std::vector<std::vector<CandidateTargets>> sets{{{&grids, tx, ty, tz, tl, 0}}};
  build_candidates(qx, qy, qz, ql, nq, nullptr, sets, k, skin, exclude_self, out);
}

void build_candidates(const double* qx, const double* qy, const double* qz, const double* ql,
                      std::size_t nq, const std::int32_t* group,
                      const std::vector<std::vector<CandidateTargets>>& sets, double k, double skin,
                      bool exclude_self, NeighborList& out) {
  out.start.resize(nq + 1);
  out.start[0] = 0;
  const int nthreads = omp_get_max_threads();
  // Each thread fills a contiguous block of rows into its own buffer (one distance test per
  // candidate, no second counting pass); the buffers are then concatenated. With one thread the
  // rows go straight into the list. All buffers keep their capacity between builds.
  if (nthreads > 1) out.scratch.resize(nthreads);
  std::vector<std::size_t> first(nthreads + 1, 0), last(nthreads, 0);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    const std::size_t b = nq * t / nthreads, e = nq * (t + 1) / nthreads;
    auto& mine = nthreads > 1 ? out.scratch[t] : out.idx;
    mine.clear();
    for (std::size_t i = b; i < e; ++i) {
      const double xi = qx[i], yi = qy[i], zi = qz[i], li = ql[i];
      for (const auto& ts : sets[group ? group[i] : 0]) {
        const LevelGrids& grids = *ts.grids;
        const double *tx = ts.x, *ty = ts.y, *tz = ts.z, *tl = ts.l;
        const std::int32_t off = ts.offset;
        for (std::size_t c = 0; c < grids.levels(); ++c) {
          const double search = k * std::max(li, grids.max_spacing(c)) + skin;
          grids.grid(c).for_each_candidate(xi, yi, zi, search, [&](std::int32_t j) {
            if (exclude_self && static_cast<std::size_t>(j + off) == i) return;
            const double dx = tx[j] - xi, dy = ty[j] - yi, dz = tz[j] - zi;
            const double rc = k * std::max(li, tl[j]) + skin;
            if (dx * dx + dy * dy + dz * dz < rc * rc) mine.push_back(j + off);
          });
        }
      }
      out.start[i + 1] = static_cast<std::int64_t>(mine.size());  // local count, fixed below
    }
    first[t] = b;
    last[t] = e;
  }
  if (nthreads == 1) return;
  std::size_t total = 0;
  for (int t = 0; t < nthreads; ++t) total += out.scratch[t].size();
  out.idx.resize(total);
  std::size_t base = 0;
  for (int t = 0; t < nthreads; ++t) {
    for (std::size_t i = first[t]; i < last[t]; ++i) out.start[i + 1] += base;
    std::copy(out.scratch[t].begin(), out.scratch[t].end(), out.idx.begin() + base);
    base += out.scratch[t].size();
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
