#include "structure_fem/time_integrator.hpp"

#include <cmath>
#include <random>

#include "fsi/error.hpp"

namespace fsi::fem {

void CentralDifference::initialize(DynamicSystem& system, DynamicState& s) {
  const auto& minv = system.inverse_mass();
  s.a.assign(s.u.size(), 0.0);
  f_.assign(s.u.size(), 0.0);
  system.net_force(s.u.data(), s.v.data(), f_.data());
  for (std::size_t i = 0; i < s.u.size(); ++i) s.a[i] = minv[i] * f_[i];
}

void CentralDifference::step(DynamicSystem& system, DynamicState& s, double dt) {
  const auto& minv = system.inverse_mass();
  const std::size_t n = s.u.size();
  const double h = 0.5 * dt;
  for (std::size_t i = 0; i < n; ++i) {
    s.v[i] += h * s.a[i];
    s.u[i] += dt * s.v[i];
  }
  system.net_force(s.u.data(), s.v.data(), f_.data());
  for (std::size_t i = 0; i < n; ++i) {
    s.a[i] = minv[i] * f_[i];
    s.v[i] += h * s.a[i];
  }
}

std::vector<std::string> time_integrator_names() { return {"central_difference"}; }

std::unique_ptr<TimeIntegrator> make_time_integrator(const std::string& name) {
  if (name == "central_difference") return std::make_unique<CentralDifference>();
  std::string known;
  for (const auto& k : time_integrator_names()) known += (known.empty() ? "" : ", ") + k;
  throw InputError("unknown time integrator '" + name + "' (known: " + known + ")");
}

double estimate_max_omega(const std::function<void(const double*, double*)>& apply_k,
                          const std::vector<double>& inv_mass, int iterations,
                          std::vector<double>* start) {
  const std::size_t n = inv_mass.size();
  // Iterate on the symmetric form M^-1/2 K M^-1/2 so that the Rayleigh quotient is a proper
  // lower bound of the largest eigenvalue and converges quadratically in the eigenvector error.
  std::vector<double> x(n), y(n), w(n), s(n);
  for (std::size_t i = 0; i < n; ++i) s[i] = std::sqrt(inv_mass[i]);
  std::mt19937 rng(12345);  // deterministic: the same mesh gives the same step
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  if (start && start->size() == n)
    x = *start;
  else
    for (std::size_t i = 0; i < n; ++i) x[i] = uni(rng) * (s[i] > 0);
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    double norm = 0;
    for (double xi : x) norm += xi * xi;
    norm = std::sqrt(norm);
    if (!(norm > 0)) break;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] /= norm;
      w[i] = s[i] * x[i];
    }
    apply_k(w.data(), y.data());
    double rq = 0;
    for (std::size_t i = 0; i < n; ++i) {
      y[i] *= s[i];
      rq += x[i] * y[i];
    }
    lambda = std::max(lambda, rq);
    x.swap(y);
  }
  if (start) *start = x;
  return std::sqrt(lambda);
}

double critical_time_step(double omega_max, double beta) {
  const double xi = 0.5 * beta * omega_max;
  return 2.0 / omega_max * (std::sqrt(1.0 + xi * xi) - xi);
}

}  // namespace fsi::fem
