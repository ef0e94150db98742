#include "mps/probes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"

namespace mps {

namespace {
double gnorm(const Solver& s) {
  const auto& g = s.params().gravity;
  return std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
}
}  // namespace

HydrostaticProbe::HydrostaticProbe(const Solver& s, double average_from) : from_(average_from) {
  const auto& p = s.particles();
  double zlo = 1e300, zhi = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    zlo = std::min(zlo, p.z[i] - 0.5 * p.l[i]);
    zhi = std::max(zhi, p.z[i] + 0.5 * p.l[i]);
  }
  z0_ = zlo;
  H_ = zhi - zlo;
  rho_g_ = s.params().density * gnorm(s);
  MgH_ = s.total_mass() * gnorm(s) * H_;
  // Normal class of each cell: an axis when the normal is (within 1e-6) a unit axis vector.
  const auto& c = s.cells();
  cell_class_.assign(c.size(), kFaceClasses - 1);
  for (const auto& w : s.walls()) wall_names_.push_back(w.name);
  face_sum_.assign(wall_names_.size(), {});
  face_cells_.assign(wall_names_.size(), {});
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
    for (int a = 0; a < 3; ++a)
      if (std::fabs(std::fabs(n[a]) - 1.0) < 1e-6) cell_class_[k] = 2 * a + (n[a] > 0 ? 1 : 0);
    ++face_cells_[c.wall[k]][cell_class_[k]];
  }
}

std::vector<double> HydrostaticProbe::sample(const Solver& s) {
  const auto& p = s.particles();
  // Bottom layer: particles whose centre lies within one of their spacings of the floor.
  double sp = 0, sref = 0, se2 = 0;
  long nb = 0, ni = 0;
  const std::size_t nl = s.spacings().size();
  std::vector<double> lsum(nl, 0.0);
  std::vector<long> lcount(nl, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double ref = rho_g_ * (H_ - (p.z[i] - z0_));
    if (p.z[i] - z0_ < p.l[i]) {
      sp += p.p[i];
      sref += ref;
      ++nb;
    }
    if (!p.surface[i]) {
      se2 += (p.p[i] - ref) * (p.p[i] - ref);
      ++ni;
      lsum[p.level[i]] += p.p[i] - ref;
      ++lcount[p.level[i]];
    }
  }
  const double bottom = nb > 0 ? sp / sref - 1.0 : 0.0;
  const double rms = ni > 0 ? std::sqrt(se2 / ni) / (rho_g_ * H_) : 0.0;
  const double ke = s.kinetic_energy() / MgH_;
  ke_max_ = std::max(ke_max_, ke);
  ke_last_ = ke;
  if (s.time() >= from_) {
    sum_bottom_ += bottom;
    sum_rms_ += rms;
    ++samples_;
    level_sum_.resize(nl, 0.0);
    level_samples_.resize(nl, 0);
    for (std::size_t l = 0; l < nl; ++l)
      if (lcount[l] > 0) {
        level_sum_[l] += lsum[l] / lcount[l] / (rho_g_ * H_);
        ++level_samples_[l];
      }
    const auto& f = s.cell_forces();
    const auto& c = s.cells();
    // Walls and cells of bodies added after construction count as "other".
    for (std::size_t w = wall_names_.size(); w < s.walls().size(); ++w) {
      wall_names_.push_back(s.walls()[w].name);
      face_sum_.push_back({});
      face_cells_.push_back({});
      face_cells_.back()[kFaceClasses - 1] = 1;
    }
    for (std::size_t k = 0; k < c.size() && 3 * k + 2 < f.size(); ++k) {
      const int cls = k < cell_class_.size() ? cell_class_[k] : kFaceClasses - 1;
      auto& acc = face_sum_.at(c.wall[k]);
      for (int a = 0; a < 3; ++a) acc[3 * cls + a] += f[3 * k + a];
    }
  }
  return {bottom, rms, ke};
}

