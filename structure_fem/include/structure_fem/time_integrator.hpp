// Time integration of M a = f_ext - f_int(u) - C v with a lumped (diagonal) mass matrix M,
// chosen by name from the case file (structure.integrator).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fsi::fem {

/// What an integrator needs of the body: the inverse lumped mass per degree of freedom (zero
/// on fixed ones, which therefore never move) and the net force at a state.
class DynamicSystem {
 public:
  virtual ~DynamicSystem() = default;
  virtual const std::vector<double>& inverse_mass() const = 0;
  /// f = f_ext - f_int(u) - C v, 3 per node.
  virtual void net_force(const double* u, const double* v, double* f) = 0;
};

struct DynamicState {
  std::vector<double> u, v, a;  // displacement, velocity, acceleration (3 per node)
};

class TimeIntegrator {
 public:
  virtual ~TimeIntegrator() = default;
  virtual std::string name() const = 0;
  /// Sets the acceleration consistent with (u, v) before the first step.
  virtual void initialize(DynamicSystem& system, DynamicState& state) = 0;
  virtual void step(DynamicSystem& system, DynamicState& state, double dt) = 0;
};

/// Explicit central difference in its velocity-Verlet form (kick-drift-kick), which keeps
/// velocities at whole steps for output and coupling:
///   v^{n+1/2} = v^n + dt/2 a^n;  u^{n+1} = u^n + dt v^{n+1/2};
///   a^{n+1} = M^-1 (f_ext - f_int(u^{n+1}) - C v^{n+1/2});  v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}.
/// Second-order, symplectic when undamped (energy oscillates but does not drift), stable for
/// dt <= 2/omega_max. Damping uses the half-step velocity, which keeps the scheme explicit.
class CentralDifference final : public TimeIntegrator {
 public:
  std::string name() const override { return "central_difference"; }
  void initialize(DynamicSystem& system, DynamicState& state) override;
  void step(DynamicSystem& system, DynamicState& state, double dt) override;

 private:
  std::vector<double> f_;
};

std::vector<std::string> time_integrator_names();
/// Throws InputError for an unknown name, listing the known ones.
std::unique_ptr<TimeIntegrator> make_time_integrator(const std::string& name);

/// Largest natural circular frequency omega_max of K x = omega^2 M x by power iteration on
/// M^-1 K. apply_k(x, y) sets y = K x (fixed dofs excluded through inv_mass = 0). Power
/// iteration approaches omega_max from below, so callers keep a safety factor.
/// `start` (optional, in/out): the iteration vector to start from and the one reached, so that
/// a later estimate at a nearby state converges in a few iterations (warm start).
double estimate_max_omega(const std::function<void(const double*, double*)>& apply_k,
                          const std::vector<double>& inv_mass, int iterations = 60,
                          std::vector<double>* start = nullptr);

/// Critical step of central difference with stiffness-proportional damping C = alpha M + beta K:
/// dt_crit = (2 / omega_max) (sqrt(1 + xi^2) - xi), xi = beta omega_max / 2 (Belytschko et al.,
/// Nonlinear Finite Elements, Eq. 6.2.12). The mass-proportional part does not reduce it.
double critical_time_step(double omega_max, double beta);

}  // namespace fsi::fem
