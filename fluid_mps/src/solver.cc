#include "mps/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fsi/error.hpp"
#include "fsi/output.hpp"
#include "pass_kernels.hpp"

namespace mps {

using detail::wall_point;
using detail::wall_split_order;

Solver::Solver(const SolverParams& params, Particles particles, std::vector<WallInfo> walls,
               GhostCells static_cells)
    : prm_(params),
      p_(std::move(particles)),
      walls_(std::move(walls)),
      cells_(std::move(static_cells)) {
  if (p_.size() == 0) throw std::invalid_argument("no fluid particles");
  // Resolution levels: the distinct spacings, finest first.
  spacing_ = p_.l;
  // Refinement zones add their spacings as levels, whether or not a particle has them yet.
  for (const auto& z : prm_.refinement_zones) spacing_.push_back(z.spacing);
  std::sort(spacing_.begin(), spacing_.end());
  spacing_.erase(std::unique(spacing_.begin(), spacing_.end(),
                             [](double a, double b) { return std::fabs(a - b) <= 1e-9 * b; }),
                 spacing_.end());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    auto it = std::lower_bound(spacing_.begin(), spacing_.end(), p_.l[i] * (1 - 1e-9));
    p_.level[i] = static_cast<std::int32_t>(it - spacing_.begin());
    p_.l[i] = *it;
  }
  p_.home = p_.level;  // every particle starts at its home level (its region's spacing)
  const std::size_t nl = spacing_.size();
  l_min_ = spacing_.front();
  skin_ = prm_.skin_fraction * l_min_;
  const Dimension dim = prm_.dimension;
  if (dim.d != 2 && dim.d != 3) throw std::invalid_argument("dimension must be 2 or 3");
  if (cells_.dim.d != dim.d)
    throw std::invalid_argument("the static ghost cells were made for another dimension");
  wpts_.dim = dim;
  if (dim.plane()) {
    // The x-z plane: a particle off y = 0 would see its neighbours through a y offset that the
    // 2D normalisation (n0 of the square lattice) does not know.
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (p_.y[i] != 0.0 || p_.vy[i] != 0.0)
        throw std::invalid_argument("dimension 2: particle off the x-z plane (y or v_y not 0)");
    for (std::size_t c = 0; c < cells_.size(); ++c)
      if (cells_.y[c] != 0.0) throw std::invalid_argument("dimension 2: ghost cell off y = 0");
    if (prm_.gravity[1] != 0.0) throw std::invalid_argument("dimension 2: gravity has a y part");
  }
  // n0 and lambda0 per level, each from a full lattice of that level's spacing (Eq. 5, 8; the
  // square lattice in 2D).
  for (double l : spacing_) {
    const auto lc = lattice_constants(l, prm_.radius_factor, dim);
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
      vol_ratio_[a * nl + b] = std::pow(lj / li, dim.d);  // V_j / V_i (2D: areas)
      int m = 1;
      if (lj > li) m = prm_.adaptive_split ? std::max(1, (int)std::ceil(lj / li - 0.2)) : 2;
      split_m_[a * nl + b] = m;
      if (m > 1) {
        const auto vs = VirtualSplit::make(m, prm_.split_offset_scale, dim);  // 2D: m x m
        for (const auto& o : vs.off)
          split_off_[a * nl + b].push_back({o[0] * lj, o[1] * lj, o[2] * lj});
      }
    }
  for (std::size_t c = 0; c < cells_.size(); ++c)
    if (cells_.wall[c] < 0 || static_cast<std::size_t>(cells_.wall[c]) >= walls_.size())
      throw std::invalid_argument("ghost cell with an unknown wall id");
  n_wall_.assign(p_.size(), 0.0);
  // m0 of particle shifting's smooth weight (1 - r / r_e)^2 on the lattice (2D: the square
  // lattice); r / r_e depends on k alone, so one value serves every level.
  {
    const double k = prm_.radius_factor;
    const int m = static_cast<int>(std::ceil(k)) + 1, mb = dim.y_reach(m);
    double m0 = 0.0;
    for (int a = -m; a <= m; ++a)
      for (int b = -mb; b <= mb; ++b)
        for (int c = -m; c <= m; ++c) {
          const double q = std::sqrt(double(a * a + b * b + c * c)) / k;
          if ((a || b || c) && q < 1.0) m0 += (1.0 - q) * (1.0 - q);
        }
    shift_norm_ = m0;
  }
  // The continuity density starts at the reference density where the scene left it unset.
  p_.rho.resize(p_.size(), 0.0);
  for (double& r : p_.rho)
    if (!(r > 0.0)) r = prm_.density;
  cell_acc_.assign(3 * cells_.size(), 0.0);  // static walls: zero, for good
  if (!prm_.refinement_zones.empty()) {
    refinement_ = std::make_unique<ParticleRefinement>(
        prm_.refinement_zones, spacing_, dim, prm_.density, prm_.sound_speed,
        prm_.density_model == SolverParams::DensityModel::Continuity);
    for (auto id : p_.id) next_id_ = std::max(next_id_, id + 1);
  }
  reorder();
}