void HydrostaticProbe::summarise(fsi::Json& j) const {
  j.set("water_depth_m", H_);
  j.set("average_from_s", from_);
  j.set("bottom_pressure_rel_error", samples_ ? sum_bottom_ / samples_ : std::nan(""));
  j.set("pressure_rms_rel_error", samples_ ? sum_rms_ / samples_ : std::nan(""));
  std::vector<double> by_level(level_sum_.size());
  for (std::size_t l = 0; l < by_level.size(); ++l)
    by_level[l] = level_samples_[l] ? level_sum_[l] / level_samples_[l] : std::nan("");
  // In the order of spacings_m; the difference of two levels is the step between them.
  j.set("pressure_rel_error_by_level", by_level);
  j.set("kinetic_energy_final_over_MgH", ke_last_);
  j.set("kinetic_energy_max_over_MgH", ke_max_);
  static const char* names[kFaceClasses] = {"x-", "x+", "y-", "y+", "z-", "z+", "other"};
  fsi::Json faces;
  for (std::size_t w = 0; w < wall_names_.size(); ++w) {
    fsi::Json e;
    for (int k = 0; k < kFaceClasses; ++k) {
      if (face_cells_[w][k] == 0) continue;
      std::vector<double> v(3);
      for (int a = 0; a < 3; ++a) v[a] = samples_ ? face_sum_[w][3 * k + a] / samples_ : 0.0;
      e.set(names[k], v);
    }
    faces.set(wall_names_[w], e);
  }
  // Force (N) averaged over the window per wall and cell normal class (the normal points into
  // the fluid: a tank's floor is "z+", a block's bottom face "z-").
  j.set("wall_faces_force_avg_N", faces);
}

DamBreakProbe::DamBreakProbe(const Solver& s, double length_scale) : L_(length_scale) {
  const auto& p = s.particles();
  x0_ = 1e300;
  z0_ = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    x0_ = std::min(x0_, p.x[i] - 0.5 * p.l[i]);
    z0_ = std::min(z0_, p.z[i] - 0.5 * p.l[i]);
  }
  tscale_ = std::sqrt(2.0 * gnorm(s) / L_);
}

std::vector<double> DamBreakProbe::sample(const Solver& s) {
  const auto& p = s.particles();
  // The leading edge on the floor: particles within two spacings of the floor that are not
  // isolated droplets (n > half of n0), their outer face x + l/2.
  double front = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.z[i] - z0_ < 2.0 * p.l[i] && p.n[i] > 0.5 * s.n0(p.level[i]))
      front = std::max(front, p.x[i] + 0.5 * p.l[i] - x0_);
  t_.push_back(s.time());
  front_.push_back(front);
  return {front, s.time() * tscale_, front / L_};
}

void DamBreakProbe::add_reference(const std::string& name, const std::string& path) {
  // Every row is checked (fsi::read_number_pairs): a row of text, a NaN or a third column used
  // to be dropped without a word, and a directory read as "no data rows".
  Reference r{name, path, {}, {}};
  std::vector<std::pair<double, double>> rows;
  for (const auto& p : fsi::read_number_pairs(path, "reference curve")) rows.push_back({p.x, p.y});
  if (rows.size() < 2)
    throw fsi::InputError(path + ": reference '" + name + "': " + std::to_string(rows.size()) +
                          " data row" + (rows.size() == 1 ? "" : "s") +
                          ", a curve needs at least 2 (t, front)");
  std::sort(rows.begin(), rows.end());
  for (auto& [a, b] : rows) r.t.push_back(a), r.z.push_back(b);
  refs_.push_back(r);
}

