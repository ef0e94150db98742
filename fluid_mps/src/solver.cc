#include "mps/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fsi/error.hpp"
#include "fsi/output.hpp"

namespace mps {

namespace {
constexpr double kDim = 3.0;  // d in Eq. 6-7

// Sub-cell order for a ghost cell of size lc seen by a particle of spacing li (Eq. 31-32).
inline int wall_split_order(const SolverParams& prm, double li, double lc) {
  if (!prm.adaptive_split) return lc > li * (1.0 + 1e-9) ? 2 : 1;
  const int m = static_cast<int>(std::ceil(lc / li - 0.2));
  return m < 1 ? 1 : m;
}

// One integration point of a wall as seen by particle i (Eq. 30, or one sub-cell of Eq. 31-32:
// the solver's wall views hold cells already split for each resolution level). f(dx, dy, dz,
// 1/r^2, w) gets the vector from i to the point and the weight including V_point / V_i.
template <class F>
inline void wall_point(double dx, double dy, double dz, double rei, double rfloor, double ratio,
                       F&& f) {
  const double r2 = dx * dx + dy * dy + dz * dz;
  if (r2 >= rei * rei) return;
  const double r = std::max(std::sqrt(r2), rfloor);
  f(dx, dy, dz, 1.0 / (r * r), (rei / r - 1.0) * ratio);
}
}  // namespace

Solver::Solver(const SolverParams& params, Particles particles, std::vector<WallInfo> walls,
               GhostCells static_cells)
    : prm_(params),
      p_(std::move(particles)),
      walls_(std::move(walls)),
      cells_(std::move(static_cells)) {
  if (p_.size() == 0) throw std::invalid_argument("no fluid particles");
  // Resolution levels: the distinct spacings, finest first.
  spacing_ = p_.l;
  std::sort(spacing_.begin(), spacing_.end());
  spacing_.erase(std::unique(spacing_.begin(), spacing_.end(),
                             [](double a, double b) { return std::fabs(a - b) <= 1e-9 * b; }),
                 spacing_.end());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    auto it = std::lower_bound(spacing_.begin(), spacing_.end(), p_.l[i] * (1 - 1e-9));
    p_.level[i] = static_cast<std::int32_t>(it - spacing_.begin());
    p_.l[i] = *it;
  }
  const std::size_t nl = spacing_.size();
  l_min_ = spacing_.front();
  skin_ = prm_.skin_fraction * l_min_;
  // n0 and lambda0 per level, each from a full lattice of that level's spacing (Eq. 5, 8).
  for (double l : spacing_) {
    const auto lc = lattice_constants(l, prm_.radius_factor);
    n0_.push_back(lc.n0);
    lambda0_.push_back(lc.lambda0);
  }
  // Level-pair tables: V_j/V_i and, for a coarser j, the virtual split (Eq. 14-15).
  vol_ratio_.resize(nl * nl);
  split_m_.resize(nl * nl);
  split_off_.resize(nl * nl);
  for (std::size_t a = 0; a < nl; ++a)
    for (std::size_t b = 0; b < nl; ++b) {
      const double li = spacing_[a], lj = spacing_[b];
      vol_ratio_[a * nl + b] = std::pow(lj / li, 3);
      int m = 1;
      if (lj > li) m = prm_.adaptive_split ? std::max(1, (int)std::ceil(lj / li - 0.2)) : 2;
      split_m_[a * nl + b] = m;
      if (m > 1) {
        const auto vs = VirtualSplit::make(m, prm_.split_offset_scale);
        for (const auto& o : vs.off)
          split_off_[a * nl + b].push_back({o[0] * lj, o[1] * lj, o[2] * lj});
      }
    }
  for (std::size_t c = 0; c < cells_.size(); ++c)
    if (cells_.wall[c] < 0 || static_cast<std::size_t>(cells_.wall[c]) >= walls_.size())
      throw std::invalid_argument("ghost cell with an unknown wall id");
  n_wall_.assign(p_.size(), 0.0);
  reorder();
}

