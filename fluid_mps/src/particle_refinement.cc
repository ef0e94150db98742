// Adaptive particle refinement: the split and merge operators and the refinement stage
// (particle_refinement.hpp says what and why).
#include "mps/particle_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mps {

namespace {

// Whether x lies in the box [lo - grow, hi + grow] (2D: y not tested).
bool in_box(const RefinementZone& z, double grow, double x, double y, double z_, bool plane) {
  return x >= z.lo[0] - grow && x <= z.hi[0] + grow && z_ >= z.lo[2] - grow &&
         z_ <= z.hi[2] + grow && (plane || (y >= z.lo[1] - grow && y <= z.hi[1] + grow));
}

}  // namespace

ParticleRefinement::ParticleRefinement(std::vector<RefinementZone> zones,
                                       std::vector<double> spacings, Dimension dim, double rho0,
                                       double sound_speed, bool continuity)
    : zones_(std::move(zones)),
      spacing_(std::move(spacings)),
      nl_(spacing_.size()),
      dim_(dim),
      rho0_(rho0),
      c_(sound_speed),
      continuity_(continuity) {
  // m = l_c / l_f for every pair of levels; a split or merge needs it to be an integer, so that
  // the m^d children tile the parent's cell exactly (volume and mass conserved).
  ratio_.assign(nl_ * nl_, 0);
  for (std::size_t f = 0; f < nl_; ++f)
    for (std::size_t c = f + 1; c < nl_; ++c) {
      const double r = spacing_[c] / spacing_[f];
      const double m = std::round(r);
      if (m >= 2 && std::fabs(r - m) <= 1e-9 * m) ratio_[f * nl_ + c] = static_cast<int>(m);
    }
  for (std::size_t k = 0; k < zones_.size(); ++k) {
    const auto& z = zones_[k];
    const std::string name = "refinement zone " + std::to_string(k);
    if (!(z.spacing > 0.0) || !(z.band >= 0.0))
      throw std::invalid_argument(name + ": spacing must be > 0 and band >= 0");
    if (!z.body.empty() && !(z.distance > 0.0))
      throw std::invalid_argument(name + ": a body zone needs a distance > 0");
    auto it = std::find_if(spacing_.begin(), spacing_.end(),
                           [&](double l) { return std::fabs(l - z.spacing) <= 1e-9 * l; });
    if (it == spacing_.end()) throw std::invalid_argument(name + ": its spacing is not a level");
    const int lev = static_cast<int>(it - spacing_.begin());
    // Every coarser level may enter the zone (or merge out of it): each must split into it.
    for (std::size_t c = lev + 1; c < nl_; ++c)
      if (ratio_[lev * nl_ + c] == 0)
        throw std::invalid_argument(name + ": the level of spacing " + std::to_string(spacing_[c]) +
                                    " m is not an integer multiple of its spacing " +
                                    std::to_string(z.spacing) + " m");
    zone_level_.push_back(lev);
  }
  body_cells_.resize(zones_.size());
}

void ParticleRefinement::set_body_cells(std::size_t k, const double* x, const double* y,
                                        const double* z, const double* l, std::size_t n) {
  auto& b = body_cells_.at(k);
  b.x.assign(x, x + n), b.y.assign(y, y + n), b.z.assign(z, z + n);
  b.half.resize(n);
  double hmax = 0.0;
  std::array<double, 3> lo{1e300, 1e300, 1e300};
  b.box_lo = {1e300, 1e300, 1e300}, b.box_hi = {-1e300, -1e300, -1e300};
  for (std::size_t c = 0; c < n; ++c) {
    b.half[c] = 0.5 * l[c];
    hmax = std::max(hmax, b.half[c]);
    lo[0] = std::min(lo[0], x[c]), lo[1] = std::min(lo[1], y[c]), lo[2] = std::min(lo[2], z[c]);
    const double q[3] = {x[c], y[c], z[c]};
    for (int a = 0; a < 3; ++a) {
      b.box_lo[a] = std::min(b.box_lo[a], q[a] - b.half[c]);
      b.box_hi[a] = std::max(b.box_hi[a], q[a] + b.half[c]);
    }
  }
  // Buckets as wide as the farthest a cell can be from a point it holds (distance + band + half
  // a cell), so that the 3^d buckets about a point hold every cell that can.
  b.h = zones_[k].distance + zones_[k].band + hmax;
  b.lo = lo;
  std::array<std::int64_t, 3> hi{0, 0, 0};
  std::vector<std::array<std::int64_t, 3>> ijk(n);
  for (std::size_t c = 0; c < n; ++c) {
    const double q[3] = {x[c], y[c], z[c]};
    for (int a = 0; a < 3; ++a) {
      ijk[c][a] = static_cast<std::int64_t>(std::floor((q[a] - lo[a]) / b.h));
      hi[a] = std::max(hi[a], ijk[c][a]);
    }
  }
  for (int a = 0; a < 3; ++a) b.n[a] = hi[a] + 1;
  std::vector<std::pair<std::int64_t, std::int32_t>> keyed(n);
  for (std::size_t c = 0; c < n; ++c)
    keyed[c] = {(ijk[c][0] * b.n[1] + ijk[c][1]) * b.n[2] + ijk[c][2],
                static_cast<std::int32_t>(c)};
  std::sort(keyed.begin(), keyed.end());
  b.key.resize(n), b.idx.resize(n);
  for (std::size_t q = 0; q < n; ++q) b.key[q] = keyed[q].first, b.idx[q] = keyed[q].second;
}

