// The solver's checkpoint (Solver::save_state / load_state): what a restarted run needs so that
// its next step is bit for bit the step the saved run took.
//
// The particles are saved in their current (sorted) order with every array a pass reads. The
// candidate lists are kept between steps while they stay exact (Solver::ensure_lists), so the
// order in which a pass sums a particle's neighbours, and with it the last bit of every sum,
// depends on where and when the lists were last built. The fluid-fluid list (about 60 % of a
// checkpoint's bytes if stored) is rebuilt on restore from the positions it was built at: the
// particle order has not changed since (reordering happens only right before a fluid-list
// build) and the build is deterministic; its pair count and hash are saved and checked. The
// fluid-wall list is saved as it is (its wall points may have moved since its build). Both
// with the positions they were built at and the step of the last reordering. The static walls'
// points are rebuilt (a function of the case alone); the moving bodies' points are saved, since
// they are split at the body's shape of the last wall-list build. Arrays a step recomputes before
// reading them (pressure-gradient corrections, <grad C>, the shifts, per-thread forces) are not
// saved. A new array that a step reads before writing must be added here, or the restart tests
// (tests/fluid_mps/test_checkpoint.cc) fail.
#include <algorithm>
#include <string>

#include "fsi/error.hpp"
#include "fsi/state.hpp"
#include "mps/draft_probe.hpp"
#include "mps/entry_surface_probe.hpp"
#include "mps/probes.hpp"
#include "mps/solver.hpp"

namespace mps {

namespace {
// FNV-1a over a list's rows and entries: the check that a rebuilt list is the saved one.
std::int64_t list_hash(const NeighborList& l) {
  std::uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](std::uint64_t v) {
    for (int b = 0; b < 8; ++b) h = (h ^ ((v >> (8 * b)) & 0xffu)) * 1099511628211ull;
  };
  for (auto s : l.start) mix(static_cast<std::uint64_t>(s));
  for (auto j : l.idx) mix(static_cast<std::uint32_t>(j));
  return static_cast<std::int64_t>(h);
}
using I64 = std::vector<std::int64_t>;
using I32 = std::vector<std::int32_t>;
using F64 = std::vector<double>;
}  // namespace