std::vector<HaloField> Solver::halo_fields(HaloStage stage) {
  auto f = [](auto& v) { return HaloField{v.data(), sizeof(v[0])}; };
  switch (stage) {
    case HaloStage::Predicted:
      return {f(p_.x), f(p_.y), f(p_.z), f(p_.vx), f(p_.vy), f(p_.vz)};
    case HaloStage::Pressure: {
      std::vector<HaloField> h = {f(p_.p), f(p_.n), f(p_.rho), f(p_.surface)};
      // C_i (6 per row) where the corrected gradient keeps it: the pair term reads C_j.
      if (corr_.size() == 6 * p_.size()) h.push_back({corr_.data(), 6 * sizeof(double)});
      return h;
    }
    case HaloStage::Corrected:
    case HaloStage::Stepped:
      return {f(p_.x), f(p_.y), f(p_.z), f(p_.vx), f(p_.vy), f(p_.vz), f(p_.rho)};
  }
  return {};
}

void Solver::particles_replaced() {
  n_wall_.resize(p_.size(), 0.0);
  lists_valid_ = false;
}

std::size_t Solver::refinement_waiting() const {
  if (!refinement_) return 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    n +=
        refinement_->merge_level(p_.x[i], p_.y[i], p_.z[i], p_.level[i], p_.home[i]) != p_.level[i];
  return n;
}

RefinementCounts Solver::refinement_stage() {
  // Splits and merges at x^n (particle_refinement.cc). A particle that changed is a new row of
  // every per-particle array: the candidate lists (whose rows and entries are particles) are
  // rebuilt by the next ensure_lists; the arrays a density pass recomputes before anything reads
  // them (n_wall_, C_i, <grad C>_i, the next continuity density, the shifts) only follow the
  // count.
  if (!refinement_) return {};
  // Body zones: where their bodies' cells are now (set_body_state placed them).
  const auto& zones = refinement_->zones();
  for (std::size_t k = 0; k < zones.size(); ++k) {
    if (zones[k].body.empty()) continue;
    const Body* found = nullptr;
    for (const auto& b : bodies_)
      if (walls_[b.wall].name == zones[k].body) found = &b;
    if (!found)
      throw fsi::RunError("refinement zone " + std::to_string(k) + " follows the body '" +
                          zones[k].body + "', which this run does not have (a moving " +
                          "[[fluid.wall]]'s name, or \"structure\" in a coupled run)");
    const std::size_t c0 = found->first;
    refinement_->set_body_cells(k, &cells_.x[c0], &cells_.y[c0], &cells_.z[c0], &cells_.l[c0],
                                found->hex->cells());
  }
  // Several ranks: refinement_on_ranks.cc.
  if (domain_) return refinement_stage_on_ranks();
  const RefinementCounts c = refinement_->apply(p_, gravity_now(), next_id_);
  if (c.splits == 0 && c.merges == 0) return c;
  refined_ += c;
  n_wall_.resize(p_.size(), 0.0);
  lists_valid_ = false;
  return c;
}

int Solver::add_hex_body(const std::string& name, bool no_slip, std::vector<double> nodes,
                         std::vector<std::uint32_t> hexes, std::vector<double> normals) {
  Body b;
  b.hex = std::make_unique<HexBody>(std::move(nodes), std::move(hexes), std::move(normals));
  b.wall = static_cast<int>(walls_.size());
  walls_.push_back({name, no_slip, true});
  b.first = cells_.size();
  for (std::size_t h = 0; h < b.hex->cells(); ++h) cells_.add(0, 0, 0, 1, b.wall);
  cell_acc_.resize(3 * cells_.size(), 0.0);  // at rest until set_body_state says otherwise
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
  if (prm_.wall_acceleration) b.hex->fill_accelerations(cell_acc_, b.first);  // else: zeros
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
  // Acoustic + advective CFL and the viscous limit (GUIDE section 2), from the current state:
  // the finest spacing a particle has now. With fixed levels that is the finest level's; with
  // refinement zones, a zone's level holds no particle until water enters it, and until then
  // the coarser water steps at its own limit (the water entry's column settles before the
  // cylinder comes; a split at the stage before this call counts at once).
  double vmax2 = 0.0, lp = 1e300;
  const std::size_t n = p_.size();
#pragma omp parallel for reduction(max : vmax2) reduction(min : lp) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    vmax2 = std::max(vmax2, p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
    lp = std::min(lp, p_.l[i]);
  }
  const double l_step = std::max(l_min_, lp);  // the constructor refuses a run without particles
  for (std::size_t c = 0; c < cells_.size(); ++c)
    vmax2 = std::max(vmax2, cells_.vx[c] * cells_.vx[c] + cells_.vy[c] * cells_.vy[c] +
                                cells_.vz[c] * cells_.vz[c]);
  double dt = prm_.cfl * l_step / (prm_.sound_speed + std::sqrt(vmax2));
  if (prm_.viscosity > 0) dt = std::min(dt, prm_.viscous_number * l_step * l_step / prm_.viscosity);
  return std::min(dt, prm_.dt_max);
}

