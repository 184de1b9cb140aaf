#include "obs_friction.hpp"

#include <algorithm>

#include "operating_points.hpp"

namespace drillcpp {

bool FrictionWindows::sample(double t, double omega, double tau0, bool off_bottom) {
  if (!off_bottom || !std::isfinite(t) || !std::isfinite(omega) || !std::isfinite(tau0) || omega == 0) {
    open_ = false;  // the window ends without an estimate
    return false;
  }
  if (!open_) {
    open_ = true;
    t0_ = t;
    n_[0] = n_[1] = 0;
    w_[0] = w_[1] = st_ = sq_ = 0;
  }
  const int h = t - t0_ < 0.5 * s_.window_s ? 0 : 1;
  const double tau = omega > 0 ? tau0 : -tau0;
  ++n_[h];
  w_[h] += std::abs(omega);
  st_ += tau, sq_ += tau * tau;
  if (t - t0_ < s_.window_s) return false;
  open_ = false;
  if (n_[0] == 0 || n_[1] == 0) return false;
  const double n = static_cast<double>(n_[0] + n_[1]), w = (w_[0] + w_[1]) / n, m = st_ / n;
  const double sd = std::sqrt(std::max(0.0, sq_ / n - m * m));
  const double drift = std::abs(w_[0] / static_cast<double>(n_[0]) - w_[1] / static_cast<double>(n_[1])) / w;
  if (!(drift <= s_.steady_rel) || !(sd <= s_.torque_cv_max * std::abs(m))) return false;  // a ramp, or stick-slip
  mu_[static_cast<std::size_t>(count_ % kMaxWindows)] = (m - s_.drag * w) / s_.contact;
  ++count_;
  interval_ = compute();
  return true;
}

FrictionWindows::Interval FrictionWindows::compute() const {
  Interval r;
  r.windows = std::min(count_, kMaxWindows);
  if (r.windows < kMinWindows) return r;
  double sum = 0, sq = 0;
  for (int i = 0; i < r.windows; ++i) sum += mu_[static_cast<std::size_t>(i)];
  r.mean = sum / r.windows;
  for (int i = 0; i < r.windows; ++i) sq += (mu_[static_cast<std::size_t>(i)] - r.mean) * (mu_[static_cast<std::size_t>(i)] - r.mean);
  const double half = t_quantile(s_.confidence, r.windows - 1) * std::sqrt(sq / (r.windows - 1) / r.windows);
  r.lo = r.mean - half, r.hi = r.mean + half;
  return r;
}

// A member added to FrictionWindows must be listed in serialize() (or be a
// setting); then update this (tests/cpp/test_checkpoint.cpp restores the piece alone).
static_assert(sizeof(FrictionWindows) == sizeof(FrictionWindows::Settings) + sizeof(FrictionWindows::Interval) +
                                             8 * (1 + 1 + 2 + 2 + 2) + 8 * FrictionWindows::kMaxWindows + 8,
              "FrictionWindows changed: list the new member in serialize(), then update this");

}  // namespace drillcpp
