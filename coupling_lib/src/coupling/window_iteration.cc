#include "fsi/coupling/window_iteration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fsi/error.hpp"

namespace fsi::coupling {

namespace {
double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}
double norm(const std::vector<double>& a) { return std::sqrt(dot(a, a)); }
std::vector<double> minus(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}
// A column whose part orthogonal to the newer columns is below this fraction of its length
// carries no new direction: solving with it would amplify noise (the QR filter).
constexpr double kFilter = 1e-3;
// A window that moves the interface by less than this fraction of its positions' size counts
// as at rest: its residual is then measured against that size (round-off, not a motion).
constexpr double kRestFloor = 1e-10;
}  // namespace

WindowIteration::WindowIteration(const Settings& settings) : s_(settings) {}

void WindowIteration::start_window(const std::vector<double>& x_start) {
  x0_ = x_start;
  k_ = 0;
  rel_ = 0.0;
  v_.clear();
  w_.clear();
  omega_ = s_.relaxation;
}

bool WindowIteration::converged(const std::vector<double>& x, const std::vector<double>& answer) {
  if (x.size() != x0_.size() || answer.size() != x0_.size())
    throw RunError("WindowIteration: " + std::to_string(x.size()) + " assumed and " +
                   std::to_string(answer.size()) + " answered values, the window has " +
                   std::to_string(x0_.size()));
  const std::vector<double> r = minus(answer, x);
  const double moved = std::max(norm(minus(answer, x0_)), kRestFloor * norm(answer));
  rel_ = moved > 0 ? norm(r) / moved : (norm(r) > 0 ? std::numeric_limits<double>::infinity() : 0);
  if (k_ > 0) {
    // The secant information of this pass: how the residual and the answer changed.
    if (s_.acceleration == Acceleration::aitken) {
      const std::vector<double> dr = minus(r, r_prev_);
      const double dd = dot(dr, dr);
      if (dd > 0) omega_ = -omega_ * dot(r_prev_, dr) / dd;
    }
    v_.insert(v_.begin(), minus(r, r_prev_));
    w_.insert(w_.begin(), minus(answer, a_prev_));
  }
  r_prev_ = r;
  a_prev_ = answer;
  ++k_;
  return rel_ <= s_.tolerance;
}

std::vector<double> WindowIteration::next(const std::vector<double>& x,
                                          const std::vector<double>& answer) {
  const std::vector<double>& r = r_prev_;  // of this pass (converged() came first)
  std::vector<double> out(x.size());
  if (s_.acceleration != Acceleration::iqn_ils) {
    const double omega = s_.acceleration == Acceleration::aitken ? omega_ : s_.relaxation;
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = x[i] + omega * r[i];
    return out;
  }
  // IQN-ILS. The columns, newest first: this window's, then the past windows'.
  std::vector<const std::vector<double>*> vc, wc;
  for (std::size_t j = 0; j < v_.size(); ++j) vc.push_back(&v_[j]), wc.push_back(&w_[j]);
  for (const auto& [pv, pw] : past_)
    for (std::size_t j = 0; j < pv.size(); ++j) vc.push_back(&pv[j]), wc.push_back(&pw[j]);
  // At most as many columns as the interface has values (and a bound on the work).
  const std::size_t cap = std::min<std::size_t>(x.size(), 200);
  // Modified Gram-Schmidt (twice, for orthogonality in floating point) with the QR filter.
  std::vector<std::vector<double>> q;
  std::vector<std::vector<double>> rcol;  // R's columns over the kept ones
  std::vector<std::size_t> kept;
  for (std::size_t j = 0; j < vc.size() && kept.size() < cap; ++j) {
    std::vector<double> u = *vc[j];
    const double len = norm(u);
    if (!(len > 0)) {
      ++filtered_;
      continue;
    }
    std::vector<double> rj(q.size() + 1, 0.0);
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t i = 0; i < q.size(); ++i) {
        const double c = dot(q[i], u);
        rj[i] += c;
        for (std::size_t e = 0; e < u.size(); ++e) u[e] -= c * q[i][e];
      }
    const double rest = norm(u);
    if (rest < kFilter * len) {
      ++filtered_;
      continue;
    }
    for (double& e : u) e /= rest;
    rj.back() = rest;
    q.push_back(std::move(u));
    rcol.push_back(std::move(rj));
    kept.push_back(j);
  }
  used_ = kept.size();
  if (kept.empty()) {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = x[i] + s_.relaxation * r[i];
    return out;
  }
  // R alpha = -Q^T r by back substitution.
  const std::size_t m = kept.size();
  std::vector<double> alpha(m);
  for (std::size_t i = 0; i < m; ++i) alpha[i] = -dot(q[i], r);
  for (std::size_t i = m; i-- > 0;) {
    for (std::size_t j = i + 1; j < m; ++j) alpha[i] -= rcol[j][i] * alpha[j];
    alpha[i] /= rcol[i][i];
  }
  out = answer;
  for (std::size_t j = 0; j < m; ++j) {
    const std::vector<double>& wj = *wc[kept[j]];
    for (std::size_t e = 0; e < out.size(); ++e) out[e] += alpha[j] * wj[e];
  }
  return out;
}

void WindowIteration::end_window() {
  if (s_.acceleration != Acceleration::iqn_ils || s_.reuse_windows == 0) return;
  if (!v_.empty()) past_.emplace_front(std::move(v_), std::move(w_));
  while (past_.size() > static_cast<std::size_t>(s_.reuse_windows)) past_.pop_back();
  v_.clear();
  w_.clear();
}

}  // namespace fsi::coupling