std::vector<std::int32_t> Solver::reorder() {
  // Sorting particles by bucket cell keeps each particle's neighbours close in memory.
  std::vector<std::int32_t> all(p_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::int32_t>(i);
  PointGrid g;
  g.build(p_.x.data(), p_.y.data(), p_.z.data(), all, prm_.radius_factor * l_min_);
  p_.permute(g.sorted_ids());
  return g.sorted_ids();
}

std::size_t Solver::first_moving_cell() const {
  // Bodies append their cells after the static ones (add_hex_body).
  std::size_t first = cells_.size();
  for (const auto& b : bodies_) first = std::min(first, b.first);
  return first;
}

void Solver::add_view_points(std::size_t level, std::size_t c0, std::size_t c1, bool moving) {
  // Cells c0 .. c1 - 1 as the particles of `level` see them: the cell itself (l_c <= l_i,
  // Eq. 30) or its m^3 sub-cells (l_c > l_i, Eq. 31-32; 2D: m x m sub-squares in x-z) as points
  // of their own. Moving points keep their fractions of the cell so that refresh_moving_points
  // can follow the cell.
  const double li = spacing_[level];
  const Dimension dim = prm_.dimension;
  const auto add_point = [&](std::size_t c, double fx, double fy, double fz, double vf) {
    if (moving) wfx_.push_back(fx), wfy_.push_back(fy), wfz_.push_back(fz), wvf_.push_back(vf);
    wpts_.add(cells_.x[c] + fx * cells_.l[c], cells_.y[c] + fy * cells_.l[c],
              cells_.z[c] + fz * cells_.l[c], cells_.volume[c] * vf, cells_.wall[c]);
    wparent_.push_back(static_cast<std::int32_t>(c));
  };
  for (std::size_t c = c0; c < c1; ++c) {
    const int m = wall_split_order(prm_, li, cells_.l[c]);
    if (m == 1) {
      add_point(c, 0.0, 0.0, 0.0, 1.0);
      continue;
    }
    const double s = prm_.split_offset_scale, vf = 1.0 / dim.split_points(m);
    const int mb = dim.plane() ? 1 : m;  // 2D: one row along y, at offset 0
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < mb; ++b)
        for (int d = 0; d < m; ++d)
          add_point(c, ((a + 0.5) / m - 0.5) * s, dim.plane() ? 0.0 : ((b + 0.5) / m - 0.5) * s,
                    ((d + 0.5) / m - 0.5) * s, vf);
  }
}

void Solver::build_static_views() {
  // For each resolution level, every static ghost cell as that level's particles see it.
  // Splitting once per level instead of per pair lets a fine particle search only within its
  // own radius k l_i around sub-cell points, and evaluates each sub-cell once. Static cells
  // never move, so this (the bulk of the points: a tank's walls) is done once; only the bodies'
  // points are redone on each list build (build_moving_views).
  const std::size_t nl = spacing_.size();
  static_cells_ = first_moving_cell();
  wpts_.clear();
  wparent_.clear();
  // Hundreds of thousands of points for a tank: allocate them once, not by doubling.
  std::size_t count = 0;
  for (std::size_t L = 0; L < nl; ++L)
    for (std::size_t c = 0; c < static_cells_; ++c) {
      count += prm_.dimension.split_points(wall_split_order(prm_, spacing_[L], cells_.l[c]));
    }
  wpts_.reserve(count);
  wparent_.reserve(count);
  static_begin_.assign(nl + 1, 0);
  for (std::size_t L = 0; L < nl; ++L) {
    static_begin_[L] = wpts_.size();
    add_view_points(L, 0, static_cells_, false);
  }
  static_begin_[nl] = static_pts_ = wpts_.size();
  static_grids_.resize(nl);
  for (std::size_t L = 0; L < nl; ++L) {
    const std::size_t b = static_begin_[L], n = static_begin_[L + 1] - b;
    static_grids_[L].build(wpts_.x.data() + b, wpts_.y.data() + b, wpts_.z.data() + b,
                           wpts_.l.data() + b, n, prm_.radius_factor, skin_);
  }
  static_views_valid_ = true;
}