void DamBreakProbe::summarise(fsi::Json& j) const {
  j.set("length_scale_m", L_);
  if (!front_.empty()) j.set("front_final_over_L", front_.back() / L_);
  fsi::Json cmp;
  for (const auto& r : refs_) {
    // Interpolate the simulated front at the reference times inside the simulated range.
    double se = 0.0, tmin = 1e300, tmax = -1e300;
    long n = 0;
    for (std::size_t q = 0; q < r.t.size(); ++q) {
      const double tr = r.t[q] / tscale_;
      if (t_.empty() || tr < t_.front() || tr > t_.back()) continue;
      const auto it = std::lower_bound(t_.begin(), t_.end(), tr);
      std::size_t k = static_cast<std::size_t>(it - t_.begin());
      double f;
      if (k == 0) {
        f = front_[0];
      } else {
        const double a = (tr - t_[k - 1]) / (t_[k] - t_[k - 1]);
        f = front_[k - 1] + a * (front_[k] - front_[k - 1]);
      }
      const double e = f / L_ - r.z[q];
      se += e * e;
      ++n;
      tmin = std::min(tmin, r.t[q]);
      tmax = std::max(tmax, r.t[q]);
    }
    fsi::Json e;
    e.set("file", r.path);
    e.set("points", static_cast<std::int64_t>(n));
    e.set("front_rmse_over_L", n ? std::sqrt(se / n) : std::nan(""));
    e.set("t_scaled_range", std::vector<double>{n ? tmin : 0.0, n ? tmax : 0.0});
    cmp.set(r.name, e);
  }
  j.set("front_vs_reference", cmp);
}

namespace {
// Signed volume x 6 of the tetrahedron (a, b, c, d).
double vol6(const double* a, const double* b, const double* c, const double* d) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
         u[2] * (v[0] * w[1] - v[1] * w[0]);
}
// The six faces of a hexahedron in VTK order.
const int kFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                          {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

// Of the body's surface faces of hexahedron `hex` (VTK order; `surface` flags its six faces),
// the one that the point q lies farthest beyond: its outward unit normal. For q outside the
// body, the face through which a particle went in or came out. A cell with no surface face
// (inside the body) uses all six.
std::array<double, 3> exit_face_normal(const double* q, const std::vector<double>& x,
                                       const std::uint32_t* hex, const std::uint8_t* surface) {
  const bool any = surface[0] | surface[1] | surface[2] | surface[3] | surface[4] | surface[5];
  double hc[3] = {0, 0, 0};
  for (int v = 0; v < 8; ++v)
    for (int a = 0; a < 3; ++a) hc[a] += 0.125 * x[3 * hex[v] + a];
  std::array<double, 3> best{0, 0, 0};
  double best_d = -1e300;
  for (int k = 0; k < 6; ++k) {
    if (any && !surface[k]) continue;
    const int* f = kFaces[k];
    const double* P[4] = {&x[3 * hex[f[0]]], &x[3 * hex[f[1]]], &x[3 * hex[f[2]]],
                          &x[3 * hex[f[3]]]};
    double fc[3], d1[3], d2[3];
    for (int a = 0; a < 3; ++a) {
      fc[a] = 0.25 * (P[0][a] + P[1][a] + P[2][a] + P[3][a]);
      d1[a] = P[2][a] - P[0][a], d2[a] = P[3][a] - P[1][a];
    }
    std::array<double, 3> n{d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2],
                            d1[0] * d2[1] - d1[1] * d2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0)) continue;
    double out = 0;
    for (int a = 0; a < 3; ++a) n[a] /= len, out += (fc[a] - hc[a]) * n[a];
    if (out < 0)
      for (auto& v : n) v = -v;
    double d = 0;
    for (int a = 0; a < 3; ++a) d += (q[a] - fc[a]) * n[a];
    if (d > best_d) best_d = d, best = n;
  }
  return best;
}

// The point q inside or on the positively oriented tetrahedron (a, b, c, d): a point on a face
// shared by two cells is inside the body, not between two of its cells.
bool in_tet(const double* q, const double* a, const double* b, const double* c, const double* d) {
  return vol6(q, b, c, d) >= 0 && vol6(a, q, c, d) >= 0 && vol6(a, b, q, d) >= 0 &&
         vol6(a, b, c, q) >= 0;
}
}  // namespace