int Solver::add_hex_body(const std::string& name, bool no_slip, std::vector<double> nodes,
                         std::vector<std::uint32_t> hexes, std::vector<double> normals) {
  Body b;
  b.hex = std::make_unique<HexBody>(std::move(nodes), std::move(hexes), std::move(normals));
  b.wall = static_cast<int>(walls_.size());
  walls_.push_back({name, no_slip, true});
  b.first = cells_.size();
  for (std::size_t h = 0; h < b.hex->cells(); ++h) cells_.add(0, 0, 0, 1, b.wall);
  b.hex->fill_cells(cells_, b.first, b.wall);
  b.node_force.assign(b.hex->nodes() * 3, 0.0);
  bodies_.push_back(std::move(b));
  cells_dirty_ = true;
  return static_cast<int>(bodies_.size()) - 1;
}

void Solver::set_body_state(int body, const std::vector<double>& x, const std::vector<double>& v,
                            const std::vector<double>& a) {
  auto& b = bodies_.at(body);
  b.hex->set_state(x, v, a);
  b.hex->fill_cells(cells_, b.first, b.wall);
  cell_acc_.resize(3 * cells_.size(), 0.0);
  b.hex->fill_accelerations(cell_acc_, b.first);
  cells_dirty_ = true;
}

const std::vector<double>& Solver::body_node_forces(int body) const {
  return bodies_.at(body).node_force;
}

Vec3 Solver::wall_force(int w) const {
  Vec3 f{0, 0, 0};
  for (std::size_t c = 0; c < cells_.size(); ++c)
    if (cells_.wall[c] == w)
      for (int a = 0; a < 3; ++a) f[a] += cell_force_.empty() ? 0.0 : cell_force_[3 * c + a];
  return f;
}

double Solver::stable_dt() const {
  // Acoustic + advective CFL and the viscous limit (GUIDE section 2), from the current state.
  double vmax2 = 0.0;
  const std::size_t n = p_.size();
#pragma omp parallel for reduction(max : vmax2) schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    vmax2 = std::max(vmax2, p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
  for (std::size_t c = 0; c < cells_.size(); ++c)
    vmax2 = std::max(vmax2, cells_.vx[c] * cells_.vx[c] + cells_.vy[c] * cells_.vy[c] +
                                cells_.vz[c] * cells_.vz[c]);
  double dt = prm_.cfl * l_min_ / (prm_.sound_speed + std::sqrt(vmax2));
  if (prm_.viscosity > 0) dt = std::min(dt, prm_.viscous_number * l_min_ * l_min_ / prm_.viscosity);
  return std::min(dt, prm_.dt_max);
}

void Solver::reorder() {
  // Sorting particles by bucket cell keeps each particle's neighbours close in memory.
  std::vector<std::int32_t> all(p_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::int32_t>(i);
  PointGrid g;
  g.build(p_.x.data(), p_.y.data(), p_.z.data(), all, prm_.radius_factor * l_min_);
  p_.permute(g.sorted_ids());
}

void Solver::build_wall_views() {
  // For each resolution level, every ghost cell as that level's particles see it: the cell
  // itself (l_c <= l_i, Eq. 30) or its m^3 sub-cells (l_c > l_i, Eq. 31-32) as points of their
  // own. Splitting once per level instead of per pair lets a fine particle search only within
  // its own radius k l_i around sub-cell points, and evaluates each sub-cell once.
  const std::size_t nl = spacing_.size();
  wpts_.clear();  // keeps the storage: no reallocation and page faults on every list build
  wparent_.clear();
  wfx_.clear(), wfy_.clear(), wfz_.clear(), wvf_.clear(), moving_pts_.clear();
  // Cells of hexahedral bodies (prescribed or coupled motion) move between list builds: their
  // points are kept at fixed fractions of the cell (refresh_moving_points).
  std::size_t first_moving = cells_.size();
  for (const auto& b : bodies_) first_moving = std::min(first_moving, b.first);
  const auto add_point = [&](std::size_t c, double fx, double fy, double fz, double vf) {
    if (c >= first_moving) {  // only moving points need their fractions kept
      moving_pts_.push_back(static_cast<std::int32_t>(wpts_.size()));
      wfx_.push_back(fx), wfy_.push_back(fy), wfz_.push_back(fz), wvf_.push_back(vf);
    }
    wpts_.add(cells_.x[c] + fx * cells_.l[c], cells_.y[c] + fy * cells_.l[c],
              cells_.z[c] + fz * cells_.l[c], cells_.volume[c] * vf, cells_.wall[c]);
    wparent_.push_back(static_cast<std::int32_t>(c));
  };
  view_begin_.assign(nl + 1, 0);
  view_grids_.resize(nl);
  for (std::size_t L = 0; L < nl; ++L) {
    view_begin_[L] = wpts_.size();
    const double li = spacing_[L];
    for (std::size_t c = 0; c < cells_.size(); ++c) {
      const int m = wall_split_order(prm_, li, cells_.l[c]);
      if (m == 1) {
        add_point(c, 0.0, 0.0, 0.0, 1.0);
        continue;
      }
      const double s = prm_.split_offset_scale, vf = 1.0 / (m * m * m);
      for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b)
          for (int d = 0; d < m; ++d)
            add_point(c, ((a + 0.5) / m - 0.5) * s, ((b + 0.5) / m - 0.5) * s,
                      ((d + 0.5) / m - 0.5) * s, vf);
    }
  }
  view_begin_[nl] = wpts_.size();
  for (std::size_t L = 0; L < nl; ++L) {
    const std::size_t b = view_begin_[L], n = view_begin_[L + 1] - b;
    view_grids_[L].build(wpts_.x.data() + b, wpts_.y.data() + b, wpts_.z.data() + b,
                         wpts_.l.data() + b, n, prm_.radius_factor, skin_);
  }
}

