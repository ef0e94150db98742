// A prescribed motion given as a table of displacements against time (issue 32: SPHERIC Test 19's
// lifted gate; issue 35: wave makers and moving tanks reuse it). The file is CSV: an optional
// header line, then rows "t, s" (seconds, metres) with t strictly increasing. Between rows the
// displacement follows the monotone cubic Hermite interpolant of Fritsch & Carlson (1980): C1,
// exact for linear data, and never overshooting a measured curve (a digitised gate lift is
// noisy: a plain cubic spline would make it dip and its velocity swing). Before the first row
// the body rests at the first displacement, after the last at the last.
#pragma once

#include <string>
#include <vector>

namespace fsi {

class MotionTable {
 public:
  struct Sample {
    double s = 0, v = 0, a = 0;  // displacement (m), velocity (m/s), acceleration (m/s^2)
  };
  /// Reads `path`; `what` names the case key in messages. Throws InputError naming the file
  /// and line for a missing or unreadable file, a row that is not two finite numbers, time not
  /// strictly increasing, or fewer than two rows.
  static MotionTable load(const std::string& path, const std::string& what);
  /// From rows already read (the same checks, `what` in messages).
  MotionTable(std::vector<double> t, std::vector<double> s, const std::string& what);

  /// The interpolated displacement, velocity and acceleration at time t.
  Sample at(double t) const;
  double first_time() const { return t_.front(); }
  double last_time() const { return t_.back(); }
  std::size_t rows() const { return t_.size(); }

 private:
  std::vector<double> t_, s_, m_;  // times, displacements, the interpolant's slopes at rows
};

}  // namespace fsi
