#include "fsi/motion_table.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "fsi/error.hpp"

namespace fsi {

namespace {
// Parses "a, b" (commas or blanks) into two finite numbers; false otherwise.
bool two_numbers(const std::string& line, double& a, double& b) {
  std::string l = line;
  for (char& c : l)
    if (c == ',' || c == ';' || c == '\t') c = ' ';
  std::istringstream in(l);
  std::string x, y, rest;
  if (!(in >> x >> y) || (in >> rest)) return false;
  char* end = nullptr;
  a = std::strtod(x.c_str(), &end);
  if (*end) return false;
  b = std::strtod(y.c_str(), &end);
  if (*end) return false;
  return std::isfinite(a) && std::isfinite(b);
}
}  // namespace

MotionTable MotionTable::load(const std::string& path, const std::string& what) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw InputError(what + " = \"" + path + "\": no such file");
  if (!S_ISREG(st.st_mode)) throw InputError(what + " = \"" + path + "\": not a regular file");
  if (st.st_size > 16 * 1024 * 1024)
    throw InputError(what + " = \"" + path + "\": larger than 16 MiB, not a motion table");
  std::ifstream in(path);
  if (!in) throw InputError(what + " = \"" + path + "\": cannot be read");
  std::vector<double> t, s;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    double a = 0, b = 0;
    if (!two_numbers(line, a, b)) {
      // A header: a first line that does not start with a number ("t_s,lift_m").
      char* end = nullptr;
      const std::size_t first = line.find_first_not_of(" \t");
      std::strtod(line.c_str() + first, &end);
      if (n == 1 && t.empty() && end == line.c_str() + first) continue;
      throw InputError(path + ":" + std::to_string(n) + ": " + what +
                       ": a row must be two finite numbers, time (s) and displacement (m): \"" +
                       line.substr(0, 80) + "\"");
    }
    if (!t.empty() && !(a > t.back()))
      throw InputError(path + ":" + std::to_string(n) + ": " + what + ": time " +
                       std::to_string(a) +
                       " s does not increase (the row before: " + std::to_string(t.back()) + " s)");
    t.push_back(a);
    s.push_back(b);
  }
  return MotionTable(std::move(t), std::move(s), what + " = \"" + path + "\"");
}

MotionTable::MotionTable(std::vector<double> t, std::vector<double> s, const std::string& what)
    : t_(std::move(t)), s_(std::move(s)) {
  if (t_.size() != s_.size() || t_.size() < 2)
    throw InputError(what + ": a motion table needs at least two rows (time, displacement)");
  for (std::size_t i = 0; i < t_.size(); ++i) {
    if (!std::isfinite(t_[i]) || !std::isfinite(s_[i]))
      throw InputError(what + ": row " + std::to_string(i + 1) + " is not finite");
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw InputError(what + ": time does not increase at row " + std::to_string(i + 1));
  }
  // Fritsch-Carlson slopes: the harmonic-like three-point estimate, zero at a local extremum,
  // then limited so that each interval's cubic stays monotone.
  const std::size_t n = t_.size();
  std::vector<double> d(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) d[i] = (s_[i + 1] - s_[i]) / (t_[i + 1] - t_[i]);
  m_.assign(n, 0.0);
  m_[0] = d[0];
  m_[n - 1] = d[n - 2];
  for (std::size_t i = 1; i + 1 < n; ++i)
    m_[i] = d[i - 1] * d[i] <= 0 ? 0.0 : 0.5 * (d[i - 1] + d[i]);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (d[i] == 0) {
      m_[i] = m_[i + 1] = 0;
      continue;
    }
    const double a = m_[i] / d[i], b = m_[i + 1] / d[i];
    const double r = a * a + b * b;
    if (r > 9) {
      const double tau = 3 / std::sqrt(r);
      m_[i] = tau * a * d[i];
      m_[i + 1] = tau * b * d[i];
    }
  }
}

MotionTable::Sample MotionTable::at(double t) const {
  if (t <= t_.front()) return {s_.front(), 0, 0};
  if (t >= t_.back()) return {s_.back(), 0, 0};
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  const double h = t_[i + 1] - t_[i], u = (t - t_[i]) / h;
  const double u2 = u * u, u3 = u2 * u;
  // Cubic Hermite basis on [t_i, t_i+1] and its derivatives.
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2,
               h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u,
               d11 = 3 * u2 - 2 * u;
  const double e00 = 12 * u - 6, e10 = 6 * u - 4, e01 = -12 * u + 6, e11 = 6 * u - 2;
  Sample r;
  r.s = h00 * s_[i] + h10 * h * m_[i] + h01 * s_[i + 1] + h11 * h * m_[i + 1];
  r.v = (d00 * s_[i] + d10 * h * m_[i] + d01 * s_[i + 1] + d11 * h * m_[i + 1]) / h;
  r.a = (e00 * s_[i] + e10 * h * m_[i] + e01 * s_[i + 1] + e11 * h * m_[i + 1]) / (h * h);
  return r;
}

}  // namespace fsi