void Solver::refresh_moving_points() {
  for (std::size_t k = 0; k < moving_pts_.size(); ++k) {
    const std::int32_t pt = moving_pts_[k], c = wparent_[pt];
    wpts_.x[pt] = cells_.x[c] + wfx_[k] * cells_.l[c];
    wpts_.y[pt] = cells_.y[c] + wfy_[k] * cells_.l[c];
    wpts_.z[pt] = cells_.z[c] + wfz_[k] * cells_.l[c];
    wpts_.volume[pt] = cells_.volume[c] * wvf_[k];
  }
}

void Solver::build_wall_candidates() {
  const std::size_t n = p_.size(), nl = spacing_.size();
  fw_.start.assign(n + 1, 0);
  fw_.idx.clear();
  if (cells_.size() == 0) return;
  // One list per level (its particles against its view), merged into per-particle rows.
  std::vector<NeighborList> lists(nl);
  std::vector<std::vector<std::int32_t>> members(nl);
  for (std::size_t i = 0; i < n; ++i) members[p_.level[i]].push_back(static_cast<std::int32_t>(i));
  std::vector<std::size_t> row_of(n);
  for (std::size_t L = 0; L < nl; ++L) {
    const auto& m = members[L];
    std::vector<double> qx(m.size()), qy(m.size()), qz(m.size()), ql(m.size());
    for (std::size_t k = 0; k < m.size(); ++k) {
      qx[k] = p_.x[m[k]], qy[k] = p_.y[m[k]], qz[k] = p_.z[m[k]], ql[k] = p_.l[m[k]];
      row_of[m[k]] = k;
    }
    const std::size_t b = view_begin_[L];
    build_candidates(qx.data(), qy.data(), qz.data(), ql.data(), m.size(), wpts_.x.data() + b,
                     wpts_.y.data() + b, wpts_.z.data() + b, wpts_.l.data() + b, view_grids_[L],
                     prm_.radius_factor, skin_, false, lists[L]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto& nl_i = lists[p_.level[i]];
    const std::size_t k = row_of[i];
    fw_.start[i + 1] = fw_.start[i] + (nl_i.start[k + 1] - nl_i.start[k]);
  }
  fw_.idx.resize(fw_.start[n]);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const int L = p_.level[i];
    const auto& nl_i = lists[L];
    const std::size_t k = row_of[i];
    const auto off = static_cast<std::int32_t>(view_begin_[L]);
    std::int64_t o = fw_.start[i];
    for (auto q = nl_i.start[k]; q < nl_i.start[k + 1]; ++q) fw_.idx[o++] = nl_i.idx[q] + off;
  }
}

