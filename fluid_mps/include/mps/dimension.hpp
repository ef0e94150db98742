// The dimension of a scene (case key `dimension = 2 | 3`): the small policy that every dimensional
// choice of the solver goes through, so that 2D and 3D share one code path.
//
// A plane (2D) scene lies in the x-z plane, z up; y is the unused axis. Positions, velocities and
// forces keep three components with y = 0 (every pair vector then has dy = 0 and the 3D sums
// reduce to the 2D ones). What differs is only what this type answers:
//  - d in Eq. 6-7 (the gradient and Laplacian coefficients d / n0 and 2 d / (lambda0 n0));
//  - the lattice that n0 and lambda0 (Eq. 5, 8) are summed over: the square lattice in 2D;
//  - a particle's or cell's volume, l^3, or in 2D l^2 per metre of depth (so masses, Eq. 41
//    forces and energies are per metre of depth in 2D);
//  - the virtual split of Eq. 14-15 and 31-32: m^3 sub-cubes, or in 2D m x m sub-squares in x-z.
#pragma once

#include <cmath>

namespace mps {

struct Dimension {
  int d = 3;  // 2 or 3

  bool plane() const { return d == 2; }
  /// d of Eq. 6-7 as a real.
  double real() const { return d == 2 ? 2.0 : 3.0; }
  /// V_i of a particle (or a cubic cell) of spacing l: l^3; 2D l^2 (per metre of depth).
  /// Written l * l * l, the expression the 3D code has always used (bit-identical results).
  double volume(double l) const { return d == 2 ? l * l : l * l * l; }
  /// Mass rho V_i, evaluated as rho * l * l * l in 3D (the expression the 3D code always used).
  double mass(double rho, double l) const { return d == 2 ? rho * l * l : rho * l * l * l; }
  /// The size l_c of a cell of volume V_c: V^(1/3); 2D V^(1/2) (V an area).
  double size_of(double volume) const { return d == 2 ? std::sqrt(volume) : std::cbrt(volume); }
  /// How far lattice sums and splits reach along y (the unused axis in 2D): m in 3D, 0 in 2D.
  int y_reach(int m) const { return d == 2 ? 0 : m; }
  /// Points of an m-per-axis split: m^3, or m^2 in 2D.
  int split_points(int m) const { return d == 2 ? m * m : m * m * m; }
};

}  // namespace mps
