// The implicit scheme's fixed-point iteration over one coupling window (PROTOCOL.md "Implicit
// windows"; GUIDE section 8).
//
// A window's unknown is the interface position at its end. The fluid assumes positions x_k,
// runs the window and sends its forces; the structure advances from the window's start with
// them and answers x~_k = S(F(x_k)). The residual is r_k = x~_k - x_k; the window has converged
// when |r_k| <= tolerance |x~_k - x^n| (x^n: the positions at the window's start, so that the
// measure is relative to what the window moves, whatever the body's size or place). Until then
// the next positions come from the acceleration chosen by coupling.acceleration:
//   constant  x_{k+1} = x_k + omega r_k
//   aitken    the same with omega_k = -omega_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2
//             (Irons & Tuck 1969; Kuettler & Wall 2008), omega_0 = coupling.relaxation
//   iqn-ils   x_{k+1} = x~_k + W alpha, alpha the least-squares solution of V alpha = -r_k, with
//             V the differences of residuals and W those of the structure's answers, this
//             window's and those of coupling.reuse_windows past windows (Degroote, Bathe &
//             Vierendeels 2009), the columns filtered by a QR decomposition (a column that is
//             nearly a combination of newer ones is dropped); with no column yet, constant
//             relaxation.
//
//   WindowIteration it(settings);
//   it.start_window(x_n);
//   x = predictor;
//   for (;;) { run the window with x; xt = structure's answer;
//              if (it.converged(x, xt) || it.iterations() == max) break;
//              x = it.next(x, xt); }
//   it.end_window();
#pragma once

#include <cstddef>
#include <deque>
#include <vector>

#include "fsi/coupling/settings.hpp"

namespace fsi::coupling {

class WindowIteration {
 public:
  explicit WindowIteration(const Settings& settings);

  /// A new window starting at interface positions `x_start` (3N).
  void start_window(const std::vector<double>& x_start);
  /// Records pass k (the positions the fluid assumed and the structure's answer) and says
  /// whether the window has converged. iterations() counts the passes recorded.
  bool converged(const std::vector<double>& x, const std::vector<double>& answer);
  /// The positions for the next pass (after converged() returned false).
  std::vector<double> next(const std::vector<double>& x, const std::vector<double>& answer);
  /// Ends the window: its columns join those reused by IQN-ILS in the next windows.
  void end_window();

  int iterations() const { return k_; }
  /// The last pass's residual relative to the window's displacement (converged() compares it).
  double residual() const { return rel_; }
  /// IQN-ILS: columns used by the last next() after the QR filter, and dropped by it so far.
  std::size_t columns_used() const { return used_; }
  std::size_t columns_filtered() const { return filtered_; }

 private:
  Settings s_;
  std::vector<double> x0_;               // positions at the window's start
  std::vector<double> r_prev_, a_prev_;  // the last pass's residual and answer
  double omega_ = 0.0;                   // Aitken's current relaxation
  int k_ = 0;
  double rel_ = 0.0;
  std::size_t used_ = 0, filtered_ = 0;
  // IQN-ILS columns, newest first: this window's, then past windows' (V: residual differences,
  // W: answer differences).
  std::vector<std::vector<double>> v_, w_;
  std::deque<std::pair<std::vector<std::vector<double>>, std::vector<std::vector<double>>>> past_;
};

}  // namespace fsi::coupling
