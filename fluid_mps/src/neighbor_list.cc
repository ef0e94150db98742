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
  const auto row = [&](std::size_t i, std::vector<std::int32_t>& dst) {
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
          if (dx * dx + dy * dy + dz * dz < rc * rc) dst.push_back(j + off);
        });
      }
    }
  };
  const int nthreads = omp_get_max_threads();
  if (nthreads == 1) {  // rows straight into the list, whose storage is kept between builds
    out.idx.clear();
    for (std::size_t i = 0; i < nq; ++i) {
      row(i, out.idx);
      out.start[i + 1] = static_cast<std::int64_t>(out.idx.size());
    }
    return;
  }
  // Threads take chunks of rows dynamically (the rows near walls, clustered after sorting the
  // particles by cell, cost far more than the others) and append them to their own buffers; a
  // chunk's rows are then copied to their place in chunk order. One distance test per
  // candidate, no counting pass; the buffers keep their storage between builds.
  constexpr std::size_t kChunk = 256;
  const std::size_t nchunks = (nq + kChunk - 1) / kChunk;
  out.scratch.resize(nthreads);
  std::vector<int> chunk_thread(nchunks);
  std::vector<std::size_t> chunk_at(nchunks + 1);  // chunk's first entry in its thread's buffer
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    auto& mine = out.scratch[t];
    mine.clear();
#pragma omp for schedule(dynamic, 1)
    for (std::size_t ch = 0; ch < nchunks; ++ch) {
      chunk_thread[ch] = t;
      chunk_at[ch] = mine.size();
      for (std::size_t i = ch * kChunk, e = std::min(nq, (ch + 1) * kChunk); i < e; ++i) {
        row(i, mine);
        out.start[i + 1] = static_cast<std::int64_t>(mine.size() - chunk_at[ch]);  // local
      }
    }
  }
  std::size_t total = 0;
  for (int t = 0; t < nthreads; ++t) total += out.scratch[t].size();
  out.idx.resize(total);
  std::vector<std::size_t> chunk_base(nchunks + 1, 0);
  for (std::size_t ch = 0; ch < nchunks; ++ch) {
    const std::size_t e = std::min(nq, (ch + 1) * kChunk);
    const std::size_t count = static_cast<std::size_t>(out.start[e]);  // local end of the chunk
    chunk_base[ch + 1] = chunk_base[ch] + count;
  }
#pragma omp parallel for schedule(static) num_threads(nthreads)
  for (std::size_t ch = 0; ch < nchunks; ++ch) {
    const std::size_t b = ch * kChunk, e = std::min(nq, (ch + 1) * kChunk);
    const std::size_t base = chunk_base[ch];
    const auto& src = out.scratch[chunk_thread[ch]];
    std::copy(src.begin() + chunk_at[ch], src.begin() + chunk_at[ch] + (chunk_base[ch + 1] - base),
              out.idx.begin() + base);
    for (std::size_t i = b; i < e; ++i) out.start[i + 1] += static_cast<std::int64_t>(base);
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