std::vector<double> PenetrationProbe::sample(const Particles& p, const HexBody& body, double t) {
  const auto& x = body.positions();
  const auto& hx = body.connectivity();
  const std::size_t m = body.cells();
  if (surface_.size() != 6 * m) {
    // The body's surface faces: those no other cell shares (the connectivity does not change).
    std::map<std::array<std::uint32_t, 4>, int> count;
    auto key = [&](std::size_t c, int k) {
      std::array<std::uint32_t, 4> f;
      for (int v = 0; v < 4; ++v) f[v] = hx[8 * c + kFaces[k][v]];
      std::sort(f.begin(), f.end());
      return f;
    };
    for (std::size_t c = 0; c < m; ++c)
      for (int k = 0; k < 6; ++k) ++count[key(c, k)];
    surface_.assign(6 * m, 0);
    for (std::size_t c = 0; c < m; ++c)
      for (int k = 0; k < 6; ++k) surface_[6 * c + k] = count[key(c, k)] == 1;
  }
  // Bounding boxes of the cells, binned on a grid of the largest box extent.
  std::vector<std::array<double, 6>> box(m);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, h = 0;
  for (std::size_t c = 0; c < m; ++c) {
    auto& b = box[c];
    b = {1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (int q = 0; q < 8; ++q)
      for (int a = 0; a < 3; ++a) {
        const double v = x[3 * hx[8 * c + q] + a];
        b[a] = std::min(b[a], v), b[3 + a] = std::max(b[3 + a], v);
      }
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], b[a]), hi[a] = std::max(hi[a], b[3 + a]);
      h = std::max(h, b[3 + a] - b[a]);
    }
  }
  long inside = 0;
  std::vector<std::int64_t> now;  // ids of the particles inside now
  if (m > 0 && h > 0) {
    int n[3];
    for (int a = 0; a < 3; ++a) n[a] = std::max(1, int(std::ceil((hi[a] - lo[a]) / h)));
    auto bin = [&](int i, int j, int k) { return (std::size_t(k) * n[1] + j) * n[0] + i; };
    auto idx = [&](double v, int a) {
      return std::clamp(int(std::floor((v - lo[a]) / h)), 0, n[a] - 1);
    };
    const std::size_t nb = std::size_t(n[0]) * n[1] * n[2];
    bin_start_.assign(nb + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {  // count, then fill (CSR)
      std::vector<std::uint32_t> fill(bin_start_.begin(), bin_start_.end() - 1);
      if (pass == 1) bin_cells_.resize(bin_start_.back());
      for (std::size_t c = 0; c < m; ++c)
        for (int k = idx(box[c][2], 2); k <= idx(box[c][5], 2); ++k)
          for (int j = idx(box[c][1], 1); j <= idx(box[c][4], 1); ++j)
            for (int i = idx(box[c][0], 0); i <= idx(box[c][3], 0); ++i) {
              if (pass == 0)
                ++bin_start_[bin(i, j, k) + 1];
              else
                bin_cells_[fill[bin(i, j, k)]++] = std::uint32_t(c);
            }
      if (pass == 0)
        for (std::size_t b = 0; b < nb; ++b) bin_start_[b + 1] += bin_start_[b];
    }
    static const int tets[6][2] = {{1, 2}, {2, 3}, {3, 7}, {7, 4}, {4, 5}, {5, 1}};
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double q[3] = {p.x[i], p.y[i], p.z[i]};
      if (q[0] < lo[0] || q[0] > hi[0] || q[1] < lo[1] || q[1] > hi[1] || q[2] < lo[2] ||
          q[2] > hi[2])
        continue;
      const std::size_t b = bin(idx(q[0], 0), idx(q[1], 1), idx(q[2], 2));
      bool in = false;
      std::uint32_t cell = 0;
      for (std::uint32_t k = bin_start_[b]; k < bin_start_[b + 1] && !in; ++k) {
        const std::uint32_t c = bin_cells_[k];
        cell = c;
        const auto& bc = box[c];
        if (q[0] < bc[0] || q[0] > bc[3] || q[1] < bc[1] || q[1] > bc[4] || q[2] < bc[2] ||
            q[2] > bc[5])
          continue;
        auto P = [&](int v) { return &x[3 * hx[8 * c + v]]; };
        for (const auto& tt : tets)
          if (in_tet(q, P(0), P(tt[0]), P(tt[1]), P(6))) in = true;
      }
      if (!in) continue;
      ++inside;
      now.push_back(p.id[i]);
      const auto it = std::lower_bound(ever_.begin(), ever_.end(), p.id[i]);
      if (it == ever_.end() || *it != p.id[i]) ever_.insert(it, p.id[i]);
      auto f = inside_.find(p.id[i]);
      if (f != inside_.end()) {
        f->second.cell = cell;
      } else if (std::size_t(3 * p.id[i] + 2) < prev_.size()) {
        // Entered since the last sample: by the face its previous position lies beyond.
        inside_[p.id[i]] = {
            cell, exit_face_normal(&prev_[3 * p.id[i]], x, &hx[8 * cell], &surface_[6 * cell])};
      } else {
        inside_[p.id[i]] = {cell, {0, 0, 0}};  // inside from the start: no entry face
      }
    }
  }
  // Those inside at the previous sample and outside now have left: through which face?
  std::sort(now.begin(), now.end());
  std::vector<std::int64_t> left;
  for (const auto& e : inside_)
    if (!std::binary_search(now.begin(), now.end(), e.first)) left.push_back(e.first);
  if (!left.empty()) {
    std::unordered_map<std::int64_t, std::size_t> index;  // id -> current index
    for (std::size_t i = 0; i < p.size(); ++i) index[p.id[i]] = i;
    for (const std::int64_t id : left) {
      const auto& e = inside_.at(id);
      const auto ix = index.find(id);
      if (ix != index.end() && e.cell < m) {
        const std::size_t i = ix->second;
        const double q[3] = {p.x[i], p.y[i], p.z[i]};
        const auto n_out = exit_face_normal(q, x, &hx[8 * e.cell], &surface_[6 * e.cell]);
        const auto& n_in = e.n_in;
        if (n_in[0] * n_out[0] + n_in[1] * n_out[1] + n_in[2] * n_out[2] < -0.5) {
          ++through_;
          if (first_through_t_ < 0) first_through_t_ = t;
        }
      }
      inside_.erase(id);
    }
  }
  // Positions by particle id, for the next sample's entry faces.
  std::int64_t idmax = -1;
  for (std::size_t i = 0; i < p.size(); ++i) idmax = std::max(idmax, p.id[i]);
  prev_.resize(3 * std::size_t(idmax + 1));
  for (std::size_t i = 0; i < p.size(); ++i) {
    double* q = &prev_[3 * p.id[i]];
    q[0] = p.x[i], q[1] = p.y[i], q[2] = p.z[i];
  }
  ++samples_;
  if (inside > 0) {
    ++steps_with_;
    if (first_t_ < 0) first_t_ = t;
  }
  max_inside_ = std::max(max_inside_, inside);
  return {double(inside), double(through_)};
}

void PenetrationProbe::summarise(fsi::Json& j) const {
  fsi::Json e;
  e.set("samples", static_cast<std::int64_t>(samples_));
  e.set("max_particles_inside", static_cast<std::int64_t>(max_inside_));
  e.set("particles_ever_inside", static_cast<std::int64_t>(ever_.size()));
  e.set("steps_with_particles_inside", static_cast<std::int64_t>(steps_with_));
  e.set("first_inside_t", first_t_ >= 0 ? fsi::Json::Value(first_t_) : fsi::Json::Value(nullptr));
  e.set("particles_through", static_cast<std::int64_t>(through_));
  e.set("first_through_t",
        first_through_t_ >= 0 ? fsi::Json::Value(first_through_t_) : fsi::Json::Value(nullptr));
  j.set("penetration", e);
}

}  // namespace mps
