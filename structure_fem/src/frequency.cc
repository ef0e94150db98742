#include "structure_fem/frequency.hpp"

#include <cstddef>

namespace fsi::fem {

namespace {
std::vector<double> upward_crossings(const std::vector<double>& t, const std::vector<double>& x,
                                     double mean) {
  std::vector<double> tc;
  for (std::size_t i = 1; i < x.size(); ++i) {
    const double a = x[i - 1] - mean, b = x[i] - mean;
    if (a < 0 && b >= 0) tc.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
  }
  return tc;
}
}  // namespace

FrequencyEstimate crossing_frequency(const std::vector<double>& t, const std::vector<double>& x) {
  FrequencyEstimate est;
  if (t.size() < 3 || t.size() != x.size()) return est;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= double(x.size());
  for (int pass = 0; pass < 2; ++pass) {
    const auto tc = upward_crossings(t, x, mean);
    if (tc.size() < 3) return est;
    est.periods = int(tc.size()) - 1;
    est.frequency = est.periods / (tc.back() - tc.front());
    // Mean over the whole periods (trapezoidal), for the second pass.
    double area = 0, span = 0;
    for (std::size_t i = 1; i < t.size(); ++i) {
      if (t[i - 1] < tc.front() || t[i] > tc.back()) continue;
      const double dt = t[i] - t[i - 1];
      area += 0.5 * (x[i] + x[i - 1]) * dt;
      span += dt;
    }
    if (span > 0) mean = area / span;
  }
  return est;
}

}  // namespace fsi::fem
