// Time average of the fluid's nodal forces over one exchange window of k fluid steps
// ([coupling] exchange_every = k, PROTOCOL.md "Time stepping").
//
// The fluid's step is adaptive (CFL), so the k steps of a window differ in length. The structure
// advances the whole window dt = sum(dt_j) under one force; sending F = sum(F_j dt_j) / dt makes
// the impulse it receives, F dt, equal the impulse the fluid exerted, sum(F_j dt_j).
#pragma once

#include <cstdint>
#include <vector>

namespace fsi::coupling {

class ForceWindow {
 public:
  /// `values`: 3N, the length of one force array.
  explicit ForceWindow(std::size_t values) : impulse_(values, 0.0), mean_(values, 0.0) {}
  /// Adds one fluid step of length dt > 0 with nodal forces f (3N).
  void add(double dt, const std::vector<double>& f);
  double dt() const { return dt_; }
  std::uint32_t steps() const { return steps_; }
  /// sum(F_j dt_j) / sum(dt_j); throws RunError when the window is empty.
  const std::vector<double>& mean();
  void reset();

 private:
  std::vector<double> impulse_, mean_;
  double dt_ = 0.0;
  std::uint32_t steps_ = 0;
};

}  // namespace fsi::coupling
