// Dominant frequency of a sampled free vibration, from its mean crossings.
#pragma once

#include <vector>

namespace fsi::fem {

struct FrequencyEstimate {
  double frequency = 0;  // Hz; 0 when fewer than two full periods were seen
  int periods = 0;       // whole periods between the first and last upward crossing
};

/// Upward crossings of the signal's mean (linearly interpolated between samples); the mean is
/// taken again over the whole periods found, then the crossings are recomputed, so a static
/// offset (gravity sag) does not bias the result.
FrequencyEstimate crossing_frequency(const std::vector<double>& t, const std::vector<double>& x);

}  // namespace fsi::fem