bool ParticleRefinement::contains(std::size_t k, double x, double y, double z, double grow) const {
  const auto& zone = zones_[k];
  if (zone.body.empty()) return in_box(zone, grow, x, y, z, dim_.plane());
  const auto& b = body_cells_[k];
  if (b.key.empty()) return false;
  const double reach = zone.distance + grow;
  const double p[3] = {x, y, z};
  const bool plane = dim_.plane();
  // Farther than the reach from the cells' bounding box: from every cell too (most particles).
  double box2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (plane && a == 1) continue;
    const double d = std::max({b.box_lo[a] - p[a], 0.0, p[a] - b.box_hi[a]});
    box2 += d * d;
  }
  if (box2 > reach * reach) return false;
  std::int64_t c[3];
  for (int a = 0; a < 3; ++a) c[a] = static_cast<std::int64_t>(std::floor((p[a] - b.lo[a]) / b.h));
  for (std::int64_t dx = -1; dx <= 1; ++dx)
    for (std::int64_t dy = plane ? 0 : -1; dy <= (plane ? 0 : 1); ++dy)
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        const std::int64_t q[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
        bool in = true;
        for (int a = 0; a < 3; ++a) in = in && q[a] >= 0 && q[a] < b.n[a];
        if (!in) continue;
        const std::int64_t key = (q[0] * b.n[1] + q[1]) * b.n[2] + q[2];
        const auto r = std::equal_range(b.key.begin(), b.key.end(), key);
        for (auto e = r.first; e != r.second; ++e) {
          const std::size_t j = b.idx[e - b.key.begin()];
          const double ex = b.x[j] - x, ey = plane ? 0.0 : b.y[j] - y, ez = b.z[j] - z;
          const double r = reach + b.half[j];  // |e| - half <= reach, squared (both sides >= 0)
          if (ex * ex + ey * ey + ez * ez <= r * r) return true;
        }
      }
  return false;
}

int ParticleRefinement::split_level(double x, double y, double z, int level) const {
  int want = level;
  for (std::size_t k = 0; k < zones_.size(); ++k)
    if (zone_level_[k] < want && contains(k, x, y, z, 0.0)) want = zone_level_[k];
  return want;
}

int ParticleRefinement::merge_level(double x, double y, double z, int level, int home) const {
  if (home <= level) return level;  // at (or finer than) home already: nothing to merge into
  int allow = home;                 // the coarsest any zone's grown box still allows
  for (std::size_t k = 0; k < zones_.size(); ++k)
    if (zone_level_[k] < allow && contains(k, x, y, z, zones_[k].band)) allow = zone_level_[k];
  return allow > level && ratio(level, allow) > 0 ? allow : level;
}