void Solver::save_state(fsi::State& st) const {
  const std::string P = "fluid/";
  // Particles.
  st.put(P + "particles/x", p_.x);
  st.put(P + "particles/y", p_.y);
  st.put(P + "particles/z", p_.z);
  st.put(P + "particles/vx", p_.vx);
  st.put(P + "particles/vy", p_.vy);
  st.put(P + "particles/vz", p_.vz);
  st.put(P + "particles/p", p_.p);
  st.put(P + "particles/n", p_.n);
  st.put(P + "particles/rho", p_.rho);
  st.put(P + "particles/l", p_.l);
  st.put(P + "particles/level", p_.level);
  st.put(P + "particles/surface", p_.surface);
  st.put(P + "particles/id", p_.id);
  st.put(P + "particles/n_wall", n_wall_);
  if (refinement_) {
    // Refinement zones change the particle count: the saved arrays define the particles, with
    // their home levels and the next id a split hands out.
    st.put(P + "particles/home", p_.home);
    st.put_int(P + "refinement/next_id", next_id_);
    st.put(P + "refinement/counts",
           I64{refined_.splits, refined_.children, refined_.merges, refined_.merged});
  }
  // Clock and counters (summary.json covers the whole run).
  st.put_real(P + "t", t_);
  st.put_real(P + "dt", dt_);
  st.put_int(P + "steps", steps_);
  st.put_int(P + "pair_evaluations", pair_evals_);
  st.put_real(P + "pass_s", pass_s_);
  st.put_real(P + "list_s", list_s_);
  st.put_real(P + "max_shift", max_shift_);
  st.put_int(P + "collisions", static_cast<std::int64_t>(collisions_));
  st.put_int(P + "list_builds", list_builds_);
  st.put_int(P + "wall_list_builds", wall_list_builds_);
  st.put_int(P + "last_reorder", last_reorder_);
  st.put_int(P + "lists_valid", lists_valid_ ? 1 : 0);
  st.put_int(P + "cells_dirty", cells_dirty_ ? 1 : 0);
  // Candidate lists and where they were built (the fluid list as its size and hash only).
  st.put(P + "lists/ff_check", I64{static_cast<std::int64_t>(ff_.pairs()), list_hash(ff_)});
  st.put(P + "lists/fw_start", fw_.start);
  st.put(P + "lists/fw_idx", fw_.idx);
  st.put(P + "lists/bx", bx_);
  st.put(P + "lists/by", by_);
  st.put(P + "lists/bz", bz_);
  st.put(P + "lists/bwx", bwx_);
  st.put(P + "lists/bwy", bwy_);
  st.put(P + "lists/bwz", bwz_);
  st.put(P + "lists/cbx", cbx_);
  st.put(P + "lists/cby", cby_);
  st.put(P + "lists/cbz", cbz_);
  st.put(P + "lists/cbl", cbl_);
  // Walls: the bodies, the moving wall points. (The cells' forces of the last step are not
  // saved: a step recomputes them before anything reads them.)
  st.put_int(P + "walls/cells", static_cast<std::int64_t>(cells_.size()));
  st.put_int(P + "walls/static_points", static_cast<std::int64_t>(static_pts_));
  st.put_int(P + "walls/bodies", static_cast<std::int64_t>(bodies_.size()));
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const std::string B = P + "walls/body" + std::to_string(b) + "/";
    const auto& h = *bodies_[b].hex;
    st.put(B + "x", h.positions());
    st.put(B + "v", h.velocities());
    st.put(B + "a", h.accelerations());
    st.put(B + "node_force", bodies_[b].node_force);
  }
  const std::size_t m0 = static_pts_, m1 = wpts_.size();
  const auto tail = [&](const std::vector<double>& v) {
    return F64(v.begin() + std::min(m0, v.size()), v.begin() + std::min(m1, v.size()));
  };
  const std::string W = P + "walls/moving_points/";
  st.put(W + "x", tail(wpts_.x));
  st.put(W + "y", tail(wpts_.y));
  st.put(W + "z", tail(wpts_.z));
  st.put(W + "l", tail(wpts_.l));
  st.put(W + "volume", tail(wpts_.volume));
  st.put(W + "vx", tail(wpts_.vx));
  st.put(W + "vy", tail(wpts_.vy));
  st.put(W + "vz", tail(wpts_.vz));
  st.put(W + "nx", tail(wpts_.nx));
  st.put(W + "ny", tail(wpts_.ny));
  st.put(W + "nz", tail(wpts_.nz));
  st.put(W + "wall", I32(wpts_.wall.begin() + m0, wpts_.wall.begin() + m1));
  st.put(W + "parent", I32(wparent_.begin() + m0, wparent_.begin() + m1));
  st.put(W + "fx", wfx_);
  st.put(W + "fy", wfy_);
  st.put(W + "fz", wfz_);
  st.put(W + "vf", wvf_);
  I64 mb(moving_begin_.begin(), moving_begin_.end());
  st.put(W + "begin", mb);
}

