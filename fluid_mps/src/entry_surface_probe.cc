#include "mps/entry_surface_probe.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "fsi/error.hpp"
#include "mps/surface_columns.hpp"

namespace mps {

std::vector<double> EntrySurfaceProbe::sample(const Particles& p, const std::vector<double>& nodes,
                                              double t) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t q = 0; q + 2 < nodes.size(); q += 3)
    for (int a = 0; a < 3; ++a)
      lo[a] = std::min(lo[a], nodes[q + a]), hi[a] = std::max(hi[a], nodes[q + a]);
  const double bottom = lo[2];
  if (contacted()) return {level_, bottom};

  auto under = [&](std::size_t i) {
    return p.x[i] >= lo[0] && p.x[i] <= hi[0] && p.y[i] >= lo[1] && p.y[i] <= hi[1];
  };
  double lmax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (under(i)) lmax = std::max(lmax, p.l[i]);
  if (lmax <= 0.0)
    throw fsi::RunError(
        "output.analysis = \"water_entry\": no water under the body's horizontal extent");
  // The highest particle of each column of the lattice under the body.
  const auto top = surface_columns(p, lmax, under);
  // The median: a particle thrown up by the settling (or one column at the edge of the extent)
  // does not move it.
  std::vector<double> z;
  z.reserve(top.size());
  for (const auto& kv : top) z.push_back(kv.second);
  std::sort(z.begin(), z.end());
  const std::size_t n = z.size();
  const double level = n % 2 ? z[n / 2] : 0.5 * (z[n / 2 - 1] + z[n / 2]);

  if (bottom - level > reach_ || level_t_ < 0.0) {
    level_ = level, level_t_ = t;  // still undisturbed by the body
    columns_ = static_cast<long>(n);
  }
  if (bottom <= level_) {
    // The lowest node crossed the undisturbed level since the previous sample.
    if (t_prev_ >= 0.0 && bottom_prev_ > level_)
      t_contact_ = t_prev_ + (bottom_prev_ - level_) / (bottom_prev_ - bottom) * (t - t_prev_);
    else
      t_contact_ = t;  // started in the water
  }
  t_prev_ = t, bottom_prev_ = bottom;
  return {contacted() ? level_ : level, bottom};
}

void EntrySurfaceProbe::summarise(fsi::Json& j) const {
  fsi::Json w;
  w.set("surface_z_m", level_);
  w.set("sampled_at_s", level_t_);
  w.set("columns", static_cast<std::int64_t>(columns_));
  w.set("reach_m", reach_);
  w.set("contacted", contacted());
  if (contacted()) w.set("contact_time_s", t_contact_);
  w.set("rule",
        std::string("median over the columns under the body of the top particle's z + l/2, at "
                    "the last sample with the body's lowest node more than reach_m above it"));
  j.set("water_entry_surface", w);
}

}  // namespace mps