void Solver::build_moving_views() {
  // The bodies' cells, split per level after the static points and gridded on their own (their
  // grids span only the bodies, a few thousand points).
  const std::size_t nl = spacing_.size();
  wpts_.truncate(static_pts_);  // keeps the storage
  wparent_.resize(static_pts_);
  wfx_.clear(), wfy_.clear(), wfz_.clear(), wvf_.clear();
  moving_begin_.assign(nl + 1, 0);
  for (std::size_t L = 0; L < nl; ++L) {
    moving_begin_[L] = wpts_.size();
    add_view_points(L, static_cells_, cells_.size(), true);
  }
  moving_begin_[nl] = wpts_.size();
  moving_grids_.resize(nl);
  for (std::size_t L = 0; L < nl; ++L) {
    const std::size_t b = moving_begin_[L], n = moving_begin_[L + 1] - b;
    moving_grids_[L].build(wpts_.x.data() + b, wpts_.y.data() + b, wpts_.z.data() + b,
                           wpts_.l.data() + b, n, prm_.radius_factor, skin_);
  }
}

int Solver::wall_point_level(std::size_t pt) const {
  const auto& r = pt < static_pts_ ? static_begin_ : moving_begin_;
  return static_cast<int>(std::upper_bound(r.begin(), r.end(), pt) - r.begin()) - 1;
}

void Solver::refresh_moving_points() {
  // Between list builds the moving points follow their cells at fixed fractions.
  const std::size_t m = wpts_.size() - static_pts_;
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t pt = static_pts_ + k;
    const std::int32_t c = wparent_[pt];
    wpts_.x[pt] = cells_.x[c] + wfx_[k] * cells_.l[c];
    wpts_.y[pt] = cells_.y[c] + wfy_[k] * cells_.l[c];
    wpts_.z[pt] = cells_.z[c] + wfz_[k] * cells_.l[c];
    wpts_.volume[pt] = cells_.volume[c] * wvf_[k];
  }
}

void Solver::build_wall_candidates() {
  const std::size_t n = p_.size(), nl = spacing_.size(), n_own = owned_rows();
  if (cells_.size() == 0) {
    fw_.start.assign(n + 1, 0);
    fw_.idx.clear();
    return;
  }
  // Each particle searches its own level's view: the static grids, then the moving ones. The
  // list stores indices into wpts_ directly (no per-level lists to merge).
  wall_targets_.resize(nl);
  const auto targets = [&](const LevelGrids& g, std::size_t b) {
    return CandidateTargets{&g,
                            wpts_.x.data() + b,
                            wpts_.y.data() + b,
                            wpts_.z.data() + b,
                            wpts_.l.data() + b,
                            static_cast<std::int32_t>(b)};
  };
  for (std::size_t L = 0; L < nl; ++L)
    wall_targets_[L] = {targets(static_grids_[L], static_begin_[L]),
                        targets(moving_grids_[L], moving_begin_[L])};
  build_candidates(p_.x.data(), p_.y.data(), p_.z.data(), p_.l.data(), n_own, p_.level.data(),
                   wall_targets_, prm_.radius_factor, skin_, false, fw_);
  fw_.start.resize(n + 1, fw_.start.back());  // halo rows: none (domain.hpp)
}

void Solver::build_fluid_list() {
  const std::size_t n = p_.size();
  fluid_grids_.build(p_.x.data(), p_.y.data(), p_.z.data(), p_.l.data(), n, prm_.radius_factor,
                     skin_);
  // Several ranks (domain.hpp): only owned rows search; a halo row (every particle is a
  // target) has no candidates, so the passes leave it at once and its owner's values arrive by
  // the refresh. Its Eq. 41 reactions are then zero too: the cells' forces are the owners'.
  const std::size_t n_own = owned_rows();
  build_candidates(p_.x.data(), p_.y.data(), p_.z.data(), p_.l.data(), n_own, p_.x.data(),
                   p_.y.data(), p_.z.data(), p_.l.data(), fluid_grids_, prm_.radius_factor, skin_,
                   true, ff_);
  ff_.start.resize(n + 1, ff_.start.back());
  bx_ = p_.x;
  by_ = p_.y;
  bz_ = p_.z;
  ++list_builds_;
}

void Solver::build_wall_list() {
  // Static views once (again only if the set of static cells changed); moving views whenever
  // a body moved or was added.
  if (!static_views_valid_ || static_cells_ != first_moving_cell()) {
    build_static_views();
    cells_dirty_ = true;
  }
  if (cells_dirty_ || max_cell_shift() > 0.0) {
    build_moving_views();
    cells_dirty_ = false;
  }
  build_wall_candidates();
  bwx_ = p_.x;
  bwy_ = p_.y;
  bwz_ = p_.z;
  cbx_.assign(cells_.x.begin() + static_cells_, cells_.x.end());
  cby_.assign(cells_.y.begin() + static_cells_, cells_.y.end());
  cbz_.assign(cells_.z.begin() + static_cells_, cells_.z.end());
  cbl_.assign(cells_.l.begin() + static_cells_, cells_.l.end());
  ++wall_list_builds_;
}

