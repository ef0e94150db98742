#include "structure_fem/beam_theory.hpp"

#include <array>
#include <cmath>

namespace fsi::fem {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Timoshenko beam in harmonic motion, w (deflection) and phi (section rotation):
//   kGA (w'' - phi') + rho A omega^2 w = 0,   EI phi'' + kGA (w' - phi) + rho I omega^2 phi = 0.
// Clamped at x = 0 (w = phi = 0); at the free tip the moment EI phi' and the shear force
// kGA (w' - phi) vanish. Integrating the two solutions that start with w' = 1 or phi' = 1 gives
// a 2x2 determinant of the tip conditions whose first root in omega is the first frequency.
double tip_determinant(const CantileverBeam& b, double omega) {
  const double EI = b.youngs_modulus * b.second_moment();
  const double kGA = b.shear_coefficient() * b.shear_modulus() * b.area();
  const double rA = b.density * b.area() * omega * omega;
  const double rI = b.density * b.second_moment() * omega * omega;
  using State = std::array<double, 4>;  // w, w', phi, phi'
  auto rhs = [&](const State& y) {
    const double w = y[0], dw = y[1], phi = y[2], dphi = y[3];
    const double ddphi = (-kGA * (dw - phi) - rI * phi) / EI;
    const double ddw = dphi - rA * w / kGA;
    return State{dw, ddw, dphi, ddphi};
  };
  auto integrate = [&](State y) {
    const int n = 2000;
    const double h = b.length / n;
    for (int i = 0; i < n; ++i) {  // classical Runge-Kutta, far finer than needed
      State k1 = rhs(y), t;
      for (int j = 0; j < 4; ++j) t[j] = y[j] + 0.5 * h * k1[j];
      State k2 = rhs(t);
      for (int j = 0; j < 4; ++j) t[j] = y[j] + 0.5 * h * k2[j];
      State k3 = rhs(t);
      for (int j = 0; j < 4; ++j) t[j] = y[j] + h * k3[j];
      State k4 = rhs(t);
      for (int j = 0; j < 4; ++j) y[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
    return y;
  };
  const State a = integrate({0, 1, 0, 0}), c = integrate({0, 0, 0, 1});
  // tip: M ~ phi' = 0, V ~ w' - phi = 0
  return a[3] * (c[1] - c[2]) - c[3] * (a[1] - a[2]);
}
}  // namespace

double euler_bernoulli_frequency(const CantileverBeam& b) {
  const double beta = 1.87510407;
  return beta * beta / (2 * kPi) *
         std::sqrt(b.youngs_modulus * b.second_moment() / (b.density * b.area())) /
         (b.length * b.length);
}

double timoshenko_frequency(const CantileverBeam& b) {
  // The Timoshenko frequency lies below Euler-Bernoulli's: bracket from 0.5 f_EB upwards.
  const double f_eb = euler_bernoulli_frequency(b);
  double lo = 0.5 * 2 * kPi * f_eb, hi = lo;
  double dlo = tip_determinant(b, lo);
  for (;;) {
    hi = lo * 1.02;
    const double dhi = tip_determinant(b, hi);
    if (dlo * dhi <= 0) break;
    lo = hi;
    dlo = dhi;
    if (lo > 2 * 2 * kPi * f_eb) return NAN;
  }
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double dm = tip_determinant(b, mid);
    if (dm * dlo <= 0) {
      hi = mid;
    } else {
      lo = mid;
      dlo = dm;
    }
  }
  return 0.5 * (lo + hi) / (2 * kPi);
}

double euler_bernoulli_tip_deflection(const CantileverBeam& b, double load) {
  return load * b.length * b.length * b.length / (3 * b.youngs_modulus * b.second_moment());
}

double timoshenko_tip_deflection(const CantileverBeam& b, double load) {
  return euler_bernoulli_tip_deflection(b, load) +
         load * b.length / (b.shear_coefficient() * b.shear_modulus() * b.area());
}

}  // namespace fsi::fem
