#include "mps/kernel.hpp"

namespace mps {

LatticeConstants lattice_constants(double spacing, double k, Dimension dim) {
  // Eq. 5 and Eq. 8 summed over a full cubic lattice around a particle at the origin (2D: the
  // square lattice of the x-z plane, b = 0 only).
  const double re = k * spacing;
  const int m = static_cast<int>(std::ceil(k)) + 1, mb = dim.y_reach(m);
  double n0 = 0.0, lam = 0.0;
  for (int a = -m; a <= m; ++a)
    for (int b = -mb; b <= mb; ++b)
      for (int c = -m; c <= m; ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        const double r = spacing * std::sqrt(double(a * a + b * b + c * c));
        const double w = kernel_weight(r, re);
        n0 += w;
        lam += r * r * w;
      }
  return {n0, lam / n0};
}

}  // namespace mps
