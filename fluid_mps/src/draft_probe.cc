#include "mps/draft_probe.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "fsi/error.hpp"
#include "mps/surface_columns.hpp"

namespace mps {

std::vector<double> DraftProbe::sample(const Particles& p, const std::vector<double>& nodes,
                                       double t, double rho_g) {
  rho_g_ = rho_g;
  const bool window = t >= from_;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t q = 0; q < nodes.size(); q += 3)
    for (int a = 0; a < 3; ++a)
      lo[a] = std::min(lo[a], nodes[q + a]), hi[a] = std::max(hi[a], nodes[q + a]);
  double lmax = 0.0;
  for (double l : p.l) lmax = std::max(lmax, l);
  // Highest particle per column of the lattice, away from the body; the hydrostatic line's
  // sums over the same particles.
  const auto top = surface_columns(p, lmax, [&](std::size_t i) {
    const bool near_x = p.x[i] > lo[0] - margin_ && p.x[i] < hi[0] + margin_;
    const bool near_y = p.y[i] > lo[1] - margin_ && p.y[i] < hi[1] + margin_;
    if (near_x && near_y) return false;
    if (window && !p.surface[i]) {
      s1_ += 1, sz_ += p.z[i], szz_ += p.z[i] * p.z[i], sp_ += p.p[i], szp_ += p.z[i] * p.p[i];
    }
    return true;
  });
  if (top.empty())
    throw fsi::RunError("output.analysis = \"floating\": no free surface farther than " +
                        std::to_string(margin_) + " m from the body (a wider tank is needed)");
  double surface = 0.0;
  for (const auto& kv : top) surface += kv.second;
  surface /= static_cast<double>(top.size());
  const double draft = surface - lo[2];
  if (window) {
    sum_ += draft;
    sum_surface_ += surface;
    sum_bottom_ += lo[2];
    ++n_;
  }
  return {surface, lo[2], draft};
}

void DraftProbe::summarise(fsi::Json& j, double expected) const {
  const double d = mean_draft();
  j.set("draft_m", d);
  j.set("draft_expected_m", expected);
  j.set("draft_rel_error", expected > 0 ? d / expected - 1.0 : 0.0);
  j.set("surface_z_m", n_ ? sum_surface_ / static_cast<double>(n_) : 0.0);
  j.set("draft_samples", static_cast<std::int64_t>(n_));
  const double det = s1_ * szz_ - sz_ * sz_;
  if (n_ > 0 && det > 0) {
    const double b = (s1_ * szp_ - sz_ * sp_) / det, a = (sp_ - b * sz_) / s1_;
    const double zs = -a / b, bottom = sum_bottom_ / static_cast<double>(n_);
    j.set("surface_z_from_pressure_m", zs);
    j.set("draft_from_pressure_m", zs - bottom);
    j.set("draft_from_pressure_rel_error", expected > 0 ? (zs - bottom) / expected - 1.0 : 0.0);
    j.set("pressure_slope_over_rho_g", rho_g_ > 0 ? -b / rho_g_ : 0.0);
  }
}

}  // namespace mps