void Solver::load_state(const fsi::State& st) {
  const std::string P = "fluid/";
  const auto n = st.get<double>(P + "particles/x").size();
  const auto mismatch = [&](const std::string& what, std::size_t saved, std::size_t here) {
    throw fsi::InputError(st.source + ": the checkpoint has " + std::to_string(saved) + " " + what +
                          ", this case " + std::to_string(here));
  };
  // With refinement zones the count is the saved run's (splits and merges change it); without,
  // it must be the case's.
  if (n != p_.size() && !refinement_) mismatch("particles", n, p_.size());
  if (static_cast<std::size_t>(st.integer(P + "walls/bodies")) != bodies_.size())
    mismatch("bodies", st.integer(P + "walls/bodies"), bodies_.size());
  if (static_cast<std::size_t>(st.integer(P + "walls/cells")) != cells_.size())
    mismatch("ghost cells", st.integer(P + "walls/cells"), cells_.size());
  p_.x = st.get<double>(P + "particles/x", n);
  p_.y = st.get<double>(P + "particles/y", n);
  p_.z = st.get<double>(P + "particles/z", n);
  p_.vx = st.get<double>(P + "particles/vx", n);
  p_.vy = st.get<double>(P + "particles/vy", n);
  p_.vz = st.get<double>(P + "particles/vz", n);
  p_.p = st.get<double>(P + "particles/p", n);
  p_.n = st.get<double>(P + "particles/n", n);
  p_.rho = st.get<double>(P + "particles/rho", n);
  p_.l = st.get<double>(P + "particles/l", n);
  p_.level = st.get<std::int32_t>(P + "particles/level", n);
  p_.surface = st.get<std::uint8_t>(P + "particles/surface", n);
  p_.id = st.get<std::int64_t>(P + "particles/id", n);
  n_wall_ = st.get<double>(P + "particles/n_wall", n);
  if (refinement_) {
    p_.home = st.get<std::int32_t>(P + "particles/home", n);
    next_id_ = st.integer(P + "refinement/next_id");
    const auto& c = st.get<std::int64_t>(P + "refinement/counts", 4);
    refined_ = {c[0], c[1], c[2], c[3]};
  } else {
    p_.home = p_.level;
  }
  t_ = st.real(P + "t");
  dt_ = st.real(P + "dt");
  steps_ = st.integer(P + "steps");
  pair_evals_ = st.integer(P + "pair_evaluations");
  pass_s_ = st.real(P + "pass_s");
  list_s_ = st.real(P + "list_s");
  max_shift_ = st.real(P + "max_shift");
  collisions_ = static_cast<std::size_t>(st.integer(P + "collisions"));
  list_builds_ = st.integer(P + "list_builds");
  wall_list_builds_ = st.integer(P + "wall_list_builds");
  last_reorder_ = st.integer(P + "last_reorder");
  fw_.start = st.get<std::int64_t>(P + "lists/fw_start");
  fw_.idx = st.get<std::int32_t>(P + "lists/fw_idx");
  bx_ = st.get<double>(P + "lists/bx");
  by_ = st.get<double>(P + "lists/by");
  bz_ = st.get<double>(P + "lists/bz");
  bwx_ = st.get<double>(P + "lists/bwx");
  bwy_ = st.get<double>(P + "lists/bwy");
  bwz_ = st.get<double>(P + "lists/bwz");
  cbx_ = st.get<double>(P + "lists/cbx");
  cby_ = st.get<double>(P + "lists/cby");
  cbz_ = st.get<double>(P + "lists/cbz");
  cbl_ = st.get<double>(P + "lists/cbl");
  const bool lists = st.integer(P + "lists_valid") != 0;
  if (lists && (fw_.start.size() != n + 1 || bx_.size() != n || bwx_.size() != n))
    throw fsi::InputError(st.source + ": candidate lists do not match the particles");
  if (lists) {
    fluid_grids_.build(bx_.data(), by_.data(), bz_.data(), p_.l.data(), n, prm_.radius_factor,
                       skin_);
    build_candidates(bx_.data(), by_.data(), bz_.data(), p_.l.data(), n, bx_.data(), by_.data(),
                     bz_.data(), p_.l.data(), fluid_grids_, prm_.radius_factor, skin_, true, ff_);
    const auto& check = st.get<std::int64_t>(P + "lists/ff_check", 2);
    if (static_cast<std::int64_t>(ff_.pairs()) != check[0] || list_hash(ff_) != check[1])
      throw fsi::RunError(st.source +
                          ": the fluid list rebuilt from the checkpoint differs from "
                          "the saved run's (" +
                          std::to_string(ff_.pairs()) + " pairs, saved " +
                          std::to_string(check[0]) + ")");
  }
  // Bodies: their states place their cells (and accelerations) as the saved run had them.
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const std::string B = P + "walls/body" + std::to_string(b) + "/";
    const std::size_t m = 3 * bodies_[b].hex->nodes();
    set_body_state(static_cast<int>(b), st.get<double>(B + "x", m), st.get<double>(B + "v", m),
                   st.get<double>(B + "a", m));
    bodies_[b].node_force = st.get<double>(B + "node_force", m);
  }
  // Static wall points: rebuilt from the case (as the saved run built them), then the moving
  // points as they were saved.
  if (!static_views_valid_ || static_cells_ != first_moving_cell()) build_static_views();
  if (static_cast<std::size_t>(st.integer(P + "walls/static_points")) != static_pts_)
    mismatch("static wall points", st.integer(P + "walls/static_points"), static_pts_);
  const std::string W = P + "walls/moving_points/";
  const auto& mx = st.get<double>(W + "x");
  const std::size_t m = mx.size();
  wpts_.truncate(static_pts_);
  wparent_.resize(static_pts_);
  const auto& wall = st.get<std::int32_t>(W + "wall", m);
  const auto& parent = st.get<std::int32_t>(W + "parent", m);
  for (std::size_t k = 0; k < m; ++k) {
    if (parent[k] < 0 || static_cast<std::size_t>(parent[k]) >= cells_.size())
      throw fsi::InputError(st.source + ": a moving wall point of an unknown cell");
    wpts_.add(mx[k], 0, 0, 0, wall[k]);
    wparent_.push_back(parent[k]);
  }
  // add() derives l from the volume; the saved l is the one of the last build (the volume may
  // have been refreshed since), so every array is set from the file.
  const auto put_tail = [&](std::vector<double>& v, const char* key) {
    const auto& s = st.get<double>(W + key, m);
    std::copy(s.begin(), s.end(), v.begin() + static_pts_);
  };
  put_tail(wpts_.y, "y");
  put_tail(wpts_.z, "z");
  put_tail(wpts_.l, "l");
  put_tail(wpts_.volume, "volume");
  put_tail(wpts_.vx, "vx");
  put_tail(wpts_.vy, "vy");
  put_tail(wpts_.vz, "vz");
  put_tail(wpts_.nx, "nx");
  put_tail(wpts_.ny, "ny");
  put_tail(wpts_.nz, "nz");
  wfx_ = st.get<double>(W + "fx");
  wfy_ = st.get<double>(W + "fy");
  wfz_ = st.get<double>(W + "fz");
  wvf_ = st.get<double>(W + "vf");
  const auto& mb = st.get<std::int64_t>(W + "begin");
  moving_begin_.assign(mb.begin(), mb.end());
  // After set_body_state (which marks the cells dirty): the flag as the saved run had it.
  cells_dirty_ = st.integer(P + "cells_dirty") != 0;
  lists_valid_ = lists;
}