void Solver::build_lists() {
  const double t0 = fsi::wall_seconds();
  const std::size_t n = p_.size();
  LevelGrids fluid_grids;
  fluid_grids.build(p_.x.data(), p_.y.data(), p_.z.data(), p_.l.data(), n, prm_.radius_factor,
                    skin_);
  build_candidates(p_.x.data(), p_.y.data(), p_.z.data(), p_.l.data(), n, p_.x.data(), p_.y.data(),
                   p_.z.data(), p_.l.data(), fluid_grids, prm_.radius_factor, skin_, true, ff_);
  if (cells_dirty_ || max_cell_shift() > 0.0) {
    build_wall_views();
    cells_dirty_ = false;
  }
  build_wall_candidates();
  bx_ = p_.x;
  by_ = p_.y;
  bz_ = p_.z;
  cbx_ = cells_.x;
  cby_ = cells_.y;
  cbz_ = cells_.z;
  cbl_ = cells_.l;
  lists_valid_ = true;
  ++list_builds_;
  list_s_ += fsi::wall_seconds() - t0;
}

double Solver::max_particle_shift() const {
  double d2 = 0.0;
  const std::size_t n = p_.size();
#pragma omp parallel for reduction(max : d2) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = p_.x[i] - bx_[i], dy = p_.y[i] - by_[i], dz = p_.z[i] - bz_[i];
    d2 = std::max(d2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(d2);
}

double Solver::max_cell_shift() const {
  double d2 = 0.0;
  if (cbx_.size() != cells_.size()) return 1e300;
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    const double dx = cells_.x[c] - cbx_[c], dy = cells_.y[c] - cby_[c], dz = cells_.z[c] - cbz_[c];
    // A cell that grew reaches further (cutoff k max(l_i, l_c)): count that as displacement.
    const double dl = prm_.radius_factor * std::max(0.0, cells_.l[c] - cbl_[c]);
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz) + dl;
    d2 = std::max(d2, d * d);
  }
  return std::sqrt(d2);
}

void Solver::ensure_lists(bool allow_reorder) {
  // Verlet-list reuse: a pair missing from the lists was at least (cutoff + skin) apart when they
  // were built; it cannot have come within the cutoff while the two largest displacements sum
  // to less than the skin. The lists stay exact and are rebuilt only when that may fail.
  if (lists_valid_) {
    const double dp = max_particle_shift();
    const double dc = cells_.size() ? max_cell_shift() : 0.0;
    if (2.0 * dp < skin_ && dp + dc < skin_) {
      // The lists still hold, but the passes must see moving cells where they are now.
      if (cells_dirty_) refresh_moving_points();
      return;
    }
  }
  if (allow_reorder && prm_.reorder_interval > 0 &&
      steps_ - last_reorder_ >= prm_.reorder_interval) {
    reorder();
    last_reorder_ = steps_;
  }
  build_lists();
}

// ---- the passes: gather form, each particle writes only its own entries ----

