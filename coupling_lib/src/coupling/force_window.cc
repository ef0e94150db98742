#include "fsi/coupling/force_window.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "fsi/error.hpp"

namespace fsi::coupling {

void ForceWindow::add(double dt, const std::vector<double>& f) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw RunError("force window: fluid step dt = " + std::to_string(dt));
  if (f.size() != impulse_.size())
    throw RunError("force window: " + std::to_string(f.size()) + " force values, expected " +
                   std::to_string(impulse_.size()));
  if (steps_ == 0) mean_ = f;  // a one-step window sends f bit for bit (f dt / dt may round)
  for (std::size_t i = 0; i < f.size(); ++i) impulse_[i] += f[i] * dt;
  dt_ += dt;
  ++steps_;
}

const std::vector<double>& ForceWindow::mean() {
  if (steps_ == 0) throw RunError("force window: no fluid step in the window");
  if (steps_ == 1) return mean_;
  for (std::size_t i = 0; i < impulse_.size(); ++i) mean_[i] = impulse_[i] / dt_;
  return mean_;
}

void ForceWindow::reset() {
  std::fill(impulse_.begin(), impulse_.end(), 0.0);
  dt_ = 0.0;
  steps_ = 0;
}

}  // namespace fsi::coupling
