#include "water_entry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "fsi/case_file.hpp"
#include "fsi/error.hpp"
#include "fsi/state.hpp"

namespace fsi::rigid {

double Curve::at(double xq) const {
  if (xq <= x.front()) return y.front();
  if (xq >= x.back()) return y.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
  const double w = (xq - x[k - 1]) / (x[k] - x[k - 1]);
  return (1 - w) * y[k - 1] + w * y[k];
}

namespace {

void sort_curve(Curve& c) {
  std::vector<std::size_t> order(c.x.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return c.x[a] < c.x[b]; });
  Curve s;
  s.name = c.name, s.path = c.path;
  for (std::size_t k : order) {
    // Digitised curves can repeat an abscissa: keep the first, interpolation needs x increasing.
    if (!s.x.empty() && c.x[k] <= s.x.back()) continue;
    s.x.push_back(c.x[k]), s.y.push_back(c.y[k]);
  }
  c = std::move(s);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::string t = line;
  for (char& ch : t)
    if (ch == ',' || ch == '\t' || ch == ';') ch = ' ';
  std::istringstream in(t);
  std::vector<std::string> f;
  for (std::string w; in >> w;) f.push_back(w);
  return f;
}

bool to_double(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && end != s.c_str() && std::isfinite(v);
}

}  // namespace

Curve read_curve(const std::string& name, const std::string& path, int skip_rows) {
  // fsi::read_number_pairs refuses a directory, a FIFO, text, NaN, 1e400 and a third column,
  // each with its file and line.
  Curve c;
  c.name = name, c.path = path;
  int skipped = 0;
  for (const auto& p : read_number_pairs(path, "reference curve '" + name + "'")) {
    if (skipped < skip_rows) {
      ++skipped;
      continue;
    }
    c.x.push_back(p.x), c.y.push_back(p.y);
  }
  sort_curve(c);
  if (c.x.size() < 2) throw InputError(path + ": reference curve '" + name + "' has < 2 points");
  return c;
}

Curve read_csv_columns(const std::string& name, const std::string& path, const std::string& xcol,
                       const std::string& ycol) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read " + name);
  std::string header;
  std::getline(in, header);
  const auto h = split_fields(header);
  const auto ix = std::find(h.begin(), h.end(), xcol) - h.begin();
  const auto iy = std::find(h.begin(), h.end(), ycol) - h.begin();
  if (ix == static_cast<long>(h.size()) || iy == static_cast<long>(h.size()))
    throw InputError(path + ": " + name + " has no columns '" + xcol + "' and '" + ycol + "'");
  Curve c;
  c.name = name, c.path = path;
  for (std::string line; std::getline(in, line);) {
    const auto f = split_fields(line);
    double x = 0, y = 0;
    if (static_cast<long>(f.size()) <= std::max(ix, iy) || !to_double(f[ix], x) ||
        !to_double(f[iy], y))
      continue;  // a NaN row (before impact) or a truncated last line of a failed run
    c.x.push_back(x), c.y.push_back(y);
  }
  sort_curve(c);
  if (c.x.size() < 2) throw InputError(path + ": " + name + " has < 2 rows");
  return c;
}

CurveError compare_curves(const Curve& a, const Curve& b, int samples) {
  CurveError e;
  if (a.x.size() < 2 || b.x.size() < 2) return e;
  e.from = std::max(a.x_min(), b.x_min());
  e.to = std::min(a.x_max(), b.x_max());
  if (!(e.to > e.from)) return e;
  e.overlap = true;
  double s2 = 0;
  for (int k = 0; k < samples; ++k) {
    const double x = e.from + (e.to - e.from) * k / (samples - 1);
    const double d = a.at(x) - b.at(x);
    s2 += d * d;
    e.max_abs = std::max(e.max_abs, std::abs(d));
  }
  e.rmse = std::sqrt(s2 / samples);
  return e;
}

WaterEntryProbe::WaterEntryProbe(const CaseFile& c, double lowest_z0, double g) {
  const std::string k = "structure.water_entry";
  surface_z_ = c.get_double(k + ".surface_z");
  D_ = c.get_positive(k + ".diameter");
  z_low0_ = lowest_z0;
  c.require(g > 0, "gravity", "the water entry's time scale sqrt(g/D) needs gravity");
  tscale_ = std::sqrt(g / D_);
  const std::string case_dir = std::filesystem::path(c.path()).parent_path().string();
  for (std::size_t r = 0; r < c.count(k + ".reference"); ++r) {
    const std::string rk = k + ".reference[" + std::to_string(r) + "]";
    std::string file = c.get_string(rk + ".file");
    if (file.empty() || file[0] != '/') file = (case_dir.empty() ? "." : case_dir) + "/" + file;
    const long skip = c.get_int(rk + ".skip_rows", 0);
    c.require(skip >= 0, rk + ".skip_rows", "must be >= 0");
    try {
      refs_.push_back(read_curve(c.get_string(rk + ".name"), file, static_cast<int>(skip)));
    } catch (const InputError& e) {
      throw InputError(c.where(rk + ".file") + ": " + e.what());
    }
  }
  if (c.has(k + ".fine_run")) {
    // Read up front: a multi-resolution run that cannot be compared should fail before it
    // spends its hours, not after.
    fine_csv_ = c.get_string(k + ".fine_run") + "/water_entry.csv";
    try {
      fine_ = read_csv_columns("the fine run's water_entry.csv", fine_csv_, "t_sqrt_g_over_D",
                               "depth_over_D");
    } catch (const InputError& e) {
      throw InputError(c.where(k + ".fine_run") + ": " + e.what());
    }
  }
}