// ---- the probes: what they accumulated over the run so far (their constructors take the rest
// from the case and the initial particles, as in the saved run) ----

void HydrostaticProbe::save(fsi::State& st, const std::string& key) const {
  st.put(key + "/sums", F64{ke_max_, ke_last_, sum_bottom_, sum_rms_});
  st.put_int(key + "/samples", samples_);
  st.put(key + "/level_sum", level_sum_);
  st.put(key + "/level_samples", I64(level_samples_.begin(), level_samples_.end()));
  std::string names;
  F64 faces;
  I64 counts;
  for (std::size_t w = 0; w < wall_names_.size(); ++w) {
    names += wall_names_[w] + "\n";
    faces.insert(faces.end(), face_sum_[w].begin(), face_sum_[w].end());
    counts.insert(counts.end(), face_cells_[w].begin(), face_cells_[w].end());
  }
  st.put_text(key + "/wall_names", names);
  st.put(key + "/face_sum", faces);
  st.put(key + "/face_cells", counts);
}

void HydrostaticProbe::load(const fsi::State& st, const std::string& key) {
  const auto& s = st.get<double>(key + "/sums", 4);
  ke_max_ = s[0], ke_last_ = s[1], sum_bottom_ = s[2], sum_rms_ = s[3];
  samples_ = st.integer(key + "/samples");
  level_sum_.clear(), level_samples_.clear();
  if (st.has(key + "/level_sum")) {  // checkpoints written before 21 Dec 2026 lack it
    const auto& ls = st.get<double>(key + "/level_sum");
    const auto& lc = st.get<std::int64_t>(key + "/level_samples", ls.size());
    level_sum_.assign(ls.begin(), ls.end());
    level_samples_.assign(lc.begin(), lc.end());
  }
  wall_names_.clear();
  const std::string& names = st.text(key + "/wall_names");
  for (std::size_t a = 0, b; (b = names.find('\n', a)) != std::string::npos; a = b + 1)
    wall_names_.push_back(names.substr(a, b - a));
  const std::size_t nw = wall_names_.size();
  const auto& faces = st.get<double>(key + "/face_sum", nw * 3 * kFaceClasses);
  const auto& counts = st.get<std::int64_t>(key + "/face_cells", nw * kFaceClasses);
  face_sum_.assign(nw, {});
  face_cells_.assign(nw, {});
  for (std::size_t w = 0; w < nw; ++w) {
    for (int k = 0; k < 3 * kFaceClasses; ++k) face_sum_[w][k] = faces[w * 3 * kFaceClasses + k];
    for (int k = 0; k < kFaceClasses; ++k)
      face_cells_[w][k] = static_cast<int>(counts[w * kFaceClasses + k]);
  }
}