void Solver::viscosity_pass(std::vector<double>& ax, std::vector<double>& ay,
                            std::vector<double>& az) {
  const std::size_t n = p_.size(), nl = spacing_.size();
  const double k = prm_.radius_factor, nu = prm_.viscosity, rho = prm_.density;
  const Vec3 g = gravity_now();
  const int nt = omp_get_max_threads();
#pragma omp parallel num_threads(nt)
  {
    double* tf = thread_force_[omp_get_thread_num()].data();
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], li = p_.l[i];
      const double ui = p_.vx[i], vi = p_.vy[i], wi = p_.vz[i];
      const int lev = p_.level[i];
      const double rei = k * li, rei2 = rei * rei, rfloor = prm_.r_floor_fraction * li;
      double sx = 0, sy = 0, sz = 0;
      for (auto q = ff_.start[i]; q < ff_.start[i + 1]; ++q) {
        const std::int32_t j = ff_.idx[q];
        const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, dz = p_.z[j] - zi;
        const std::size_t pr = lev * nl + p_.level[j];
        double wsum = 0.0;
        if (split_m_[pr] == 1) {  // Eq. 18: l_i >= l_j
          const double r2 = dx * dx + dy * dy + dz * dz;
          if (r2 >= rei2) continue;
          const double r = std::max(std::sqrt(r2), rfloor);
          wsum = (rei / r - 1.0) * vol_ratio_[pr];
        } else {  // Eq. 20: virtual particles of a coarser j share its velocity
          const double vf = vol_ratio_[pr] / static_cast<double>(split_off_[pr].size());
          for (const auto& o : split_off_[pr]) {
            const double ex = dx + o[0], ey = dy + o[1], ez = dz + o[2];
            const double r2 = ex * ex + ey * ey + ez * ez;
            if (r2 >= rei2) continue;
            const double r = std::max(std::sqrt(r2), rfloor);
            wsum += (rei / r - 1.0) * vf;
          }
        }
        sx += (p_.vx[j] - ui) * wsum;
        sy += (p_.vy[j] - vi) * wsum;
        sz += (p_.vz[j] - wi) * wsum;
      }
      const double coef = 2.0 * kDim / (lambda0_[lev] * n0_[lev]);
      // The artificial part acts between fluid particles only (no extra wall friction).
      const double art_i = prm_.artificial_viscosity * prm_.sound_speed * li * coef;
      const double sfx = sx, sfy = sy, sfz = sz;
      double wx = 0, wy = 0, wz = 0;
      // Walls (Eq. 35, 37): slip walls take v_c = v_i and add nothing; no-slip walls v_c = v_wall.
      const double inv_vi = 1.0 / (li * li * li), mi = rho * li * li * li;
      for (auto q = fw_.start[i]; q < fw_.start[i + 1]; ++q) {
        const std::int32_t pt = fw_.idx[q], c = wparent_[pt];
        if (!walls_[cells_.wall[c]].no_slip) continue;
        double wsum = 0.0;
        wall_point(wpts_.x[pt] - xi, wpts_.y[pt] - yi, wpts_.z[pt] - zi, rei, rfloor,
                   wpts_.volume[pt] * inv_vi,
                   [&](double, double, double, double, double w) { wsum += w; });
        const double fx = (cells_.vx[c] - ui) * wsum, fy = (cells_.vy[c] - vi) * wsum,
                     fz = (cells_.vz[c] - wi) * wsum;
        wx += fx, wy += fy, wz += fz;
        // Eq. 41, viscous part: the reaction on the cell.
        tf[3 * c] -= mi * nu * coef * fx;
        tf[3 * c + 1] -= mi * nu * coef * fy;
        tf[3 * c + 2] -= mi * nu * coef * fz;
      }
      ax[i] = (nu * coef) * (sx + wx) + art_i * sfx + g[0];
      ay[i] = (nu * coef) * (sy + wy) + art_i * sfy + g[1];
      az[i] = (nu * coef) * (sz + wz) + art_i * sfz + g[2];
    }
  }
}

void Solver::density_pass() {
  const std::size_t n = p_.size(), nl = spacing_.size();
  const double k = prm_.radius_factor;
  const double c2rho = prm_.sound_speed * prm_.sound_speed * prm_.density;
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], li = p_.l[i];
    const int lev = p_.level[i];
    const double rei = k * li, rei2 = rei * rei, rfloor = prm_.r_floor_fraction * li;
    double ni = 0.0;
    for (auto q = ff_.start[i]; q < ff_.start[i + 1]; ++q) {
      const std::int32_t j = ff_.idx[q];
      const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, dz = p_.z[j] - zi;
      const std::size_t pr = lev * nl + p_.level[j];
      if (split_m_[pr] == 1) {  // Eq. 13
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rei2) continue;
        const double r = std::max(std::sqrt(r2), rfloor);
        ni += (rei / r - 1.0) * vol_ratio_[pr];
      } else {  // Eq. 14-15
        const double vf = vol_ratio_[pr] / static_cast<double>(split_off_[pr].size());
        for (const auto& o : split_off_[pr]) {
          const double ex = dx + o[0], ey = dy + o[1], ez = dz + o[2];
          const double r2 = ex * ex + ey * ey + ez * ez;
          if (r2 >= rei2) continue;
          const double r = std::max(std::sqrt(r2), rfloor);
          ni += (rei / r - 1.0) * vf;
        }
      }
    }
    // Eq. 29-33: the wall's share of n_i.
    double nw = 0.0;
    const double inv_vi = 1.0 / (li * li * li);
    for (auto q = fw_.start[i]; q < fw_.start[i + 1]; ++q) {
      const std::int32_t pt = fw_.idx[q];
      wall_point(wpts_.x[pt] - xi, wpts_.y[pt] - yi, wpts_.z[pt] - zi, rei, rfloor,
                 wpts_.volume[pt] * inv_vi,
                 [&](double, double, double, double, double w) { nw += w; });
    }
    n_wall_[i] = nw;
    const double ntot = ni + nw, n0 = n0_[lev];
    p_.n[i] = ntot;
    // Eq. 9 (free surface: P = 0) and Eq. 10 (EOS).
    const bool surf = ntot < prm_.surface_beta * n0;
    p_.surface[i] = surf ? 1 : 0;
    double pi = surf ? 0.0 : c2rho * (ntot / n0 - 1.0);
    if (prm_.clamp_negative_pressure && pi < 0.0) pi = 0.0;
    p_.p[i] = pi;
  }
}