void Solver::build_lists() {
  const double t0 = fsi::wall_seconds();
  build_fluid_list();
  build_wall_list();
  lists_valid_ = true;
  list_s_ += fsi::wall_seconds() - t0;
}

void Solver::permute_wall_list(const std::vector<std::int32_t>& perm) {
  // After the particles were sorted (new k = old perm[k]) the kept wall list follows them: its
  // rows are per particle, its entries wall points, which did not change.
  const std::size_t n = perm.size();
  NeighborList& o = fw_permuted_;
  o.start.resize(n + 1);
  o.start[0] = 0;
  for (std::size_t k = 0; k < n; ++k)
    o.start[k + 1] = o.start[k] + (fw_.start[perm[k] + 1] - fw_.start[perm[k]]);
  o.idx.resize(fw_.idx.size());
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < n; ++k)
    std::copy(fw_.idx.begin() + fw_.start[perm[k]], fw_.idx.begin() + fw_.start[perm[k] + 1],
              o.idx.begin() + o.start[k]);
  std::swap(fw_.start, o.start);
  std::swap(fw_.idx, o.idx);
  for (auto* v : {&bwx_, &bwy_, &bwz_}) {
    std::vector<double>& w = fw_permuted_shift_;
    w.resize(n);
    for (std::size_t k = 0; k < n; ++k) w[k] = (*v)[perm[k]];
    std::swap(*v, w);
  }
}

double Solver::max_particle_shift(const std::vector<double>& bx, const std::vector<double>& by,
                                  const std::vector<double>& bz) const {
  double d2 = 0.0;
  const std::size_t n = p_.size();
#pragma omp parallel for reduction(max : d2) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = p_.x[i] - bx[i], dy = p_.y[i] - by[i], dz = p_.z[i] - bz[i];
    d2 = std::max(d2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(d2);
}

double Solver::max_cell_shift() const {
  // Static cells never move: only the bodies' cells count. A wall point is its cell's centre
  // plus f l_c with |f| <= sqrt(3)/2 * split_offset_scale (add_view_points), so it moves by at
  // most |dx_c| + that |dl_c|; a cell that grew also reaches further (cutoff k max(l_i, l_c)).
  const std::size_t m = cells_.size() - static_cells_;
  if (cbx_.size() != m) return 1e300;
  const double frac = 0.5 * std::sqrt(3.0) * prm_.split_offset_scale;
  double dmax = 0.0;
  for (std::size_t q = 0; q < m; ++q) {
    const std::size_t c = static_cells_ + q;
    const double dx = cells_.x[c] - cbx_[q], dy = cells_.y[c] - cby_[q], dz = cells_.z[c] - cbz_[q];
    const double dl = cells_.l[c] - cbl_[q];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz) + frac * std::fabs(dl) +
                     prm_.radius_factor * std::max(0.0, dl);
    dmax = std::max(dmax, d);
  }
  return dmax;
}

void Solver::ensure_lists(bool allow_reorder) {
  // Verlet-list reuse: a pair missing from a list was at least (cutoff + skin) apart when the
  // list was built; it cannot have come within the cutoff while the displacements of its two
  // members sum to less than the skin. Fluid-fluid pairs: both particles move (2 max shift);
  // fluid-wall pairs: the particle and, for a body, the wall point (max shift since the wall
  // list was built + max_cell_shift), so a static wall's list lasts about twice as long. Each
  // list is rebuilt only when that may fail, and both stay exact.
  bool need_ff = true, need_fw = true;
  // A refinement stage that changed the particles marks the lists invalid; a count that differs
  // from the lists' rows can only mean the same (checked, so that a stale list is never read).
  if (lists_valid_ && (bx_.size() != p_.size() || bwx_.size() != p_.size())) lists_valid_ = false;
  if (lists_valid_) {
    const double dp = max_particle_shift(bx_, by_, bz_);
    const double dw = max_particle_shift(bwx_, bwy_, bwz_);
    const double dc = cells_.size() ? max_cell_shift() : 0.0;
    need_ff = !(2.0 * dp < skin_);
    need_fw = !(dw + dc < skin_);
    // Several ranks: every rank rebuilds when any must, so that all of them (and a run alone,
    // whose largest displacements are the same) rebuild at the same steps.
    if (domain_) need_ff = domain_->any(need_ff), need_fw = domain_->any(need_fw);
    if (!need_ff && !need_fw) {
      // The lists still hold, but the passes must see moving cells where they are now.
      if (cells_dirty_) refresh_moving_points();
      return;
    }
  }
  // Sorting the particles renumbers them: the fluid list (whose entries are particles) is
  // rebuilt then anyway; a kept wall list only has its rows moved.
  if (need_ff && allow_reorder && !domain_ && prm_.reorder_interval > 0 &&
      steps_ - last_reorder_ >= prm_.reorder_interval) {
    const auto perm = reorder();
    last_reorder_ = steps_;
    if (!need_fw) permute_wall_list(perm);
  }
  const double t0 = fsi::wall_seconds();
  if (need_ff) build_fluid_list();
  if (need_fw) {
    build_wall_list();
  } else if (cells_dirty_) {
    refresh_moving_points();
  }
  lists_valid_ = true;
  list_s_ += fsi::wall_seconds() - t0;
}