void ParticleRefinement::split(Particles& p, std::size_t i, int child_level,
                               const std::array<double, 3>& g, std::int64_t& next_id) const {
  const int lev = p.level[i];
  const int m = ratio(child_level, lev);
  if (m < 2) throw std::invalid_argument("ParticleRefinement::split: not a finer integer level");
  const double L = p.l[i], s = spacing_[child_level];
  // The parent's state, read before i is overwritten by the first child.
  const double x = p.x[i], y = p.y[i], z = p.z[i];
  const double vx = p.vx[i], vy = p.vy[i], vz = p.vz[i];
  const double P = p.p[i], n = p.n[i], rho = p.rho[i];
  const std::uint8_t surf = p.surface[i];
  const std::int32_t home = p.home[i];
  const std::int64_t id = p.id[i];
  const int mb = dim_.plane() ? 1 : m;  // 2D: one layer along y, at offset 0
  bool first = true;
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < mb; ++b)
      for (int c = 0; c < m; ++c) {
        // Sub-cell centres of the parent's cell (Eq. 14's virtual points, offset scale 1).
        const double ox = ((a + 0.5) / m - 0.5) * L;
        const double oy = dim_.plane() ? 0.0 : ((b + 0.5) / m - 0.5) * L;
        const double oz = ((c + 0.5) / m - 0.5) * L;
        std::size_t k = i;
        if (first) {
          first = false;
        } else {
          p.add(0, 0, 0, s);
          k = p.size() - 1;
          p.id[k] = next_id++;
        }
        p.x[k] = x + ox, p.y[k] = y + oy, p.z[k] = z + oz;
        p.vx[k] = vx, p.vy[k] = vy, p.vz[k] = vz;
        // Eq. 19-20 (gravity-vector form): P_vir = P_j + rho g.(x_vir - x_j); the density pass
        // recomputes P of the summation scheme before it is read, the continuity density is
        // carried: its hydrostatic correction keeps the children's mean at the parent's value.
        const double gh = g[0] * ox + g[1] * oy + g[2] * oz;
        p.p[k] = P + rho0_ * gh;
        p.rho[k] = continuity_ ? rho + rho0_ * gh / (c_ * c_) : rho;
        p.n[k] = n;
        p.l[k] = s;
        p.level[k] = child_level;
        p.home[k] = home;
        p.surface[k] = surf;
        if (k == i) p.id[k] = id;
      }
}

void ParticleRefinement::merge(Particles& p, const std::vector<std::int32_t>& group, int level,
                               std::vector<std::uint8_t>& removed) const {
  // Equal masses (rho_0 l_f^d each, Eq. 13's V_j): the mass-weighted centroid and velocity are the
  // plain means, and m^d of them hold the coarse particle's mass rho_0 (m l_f)^d, so mass and
  // momentum are conserved to round-off.
  const double inv = 1.0 / static_cast<double>(group.size());
  double x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, P = 0, n = 0, rho = 0;
  std::uint8_t surf = 0;
  std::int64_t id = p.id[group[0]];
  for (const std::int32_t j : group) {
    x += p.x[j], y += p.y[j], z += p.z[j];
    vx += p.vx[j], vy += p.vy[j], vz += p.vz[j];
    P += p.p[j], n += p.n[j], rho += p.rho[j];
    surf |= p.surface[j];
    id = std::min(id, p.id[j]);
  }
  const std::size_t k = group[0];
  p.x[k] = x * inv, p.y[k] = y * inv, p.z[k] = z * inv;
  p.vx[k] = vx * inv, p.vy[k] = vy * inv, p.vz[k] = vz * inv;
  p.p[k] = P * inv, p.n[k] = n * inv, p.rho[k] = rho * inv;
  p.surface[k] = surf;
  p.l[k] = spacing_[level];
  p.level[k] = level;
  p.id[k] = id;
  for (std::size_t q = 1; q < group.size(); ++q) removed[group[q]] = 1;
}