void Solver::pressure_pass(std::vector<double>& gx, std::vector<double>& gy,
                           std::vector<double>& gz) {
  const std::size_t n = p_.size(), nl = spacing_.size();
  const double k = prm_.radius_factor, rho = prm_.density;
  const Vec3 g = gravity_now();
  const int nt = omp_get_max_threads();
  const auto mode = prm_.wall_pressure;
  const bool clamp = prm_.clamp_negative_pressure;
  if (!prm_.wall_acceleration || cell_acc_.size() != 3 * cells_.size())
    zero_acc_.assign(3 * cells_.size(), 0.0);
  const double* acc = prm_.wall_acceleration && cell_acc_.size() == 3 * cells_.size()
                          ? cell_acc_.data()
                          : zero_acc_.data();
#pragma omp parallel num_threads(nt)
  {
    double* tf = thread_force_[omp_get_thread_num()].data();
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], li = p_.l[i];
      const int lev = p_.level[i];
      const double rei = k * li, rei2 = rei * rei, rfloor = prm_.r_floor_fraction * li;
      // Eq. 6 sums P_i + P_j; the min-shift form replaces it by P_j - P_min,i (pi = -P_min,i
      // below, and each neighbour's own pressure enters alone).
      double pi = p_.p[i];
      if (prm_.gradient_min_shift) {
        double pmin = p_.p[i];
        for (auto q = ff_.start[i]; q < ff_.start[i + 1]; ++q) {
          const std::int32_t j = ff_.idx[q];
          const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, dz = p_.z[j] - zi;
          if (dx * dx + dy * dy + dz * dz < rei2) pmin = std::min(pmin, p_.p[j]);
        }
        pi = -pmin;
      }
      const double pw = p_.p[i];  // wall pressure P_c = P_i (Eq. 35)
      double sx = 0, sy = 0, sz = 0;
      for (auto q = ff_.start[i]; q < ff_.start[i + 1]; ++q) {
        const std::int32_t j = ff_.idx[q];
        const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, dz = p_.z[j] - zi;
        const std::size_t pr = lev * nl + p_.level[j];
        const double pj = p_.p[j];
        if (split_m_[pr] == 1) {  // Eq. 17
          const double r2 = dx * dx + dy * dy + dz * dz;
          if (r2 >= rei2) continue;
          const double r = std::max(std::sqrt(r2), rfloor);
          const double f = (pi + pj) * (rei / r - 1.0) * vol_ratio_[pr] / (r * r);
          sx += f * dx, sy += f * dy, sz += f * dz;
        } else {  // Eq. 19 with the hydrostatic correction P_jvir = P_j + rho g.(x_jvir - x_j)
          const double vf = vol_ratio_[pr] / static_cast<double>(split_off_[pr].size());
          for (const auto& o : split_off_[pr]) {
            const double ex = dx + o[0], ey = dy + o[1], ez = dz + o[2];
            const double r2 = ex * ex + ey * ey + ez * ez;
            if (r2 >= rei2) continue;
            const double r = std::max(std::sqrt(r2), rfloor);
            const double pv = pj + rho * (g[0] * o[0] + g[1] * o[1] + g[2] * o[2]);
            const double f = (pi + pv) * (rei / r - 1.0) * vf / (r * r);
            sx += f * ex, sy += f * ey, sz += f * ez;
          }
        }
      }
      // Walls (Eq. 34, 36): P_c = P_i, sub-cells hydrostatically corrected; reaction Eq. 41.
      const double inv_vi = 1.0 / (li * li * li), mi = rho * li * li * li;
      const double coef = kDim / n0_[lev];
      for (auto q = fw_.start[i]; q < fw_.start[i + 1]; ++q) {
        const std::int32_t pt = fw_.idx[q], c = wparent_[pt];
        double cx = 0, cy = 0, cz = 0;
        // Offset of the integration point from its cell's centre (Eq. 36).
        const double ox = wpts_.x[pt] - cells_.x[c], oy = wpts_.y[pt] - cells_.y[c],
                     oz = wpts_.z[pt] - cells_.z[c];
        const double ncx = cells_.nx[c], ncy = cells_.ny[c], ncz = cells_.nz[c];
        // Effective gravity of fluid moving with the wall: g - a_c (zero a_c for static walls).
        const double* ac = acc + 3 * static_cast<std::size_t>(c);
        const double ex_g = g[0] - ac[0], ey_g = g[1] - ac[1], ez_g = g[2] - ac[2];
        const double gn = ex_g * ncx + ey_g * ncy + ez_g * ncz;
        const bool mirror =
            mode == SolverParams::WallPressure::Mirror && (ncx != 0.0 || ncy != 0.0 || ncz != 0.0);
        const bool particle = mode == SolverParams::WallPressure::Particle;
        wall_point(wpts_.x[pt] - xi, wpts_.y[pt] - yi, wpts_.z[pt] - zi, rei, rfloor,
                   wpts_.volume[pt] * inv_vi,
                   [&](double ex, double ey, double ez, double inv_r2, double w) {
                     double pc;
                     if (mirror)
                       pc = pw + rho * gn * (ncx * ex + ncy * ey + ncz * ez);
                     else if (particle)
                       pc = pw + rho * (g[0] * ox + g[1] * oy + g[2] * oz);
                     else
                       pc = pw + rho * (ex_g * ex + ey_g * ey + ez_g * ez);
                     if (clamp && pc < 0.0) pc = 0.0;
                     const double f = (pi + pc) * w * inv_r2;
                     cx += f * ex, cy += f * ey, cz += f * ez;
                   });
        sx += cx, sy += cy, sz += cz;
        const double s = mi / rho * coef;
        tf[3 * c] += s * cx;
        tf[3 * c + 1] += s * cy;
        tf[3 * c + 2] += s * cz;
      }
      gx[i] = coef * sx;
      gy[i] = coef * sy;
      gz[i] = coef * sz;
    }
  }
}

