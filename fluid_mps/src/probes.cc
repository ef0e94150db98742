#include "mps/probes.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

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
}

std::vector<double> HydrostaticProbe::sample(const Solver& s) {
  const auto& p = s.particles();
  // Bottom layer: particles whose centre lies within one of their spacings of the floor.
  double sp = 0, sref = 0, se2 = 0;
  long nb = 0, ni = 0;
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
  }
  return {bottom, rms, ke};
}

void HydrostaticProbe::summarise(fsi::Json& j) const {
  j.set("water_depth_m", H_);
  j.set("average_from_s", from_);
  j.set("bottom_pressure_rel_error", samples_ ? sum_bottom_ / samples_ : std::nan(""));
  j.set("pressure_rms_rel_error", samples_ ? sum_rms_ / samples_ : std::nan(""));
  j.set("kinetic_energy_final_over_MgH", ke_last_);
  j.set("kinetic_energy_max_over_MgH", ke_max_);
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
  std::ifstream in(path);
  if (!in) throw fsi::InputError("reference '" + name + "': cannot open " + path);
  Reference r{name, path, {}, {}};
  std::string line;
  std::vector<std::pair<double, double>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double a, b;
    if (ss >> a >> b) rows.push_back({a, b});
  }
  if (rows.size() < 2) throw fsi::InputError("reference '" + name + "': no data rows in " + path);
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

}  // namespace mps