bool ParticleRefinement::find_group(const Particles& p, std::size_t i, int target,
                                    const std::vector<int>& target_of,
                                    const std::vector<std::uint8_t>& taken,
                                    std::vector<std::int32_t>& out) const {
  const int lev = p.level[i];
  const int m = ratio(lev, target);
  const std::size_t need = static_cast<std::size_t>(dim_.split_points(m)) - 1;
  const double s = spacing_[lev], L = spacing_[target];
  const bool plane = dim_.plane();
  const double xi[3] = {p.x[i], p.y[i], p.z[i]};
  // The candidates of i's class (level, target, home) in the 3^d buckets about i (a group lies
  // within L of i, and buckets are at least L wide).
  std::vector<std::int32_t> near;
  int b[3];
  for (int a = 0; a < 3; ++a)
    b[a] = static_cast<int>(std::floor((xi[a] - bucket_lo_[a]) / bucket_h_));
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = plane ? 0 : -1; dy <= (plane ? 0 : 1); ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const int cx = b[0] + dx, cy = b[1] + dy, cz = b[2] + dz;
        if (cx < 0 || cy < 0 || cz < 0 || cx >= bucket_n_[0] || cy >= bucket_n_[1] ||
            cz >= bucket_n_[2])
          continue;
        const std::int64_t key =
            (static_cast<std::int64_t>(cx) * bucket_n_[1] + cy) * bucket_n_[2] + cz;
        const auto r = std::equal_range(bucket_key_.begin(), bucket_key_.end(), key);
        for (auto q = r.first - bucket_key_.begin(); q < r.second - bucket_key_.begin(); ++q) {
          const std::int32_t j = bucket_idx_[q];
          if (static_cast<std::size_t>(j) == i || taken[j] || target_of[j] != target ||
              p.level[j] != lev || p.home[j] != p.home[i])
            continue;
          near.push_back(j);
        }
      }
  if (near.size() < need) return false;
  // i is a corner of its group: try the 2^d cells of side L with i in a corner (on a lattice,
  // exactly m^d particles lie in each), the one above and to the right (+z, then +x, then +y)
  // first. apply() visits the candidates from the lowest corner of their lattice upwards, so that
  // on a lattice of children this finds the cells of their parents, not cells offset by a child.
  // Where the fine particles are no longer a lattice (mixed by the flow) no such cell may hold a
  // group: the last try takes i's nearest candidates in any direction, under the same
  // compactness test.
  std::vector<std::pair<double, std::int32_t>> box;
  for (int o = 0; o < 9; ++o) {
    const int sg[3] = {o & 1 ? -1 : 1, o & 2 ? -1 : 1, o & 4 ? -1 : 1};
    if (plane && o < 8 && sg[1] < 0) continue;
    double lo[3], hi[3], c[3];
    for (int a = 0; a < 3; ++a) {
      if (o == 8) {  // about i itself, unbounded (the buckets bound the search)
        lo[a] = -1e300, hi[a] = 1e300, c[a] = xi[a];
        continue;
      }
      const double a0 = xi[a] - sg[a] * 0.5 * s, a1 = xi[a] + sg[a] * (L - 0.5 * s);
      lo[a] = std::min(a0, a1), hi[a] = std::max(a0, a1);
      c[a] = xi[a] + sg[a] * 0.5 * (L - s);
    }
    if (plane) lo[1] = hi[1] = c[1] = xi[1];
    box.clear();
    for (const std::int32_t j : near) {
      const double xj[3] = {p.x[j], p.y[j], p.z[j]};
      bool in = true;
      for (int a = 0; a < 3; ++a) in = in && xj[a] >= lo[a] && xj[a] <= hi[a];
      if (!in) continue;
      const double d2 = (xj[0] - c[0]) * (xj[0] - c[0]) + (xj[1] - c[1]) * (xj[1] - c[1]) +
                        (xj[2] - c[2]) * (xj[2] - c[2]);
      box.push_back({d2, j});
    }
    if (box.size() < need) continue;
    std::sort(box.begin(), box.end());  // nearest the cell's centre first, ties by index
    // Compact: every member within the cell of side L about the group's centroid, as the
    // children of one parent are; the merged particle then sits where its parent would.
    double g[3] = {xi[0], xi[1], xi[2]};
    for (std::size_t q = 0; q < need; ++q) {
      const std::int32_t j = box[q].second;
      g[0] += p.x[j], g[1] += p.y[j], g[2] += p.z[j];
    }
    for (double& v : g) v /= static_cast<double>(need + 1);
    bool compact = true;
    const auto member = [&](std::size_t j) {
      const double e[3] = {p.x[j] - g[0], p.y[j] - g[1], p.z[j] - g[2]};
      for (double v : e) compact = compact && std::fabs(v) <= 0.5 * L;
    };
    member(i);
    for (std::size_t q = 0; q < need; ++q) member(box[q].second);
    if (!compact) continue;
    out.assign(1, static_cast<std::int32_t>(i));
    for (std::size_t q = 0; q < need; ++q) out.push_back(box[q].second);
    return true;
  }
  return false;
}

bool ParticleRefinement::has_work(const Particles& p, std::size_t rows) const {
  for (std::size_t i = 0; i < rows; ++i) {
    if (split_level(p.x[i], p.y[i], p.z[i], p.level[i]) != p.level[i]) return true;
    if (merge_candidate(p, i)) return true;
  }
  return false;
}