void Solver::reduce_cell_forces() {
  const std::size_t m = 3 * cells_.size();
  cell_force_.assign(m, 0.0);
  for (const auto& tf : thread_force_)
    for (std::size_t q = 0; q < m; ++q) cell_force_[q] += tf[q];
  for (auto& b : bodies_) b.hex->node_forces(cell_force_.data() + 3 * b.first, b.node_force);
}

std::size_t Solver::number_density_pass() {
  n_wall_.resize(p_.size());
  density_pass();
  return ff_.pairs() + fw_.pairs();
}

std::size_t Solver::pressure_gradient_pass(std::vector<double>& gx, std::vector<double>& gy,
                                           std::vector<double>& gz) {
  const int nt = omp_get_max_threads();
  thread_force_.resize(nt);
  for (auto& tf : thread_force_) tf.assign(3 * cells_.size(), 0.0);
  gx.resize(p_.size()), gy.resize(p_.size()), gz.resize(p_.size());
  pressure_pass(gx, gy, gz);
  return ff_.pairs() + fw_.pairs();
}

void Solver::compute_number_density() {
  build_lists();
  density_pass();
}

double Solver::step(double dt_limit) {
  if (!(dt_limit > 0)) throw std::invalid_argument("Solver::step: dt_limit must be > 0");
  const std::size_t n = p_.size();
  dt_ = std::min(stable_dt(), dt_limit);
  const double dt = dt_;
  ensure_lists(true);
  const double t0 = fsi::wall_seconds();
  const int nt = omp_get_max_threads();
  thread_force_.resize(nt);
  for (auto& tf : thread_force_) tf.assign(3 * cells_.size(), 0.0);
  std::vector<double> ax(n), ay(n), az(n);

  // Predictor: viscosity + gravity at x^n.
  viscosity_pass(ax, ay, az);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p_.vx[i] += dt * ax[i];
    p_.vy[i] += dt * ay[i];
    p_.vz[i] += dt * az[i];
    p_.x[i] += dt * p_.vx[i];
    p_.y[i] += dt * p_.vy[i];
    p_.z[i] += dt * p_.vz[i];
  }
  pass_s_ += fsi::wall_seconds() - t0;
  std::int64_t evals = static_cast<std::int64_t>(ff_.pairs() + fw_.pairs());
  // The passes at x* need the lists to hold there too (no reordering inside a step).
  ensure_lists(false);
  const double t1 = fsi::wall_seconds();
  // Pressure from n* at x* (Eq. 9, 10, 16, 33).
  density_pass();
  // Corrector: pressure gradient at x*.
  pressure_pass(ax, ay, az);
  const double inv_rho = 1.0 / prm_.density;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double dux = -dt * inv_rho * ax[i], duy = -dt * inv_rho * ay[i],
                 duz = -dt * inv_rho * az[i];
    p_.vx[i] += dux;
    p_.vy[i] += duy;
    p_.vz[i] += duz;
    p_.x[i] += dt * dux;
    p_.y[i] += dt * duy;
    p_.z[i] += dt * duz;
  }
  wall_collision_pass(dt);
  reduce_cell_forces();
  pass_s_ += fsi::wall_seconds() - t1;
  evals += 2 * static_cast<std::int64_t>(ff_.pairs() + fw_.pairs());
  pair_evals_ += evals;
  t_ += dt;
  ++steps_;
  check_state();
  return dt;
}

