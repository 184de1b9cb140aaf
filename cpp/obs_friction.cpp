#include "obs_friction.hpp"

#include <algorithm>

#include "operating_points.hpp"

namespace drillcpp {

bool FrictionWindows::sample(double t, double omega, double tau0, bool off_bottom) {
  if (!off_bottom || !std::isfinite(t) || !std::isfinite(omega) || !std::isfinite(tau0) || omega == 0) {
    win_.close();  // the window ends without an estimate
    return false;
  }
  if (!win_.open()) win_.start(t);
  win_.add(t, s_.window_s, {std::abs(omega), NAN, NAN}, omega > 0 ? tau0 : -tau0);
  if (!win_.full(t, s_.window_s)) return false;
  win_.close();
  if (!win_.halves(0)) return false;
  const double w = win_.mean(0), m = win_.torque_mean();
  if (!(win_.drift(0) <= s_.steady_rel) || !(win_.torque_sd() <= s_.torque_cv_max * std::abs(m)))
    return false;  // a ramp, or stick-slip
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
                                             sizeof(SteadyWindow) + 8 * FrictionWindows::kMaxWindows + 8,
              "FrictionWindows changed: list the new member in serialize(), then update this");

}  // namespace drillcpp