RefinementCounts ParticleRefinement::apply(Particles& p, const std::array<double, 3>& g,
                                           std::int64_t& next_id, bool splits, bool merges,
                                           std::size_t split_rows) const {
  RefinementCounts cnt;
  // Splits: particles inside a zone that wants them finer (children are appended and already
  // at the zone's level, so they are not visited again).
  const std::size_t n0 = splits ? std::min(split_rows, p.size()) : 0;
  for (std::size_t i = 0; i < n0; ++i) {
    const int want = split_level(p.x[i], p.y[i], p.z[i], p.level[i]);
    if (want == p.level[i]) continue;
    const std::size_t before = p.size();
    split(p, i, want, g, next_id);
    ++cnt.splits;
    cnt.children += static_cast<std::int64_t>(p.size() - before) + 1;
  }
  if (!merges) return cnt;
  // Merge candidates: fine particles beyond the bands of every zone that wants them fine.
  const std::size_t n = p.size();
  std::vector<int> target_of(n, -1);
  std::vector<std::int32_t> cand;
  double hmax = 0.0;
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < n; ++i) {
    if (p.home[i] <= p.level[i]) continue;
    const int t = merge_level(p.x[i], p.y[i], p.z[i], p.level[i], p.home[i]);
    if (t == p.level[i]) continue;
    target_of[i] = t;
    cand.push_back(static_cast<std::int32_t>(i));
    hmax = std::max(hmax, spacing_[t]);
    const double xi[3] = {p.x[i], p.y[i], p.z[i]};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], xi[a]), hi[a] = std::max(hi[a], xi[a]);
  }
  if (!cand.empty()) {
    // Buckets of the largest target spacing over the candidates.
    bucket_h_ = hmax;
    bucket_lo_ = lo;
    for (int a = 0; a < 3; ++a)
      bucket_n_[a] = 1 + static_cast<std::int64_t>(std::floor((hi[a] - lo[a]) / bucket_h_));
    // Sorted by cell key (a sparse grid: candidates may be few and far apart).
    std::vector<std::pair<std::int64_t, std::int32_t>> keyed;
    keyed.reserve(cand.size());
    for (const std::int32_t i : cand) {
      std::int64_t c[3];
      const double xi[3] = {p.x[i], p.y[i], p.z[i]};
      for (int a = 0; a < 3; ++a)
        c[a] = static_cast<std::int64_t>(std::floor((xi[a] - bucket_lo_[a]) / bucket_h_));
      keyed.push_back({(c[0] * bucket_n_[1] + c[1]) * bucket_n_[2] + c[2], i});
    }
    std::sort(keyed.begin(), keyed.end());
    bucket_key_.resize(keyed.size());
    bucket_idx_.resize(keyed.size());
    for (std::size_t q = 0; q < keyed.size(); ++q)
      bucket_key_[q] = keyed[q].first, bucket_idx_[q] = keyed[q].second;
    // Groups from the lowest corner up: candidates by their lattice row (z, then y, then x, in
    // units of their spacing, rounded so that round-off does not reorder a row), then index.
    std::vector<std::pair<std::array<std::int64_t, 4>, std::int32_t>> order;
    order.reserve(cand.size());
    for (const std::int32_t i : cand) {
      const double s = p.l[i];
      order.push_back({{std::llround((p.z[i] - lo[2]) / s), std::llround((p.y[i] - lo[1]) / s),
                        std::llround((p.x[i] - lo[0]) / s), i},
                       i});
    }
    std::sort(order.begin(), order.end());
    std::vector<std::uint8_t> taken(n, 0), removed(n, 0);
    std::vector<std::int32_t> group;
    for (const auto& oi : order) {
      const std::int32_t i = oi.second;
      if (taken[i]) continue;
      if (!find_group(p, i, target_of[i], target_of, taken, group)) continue;
      for (const std::int32_t j : group) taken[j] = 1;
      merge(p, group, target_of[i], removed);
      ++cnt.merges;
      cnt.merged += static_cast<std::int64_t>(group.size());
    }
    if (cnt.merges > 0) {
      std::vector<std::int32_t> keep;
      keep.reserve(n);
      for (std::size_t i = 0; i < n; ++i)
        if (!removed[i]) keep.push_back(static_cast<std::int32_t>(i));
      p.permute(keep);  // a selection: the merged-away particles are dropped, order kept
    }
  }
  return cnt;
}

}  // namespace mps