// ---- the passes: gather form, each particle writes only its own entries ----

void Solver::viscosity_pass(std::vector<double>& ax, std::vector<double>& ay,
                            std::vector<double>& az) {
  const std::size_t n = p_.size(), nl = spacing_.size();
  const double k = prm_.radius_factor, nu = prm_.viscosity, rho = prm_.density;
  const Dimension dim = prm_.dimension;
  const double d = dim.real();  // Eq. 7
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
      const double coef = 2.0 * d / (lambda0_[lev] * n0_[lev]);
      // The artificial part acts between fluid particles only (no extra wall friction).
      const double art_i = prm_.artificial_viscosity * prm_.sound_speed * li * coef;
      const double sfx = sx, sfy = sy, sfz = sz;
      double wx = 0, wy = 0, wz = 0;
      // Walls (Eq. 35, 37): slip walls take v_c = v_i and add nothing; no-slip walls v_c = v_wall.
      const double inv_vi = 1.0 / dim.volume(li), mi = dim.mass(rho, li);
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

void Solver::pressure_pass(std::vector<double>& gx, std::vector<double>& gy,
                           std::vector<double>& gz) {
  const std::size_t n = p_.size(), nl = spacing_.size();
  const double k = prm_.radius_factor, rho = prm_.density;
  const Dimension dim = prm_.dimension;
  const double d = dim.real();  // Eq. 6
  const Vec3 g = gravity_now();
  const int nt = omp_get_max_threads();
  const auto mode = prm_.wall_pressure;
  const bool clamp = prm_.clamp_negative_pressure;
  const double* acc = cell_acc_.data();  // 3 per cell, zero for static walls
  const bool corr = prm_.gradient_correction && corr_.size() == 6 * n;
  const bool normal_terms = prm_.wall_normal_terms;
  const bool difference = prm_.cross_level_difference;
  static const double kIdentity[6] = {1, 1, 1, 0, 0, 0};
  // y = C x for a symmetric C stored as (xx, yy, zz, xy, xz, yz).
  auto apply = [](const double* cm, double& x, double& y, double& z) {
    const double ax = cm[0] * x + cm[3] * y + cm[4] * z, ay = cm[3] * x + cm[1] * y + cm[5] * z,
                 az = cm[4] * x + cm[5] * y + cm[2] * z;
    x = ax, y = ay, z = az;
  };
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
      const double* cmi = corr ? &corr_[6 * i] : kIdentity;
      double sx = 0, sy = 0, sz = 0;
      double qx = 0, qy = 0, qz = 0, cbx = 0, cby = 0, cbz = 0;  // corrected form only
      double rbx = 0, rby = 0, rbz = 0;  // sum r w / r^2 without C_j (the difference form)
      bool finer_seen = false;           // a point of a finer level within r_e,i
      for (auto q = ff_.start[i]; q < ff_.start[i + 1]; ++q) {
        const std::int32_t j = ff_.idx[q];
        const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, dz = p_.z[j] - zi;
        const std::size_t pr = lev * nl + p_.level[j];
        const double pj = p_.p[j];
        if (!corr) {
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
          continue;
        }
        // Corrected: (P_i C_j + P_j C_i) r w / r^2. Symmetric in i and j, so the pair force keeps
        // its reaction; with P_i = 0 it is C_i sum P_j r w / r^2, which is exact for a linear
        // field.
        double bx = 0, by = 0, bz = 0;         // sum r w / r^2 of this neighbour (times C_j P_i)
        const bool finer = p_.level[j] < lev;  // levels in increasing spacing
        auto point = [&](double ex, double ey, double ez, double pv, double wv) {
          const double r2 = ex * ex + ey * ey + ez * ez;
          if (r2 >= rei2) return;
          finer_seen = finer_seen || finer;
          const double r = std::max(std::sqrt(r2), rfloor);
          const double f = (rei / r - 1.0) * wv / (r * r);
          bx += f * ex, by += f * ey, bz += f * ez;
          qx += pv * f * ex, qy += pv * f * ey, qz += pv * f * ez;
        };
        if (split_m_[pr] == 1) {
          point(dx, dy, dz, pj, vol_ratio_[pr]);
        } else {
          const double vf = vol_ratio_[pr] / static_cast<double>(split_off_[pr].size());
          for (const auto& o : split_off_[pr])
            point(dx + o[0], dy + o[1], dz + o[2],
                  pj + rho * (g[0] * o[0] + g[1] * o[1] + g[2] * o[2]), vf);
        }
        rbx += bx, rby += by, rbz += bz;
        // cross_level_difference: a coarser neighbour's virtual points are the fine lattice
        // continued, and the P_i term weighs them with C_i, not with the coarse particle's C_j
        // (which is not I beside the interface: with it a fine particle there is pushed by
        // P_i sum (C_j - I) r w / r^2, 0.05 rho g in 2D and 0.22 rho g in 3D on ideal lattices).
        apply(difference && p_.level[j] > lev ? cmi : &corr_[6 * static_cast<std::size_t>(j)], bx,
              by, bz);
        cbx += bx, cby += by, cbz += bz;
      }
      if (corr) {  // the P_j part takes C_i once; the P_i part took each C_j
        apply(cmi, qx, qy, qz);
        // SolverParams::cross_level_difference: C_i sum (P_j - P_i) r w / r^2 for a particle
        // that sees a finer level, off the free surface.
        double zx = pi * cbx, zy = pi * cby, zz = pi * cbz;  // the P_i term
        if (finer_seen && difference && !p_.surface[i]) {
          // Along the axes a wall's normal has a component the P_i term stays (it balances the
          // wall's own, the wall's repulsion); along the others it becomes -C_i P_i sum r w / r^2.
          const unsigned keep = n_wall_[i] > 0.0 ? wall_axes_of(i, rei2) : 0u;
          double ux = -p_.p[i] * rbx, uy = -p_.p[i] * rby, uz = -p_.p[i] * rbz;
          apply(cmi, ux, uy, uz);
          if (!(keep & 1u)) zx = ux;
          if (!(keep & 2u)) zy = uy;
          if (!(keep & 4u)) zz = uz;
        }
        sx += qx + zx, sy += qy + zy, sz += qz + zz;
      }
      // Walls (Eq. 34, 36): P_c = P_i, sub-cells hydrostatically corrected; reaction Eq. 41.
      const double inv_vi = 1.0 / dim.volume(li), mi = dim.mass(rho, li);
      const double coef = d / n0_[lev];
      const unsigned keep = normal_terms ? wall_axes_of(i, rei2) : 7u;
      for (auto q = fw_.start[i]; q < fw_.start[i + 1]; ++q) {
        const std::int32_t pt = fw_.idx[q], c = wparent_[pt];
        double cx = 0, cy = 0, cz = 0;
        double vx = 0, vy = 0, vz = 0;  // wall_normal_terms: the (P_c - P_i) part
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
                     if (normal_terms) {  // uniform and varying parts apart (mask below)
                       const double fu = (pi + pw) * w * inv_r2, fv = (pc - pw) * w * inv_r2;
                       cx += fu * ex, cy += fu * ey, cz += fu * ez;
                       vx += fv * ex, vy += fv * ey, vz += fv * ez;
                       return;
                     }
                     const double f = (pi + pc) * w * inv_r2;
                     cx += f * ex, cy += f * ey, cz += f * ez;
                   });
        if (normal_terms) {
          // SolverParams::wall_normal_terms: the uniform part (P_i + P_i) of the wall pressure
          // pushes only along the axes the wall is not invariant in; the part that varies over
          // the wall, P_c - P_i (the mirrored water's own gradient, e.g. rho g along a side
          // wall), acts in full.
          detail::mask_axes(keep, cx, cy, cz);
          cx += vx, cy += vy, cz += vz;
        }
        if (corr) apply(cmi, cx, cy, cz);  // the reaction below gets the same corrected vector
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

unsigned Solver::wall_axes_of(std::size_t i, double rei2) const {
  return detail::wall_axes(fw_.idx.data() + fw_.start[i], fw_.start[i + 1] - fw_.start[i],
                           wpts_.x.data(), wpts_.y.data(), wpts_.z.data(), wparent_.data(), p_.x[i],
                           p_.y[i], p_.z[i], rei2, [this](std::int32_t c, double* n) {
                             n[0] = cells_.nx[c], n[1] = cells_.ny[c], n[2] = cells_.nz[c];
                           });
}

void Solver::reset_force_buffers() {
  const int nt = omp_get_max_threads();
  thread_force_.resize(nt);
  for (auto& tf : thread_force_) tf.assign(3 * cells_.size(), 0.0);
}

void Solver::reduce_cell_forces() {
  const std::size_t m = 3 * cells_.size();
  cell_force_.assign(m, 0.0);
  for (const auto& tf : thread_force_)
    for (std::size_t q = 0; q < m; ++q) cell_force_[q] += tf[q];
  // Several ranks: each cell's force is the sum of its ranks' owned rows' reactions (the order
  // of that sum is the reduction's: results agree with one rank to round-off, not bit for bit).
  if (domain_) domain_->global_sum(cell_force_);
  for (auto& b : bodies_) b.hex->node_forces(cell_force_.data() + 3 * b.first, b.node_force);
}

std::size_t Solver::number_density_pass() {
  n_wall_.resize(p_.size());
  density_pass();
  return ff_.pairs() + fw_.pairs();
}

std::size_t Solver::pressure_gradient_pass(std::vector<double>& gx, std::vector<double>& gy,
                                           std::vector<double>& gz) {
  reset_force_buffers();
  gx.resize(p_.size()), gy.resize(p_.size()), gz.resize(p_.size());
  pressure_pass(gx, gy, gz);  // the corrected form's C_i are the last density pass's
  reduce_cell_forces();       // Eq. 41 forces of this pass (cell_forces(), wall_force())
  return ff_.pairs() + fw_.pairs();
}

void Solver::compute_number_density(double dt) {
  build_lists();
  density_pass(dt);
}

double Solver::step(double dt_limit) {
  if (!(dt_limit > 0)) throw std::invalid_argument("Solver::step: dt_limit must be > 0");
  // Refinement (zones only): split and merge at x^n, every refinement_interval steps; the
  // lists below are then rebuilt if anything changed.
  if (refinement_ && steps_ % prm_.refinement_interval == 0) refinement_stage();
  // Several ranks (domain.hpp): migration and a new halo when a pair might be missed.
  if (domain_) domain_->before_step(*this);
  const std::size_t n = p_.size();
  dt_ = std::min(stable_dt(), dt_limit);
  if (domain_) dt_ = domain_->global_min(dt_);  // one step for all ranks
  const double dt = dt_;
  ensure_lists(true);
  const double t0 = fsi::wall_seconds();
  reset_force_buffers();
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
  if (domain_) domain_->refresh(*this, HaloStage::Predicted);
  pass_s_ += fsi::wall_seconds() - t0;
  std::int64_t evals = static_cast<std::int64_t>(ff_.pairs() + fw_.pairs());
  // The passes at x* need the lists to hold there too (no reordering inside a step).
  ensure_lists(false);
  const double t1 = fsi::wall_seconds();
  // Pressure from n* at x* (Eq. 9, 10, 16, 33), or from the continuity density advanced by dt.
  density_pass(dt);
  if (domain_) domain_->refresh(*this, HaloStage::Pressure);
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
  // Shifting reads its neighbours' x^{n+1} (the free surface's normal): theirs, not the halo's x*.
  if (domain_ && prm_.shifting != SolverParams::Shifting::None)
    domain_->refresh(*this, HaloStage::Corrected);
  shifting_pass(dt, ax, ay, az);  // ax.. hold <grad P>_i
  wall_collision_pass(dt);
  settle(dt);
  if (domain_) domain_->refresh(*this, HaloStage::Stepped);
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
  } else if (out < n) {
    msg << "particle " << p_.id[out] << " left the domain at t = " << t_ << " s, step " << steps_
        << ": position (" << p_.x[out] << ", " << p_.y[out] << ", " << p_.z[out] << ") outside ["
        << prm_.domain_lo[0] << ", " << prm_.domain_hi[0] << "] x [" << prm_.domain_lo[1] << ", "
        << prm_.domain_hi[1] << "] x [" << prm_.domain_lo[2] << ", " << prm_.domain_hi[2] << "]";
  }
  // Several ranks: all of them stop together, with the first failing rank's message.
  if (domain_) domain_->agree(msg.str());
  if (!msg.str().empty()) throw fsi::RunError(msg.str());
}

void Solver::settle(double dt) {
  if (!(t_ < prm_.settle_time) || prm_.settle_damping <= 0.0) return;
  const double zeta = 0.5 * prm_.settle_damping * (1.0 + std::cos(M_PI * t_ / prm_.settle_time));
  const double f = std::exp(-zeta * dt);  // exact decay over the step, stable for any zeta dt
  const std::size_t n = p_.size();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p_.vx[i] *= f;
    p_.vy[i] *= f;
    p_.vz[i] *= f;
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
    e += prm_.dimension.mass(0.5 * prm_.density, p_.l[i]) *
         (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
  return e;
}

double Solver::total_mass() const {
  double m = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) m += prm_.dimension.mass(prm_.density, p_.l[i]);
  return m;
}

}  // namespace mps