void DamBreakProbe::save(fsi::State& st, const std::string& key) const {
  st.put(key + "/t", t_);
  st.put(key + "/front", front_);
}

void DamBreakProbe::load(const fsi::State& st, const std::string& key) {
  t_ = st.get<double>(key + "/t");
  front_ = st.get<double>(key + "/front", t_.size());
}

void DraftProbe::save(fsi::State& st, const std::string& key) const {
  st.put(key + "/sums", F64{sum_, sum_surface_, sum_bottom_, rho_g_, s1_, sz_, szz_, sp_, szp_});
  st.put_int(key + "/samples", n_);
}

void DraftProbe::load(const fsi::State& st, const std::string& key) {
  const auto& s = st.get<double>(key + "/sums", 9);
  sum_ = s[0], sum_surface_ = s[1], sum_bottom_ = s[2], rho_g_ = s[3];
  s1_ = s[4], sz_ = s[5], szz_ = s[6], sp_ = s[7], szp_ = s[8];
  n_ = st.integer(key + "/samples");
}

void EntrySurfaceProbe::save(fsi::State& st, const std::string& key) const {
  st.put(key + "/state", F64{level_, level_t_, t_prev_, bottom_prev_, t_contact_});
  st.put_int(key + "/columns", columns_);
}

void EntrySurfaceProbe::load(const fsi::State& st, const std::string& key) {
  const auto& s = st.get<double>(key + "/state", 5);
  level_ = s[0], level_t_ = s[1], t_prev_ = s[2], bottom_prev_ = s[3], t_contact_ = s[4];
  columns_ = static_cast<long>(st.integer(key + "/columns"));
}

void PenetrationProbe::save(fsi::State& st, const std::string& key) const {
  st.put(key + "/ever", ever_);
  // The particles inside now, by id (sorted: the file does not depend on the hash order).
  std::vector<std::int64_t> ids;
  for (const auto& kv : inside_) ids.push_back(kv.first);
  std::sort(ids.begin(), ids.end());
  I64 cells;
  F64 normals;
  for (auto id : ids) {
    const auto& in = inside_.at(id);
    cells.push_back(in.cell);
    normals.insert(normals.end(), in.n_in.begin(), in.n_in.end());
  }
  st.put(key + "/inside_id", ids);
  st.put(key + "/inside_cell", cells);
  st.put(key + "/inside_normal", normals);
  st.put(key + "/prev", prev_);
  st.put(key + "/counts", I64{max_inside_, steps_with_, samples_, through_});
  st.put(key + "/times", F64{first_through_t_, first_t_});
}

void PenetrationProbe::load(const fsi::State& st, const std::string& key) {
  ever_ = st.get<std::int64_t>(key + "/ever");
  const auto& ids = st.get<std::int64_t>(key + "/inside_id");
  const auto& cells = st.get<std::int64_t>(key + "/inside_cell", ids.size());
  const auto& normals = st.get<double>(key + "/inside_normal", 3 * ids.size());
  inside_.clear();
  for (std::size_t k = 0; k < ids.size(); ++k)
    inside_[ids[k]] = Inside{static_cast<std::uint32_t>(cells[k]),
                             {normals[3 * k], normals[3 * k + 1], normals[3 * k + 2]}};
  prev_ = st.get<double>(key + "/prev");
  const auto& c = st.get<std::int64_t>(key + "/counts", 4);
  max_inside_ = c[0], steps_with_ = c[1], samples_ = c[2], through_ = c[3];
  const auto& t = st.get<double>(key + "/times", 2);
  first_through_t_ = t[0], first_t_ = t[1];
}

}  // namespace mps