void WaterEntryProbe::sample(double t, double dz, double vz, double force_z) {
  const double depth = surface_z_ - (z_low0_ + dz);
  if (t_impact_ < 0 && depth >= 0) {
    if (t_.empty() || depth_.back() >= 0) {
      t_impact_ = t, v_impact_ = vz;  // started in the water
    } else {
      const double w = -depth_.back() / (depth - depth_.back());
      t_impact_ = t_.back() + w * (t - t_.back());
      v_impact_ = vz_.back() + w * (vz - vz_.back());
    }
  }
  t_.push_back(t), depth_.push_back(depth), vz_.push_back(vz), fz_.push_back(force_z);
}

void WaterEntryProbe::save_state(State& st) const {
  st.put("water_entry/t", t_), st.put("water_entry/depth", depth_);
  st.put("water_entry/vz", vz_), st.put("water_entry/force_z", fz_);
  st.put("water_entry/impact", std::vector<double>{t_impact_, v_impact_});
}

void WaterEntryProbe::load_state(const State& st) {
  t_ = st.get<double>("water_entry/t");
  depth_ = st.get<double>("water_entry/depth", t_.size());
  vz_ = st.get<double>("water_entry/vz", t_.size());
  fz_ = st.get<double>("water_entry/force_z", t_.size());
  const auto& imp = st.get<double>("water_entry/impact", 2);
  t_impact_ = imp[0], v_impact_ = imp[1];
}

Curve WaterEntryProbe::scaled() const {
  Curve c;
  c.name = "this run";
  if (!impacted()) return c;
  for (std::size_t i = 0; i < t_.size(); ++i) {
    if (t_[i] < t_impact_) continue;
    const double x = (t_[i] - t_impact_) * tscale_;
    if (!c.x.empty() && x <= c.x.back()) continue;
    c.x.push_back(x), c.y.push_back(depth_[i] / D_);
  }
  if (c.x.empty() || c.x.front() > 0) {  // the crossing itself: depth 0 at t = 0
    c.x.insert(c.x.begin(), 0.0), c.y.insert(c.y.begin(), 0.0);
  }
  return c;
}

void WaterEntryProbe::write_csv(const std::string& dir) const {
  CsvWriter w(dir + "/water_entry.csv",
              {"t", "depth", "force_z", "t_sqrt_g_over_D", "depth_over_D", "vz"});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < t_.size(); ++i) {
    const double ti = impacted() ? t_[i] - t_impact_ : nan;
    w.row({ti, depth_[i], fz_[i], ti * tscale_, depth_[i] / D_, vz_[i]});
  }
}

void WaterEntryProbe::summarise(Json& j) const {
  Json w;
  w.set("surface_z_m", surface_z_);
  w.set("diameter_m", D_);
  w.set("lowest_point_z0_m", z_low0_);
  w.set("impacted", impacted());
  if (!impacted()) {
    j.set("water_entry", w);
    return;
  }
  const Curve me = scaled();
  w.set("impact_time_s", t_impact_);
  w.set("impact_velocity_m_s", v_impact_);
  w.set("time_since_impact_s", t_.back() - t_impact_);
  w.set("t_sqrt_g_over_D_end", me.x.back());
  w.set("final_depth_m", depth_.back());
  w.set("final_depth_over_D", depth_.back() / D_);
  double fmax = 0;
  for (std::size_t i = 0; i < t_.size(); ++i)
    if (t_[i] >= t_impact_) fmax = std::max(fmax, fz_[i]);
  w.set("max_force_z_N", fmax);
  Json refs;
  bool first = true;
  for (const auto& r : refs_) {
    const CurveError e = compare_curves(me, r);
    Json jr;
    jr.set("file", r.path);
    jr.set("depth_rmse_over_D", e.overlap ? e.rmse : std::numeric_limits<double>::quiet_NaN());
    jr.set("depth_max_abs_over_D",
           e.overlap ? e.max_abs : std::numeric_limits<double>::quiet_NaN());
    jr.set("t_sqrt_g_over_D_range", std::vector<double>{e.from, e.to});
    refs.set(r.name, jr);
    if (first && e.overlap) {  // the first reference is the headline figure (the BEM curve)
      w.set("reference", r.name);
      w.set("depth_rmse_over_D", e.rmse);
      w.set("depth_max_abs_over_D", e.max_abs);
    }
    first = false;
  }
  w.set("references", refs);
  if (!fine_csv_.empty()) {
    const CurveError e = compare_curves(me, fine_);
    w.set("fine_run", fine_csv_);
    if (e.overlap) {
      w.set("depth_rmse_vs_fine_over_D", e.rmse);
      w.set("depth_max_abs_vs_fine_over_D", e.max_abs);
      w.set("vs_fine_t_sqrt_g_over_D_range", std::vector<double>{e.from, e.to});
    }
  }
  j.set("water_entry", w);
}

}  // namespace fsi::rigid