void Solver::check_state() const {
  const std::size_t n = p_.size();
  std::size_t bad = n, out = n;
#pragma omp parallel for reduction(min : bad, out) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double s = p_.x[i] + p_.y[i] + p_.z[i] + p_.vx[i] + p_.vy[i] + p_.vz[i] + p_.p[i];
    if (!std::isfinite(s)) bad = std::min(bad, i);
    if (p_.x[i] < prm_.domain_lo[0] || p_.x[i] > prm_.domain_hi[0] || p_.y[i] < prm_.domain_lo[1] ||
        p_.y[i] > prm_.domain_hi[1] || p_.z[i] < prm_.domain_lo[2] || p_.z[i] > prm_.domain_hi[2])
      out = std::min(out, i);
  }
  std::ostringstream msg;
  msg.precision(6);
  if (bad < n) {
    msg << "non-finite state (NaN or Inf) at particle " << p_.id[bad] << " at t = " << t_
        << " s, step " << steps_ << " (try a smaller fluid.cfl or a larger fluid.sound_speed)";
    throw fsi::RunError(msg.str());
  }
  if (out < n) {
    msg << "particle " << p_.id[out] << " left the domain at t = " << t_ << " s, step " << steps_
        << ": position (" << p_.x[out] << ", " << p_.y[out] << ", " << p_.z[out] << ") outside ["
        << prm_.domain_lo[0] << ", " << prm_.domain_hi[0] << "] x [" << prm_.domain_lo[1] << ", "
        << prm_.domain_hi[1] << "] x [" << prm_.domain_lo[2] << ", " << prm_.domain_hi[2] << "]";
    throw fsi::RunError(msg.str());
  }
}

Vec3 Solver::gravity_now() const {
  if (prm_.gravity_ramp_time <= 0.0 || t_ >= prm_.gravity_ramp_time) return prm_.gravity;
  const double f = 0.5 * (1.0 - std::cos(M_PI * t_ / prm_.gravity_ramp_time));
  return {f * prm_.gravity[0], f * prm_.gravity[1], f * prm_.gravity[2]};
}

double Solver::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    e += 0.5 * prm_.density * p_.l[i] * p_.l[i] * p_.l[i] *
         (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
  return e;
}

double Solver::total_mass() const {
  double m = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) m += prm_.density * p_.l[i] * p_.l[i] * p_.l[i];
  return m;
}

}  // namespace mps
