// Beam-theory references for the cantilever checks (rectangular section, clamped base, free
// tip), SI units. Used by the verification tests and written into the cantilever summary.
#pragma once

namespace fsi::fem {

struct CantileverBeam {
  double length;     // L (the obstacle's height h)
  double thickness;  // s, in the bending direction
  double width;      // b
  double youngs_modulus, poisson_ratio, density;

  double area() const { return thickness * width; }
  double second_moment() const { return width * thickness * thickness * thickness / 12.0; }
  double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
  /// Timoshenko's shear coefficient of a rectangle, 10(1+nu)/(12+11nu) (Cowper 1966).
  double shear_coefficient() const {
    return 10.0 * (1 + poisson_ratio) / (12 + 11 * poisson_ratio);
  }
};

/// The plane-strain beam of a 2D body (dimension = 2), per metre of depth: width b = 1 m and the
/// plane-strain constants E' = E / (1 - nu^2), nu' = nu / (1 - nu), with which every formula
/// below holds unchanged (the lateral strain is suppressed; G = E' / (2 (1 + nu')) stays
/// E / (2 (1 + nu))). The shear coefficient is then 10(1+nu')/(12+11nu'), 5/6 at nu = 0.
inline CantileverBeam plane_strain_beam(double length, double thickness, double youngs_modulus,
                                        double poisson_ratio, double density) {
  return {length,
          thickness,
          1.0,
          youngs_modulus / (1 - poisson_ratio * poisson_ratio),
          poisson_ratio / (1 - poisson_ratio),
          density};
}

/// Euler-Bernoulli first bending frequency (Hz): (1.8751^2 / 2 pi) sqrt(E I / (rho A)) / L^2.
double euler_bernoulli_frequency(const CantileverBeam& b);
/// Timoshenko first bending frequency (Hz), with shear deformation and rotary inertia, from the
/// clamped-free characteristic determinant of the Timoshenko equations (shooting method).
double timoshenko_frequency(const CantileverBeam& b);
/// Tip deflection under a transverse tip load P: P L^3 / (3 E I).
double euler_bernoulli_tip_deflection(const CantileverBeam& b, double load);
/// The same with Timoshenko's shear term added: P L^3 / (3 E I) + P L / (k G A).
double timoshenko_tip_deflection(const CantileverBeam& b, double load);

}  // namespace fsi::fem
