// The small still-water tank of the fluid tests: 0.3 x 0.1 x 0.3 m of water in 20 mm particles
// (1,125) on 20 mm no-slip cells, the tank open at the top and 0.1 m higher than the water.
#pragma once

#include <string>

namespace mps_test {

/// The case text: `top` goes before [fluid] (end_time, ...), `fluid` into [fluid].
inline std::string still_water_tank(const std::string& top, const std::string& fluid) {
  return top + "\n[fluid]\n" + fluid + R"(
[[fluid.region]]
min = [0.0, 0.0, 0.0]
max = [0.3, 0.1, 0.3]
spacing = 0.020
[[fluid.wall]]
name = "tank"
shape = "tank"
min = [0.0, 0.0, 0.0]
max = [0.3, 0.1, 0.4]
condition = "no_slip"
cell_size = 0.020
)";
}

}  // namespace mps_test
