// The side friction's interval, inside the observer (docs/OBSERVER.md
// "Intervals on mu_k"): the adaptive law tunes mu_k off bottom, but a
// gradient law gives no interval. This piece cuts the rotation off bottom
// into windows of `window_s` and makes of each steady one (the speed's halves
// within steady_rel of each other, the torque's standard deviation at most
// torque_cv_max of its mean: no stick-slip) a window estimate
//     mu_w = (sgn tau0-bar - drag |omega|-bar) / C0,
// C0 the string's contact torque per unit mu with no WOB, drag the viscous
// drag per rad/s (the model's, as the split piece). The interval is
// Student's t on the newest `kMaxWindows` window estimates (at least
// kMinWindows): mean +- t s / sqrt(n), the same windows a driller's
// off-bottom torque check uses (docs/OPERATING_POINTS.md "Side friction").
// Owns: its settings apart from its run state (the open window's sums and the
// ring of window estimates), which serialize() lists. sample() allocates
// nothing.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "steady_window.hpp"

namespace drillcpp {

class FrictionWindows {
 public:
  static constexpr int kMaxWindows = 16, kMinWindows = 3;
  struct Settings {
    double window_s = 20.0, steady_rel = 0.03, torque_cv_max = 0.3, confidence = 0.90;
    double contact = 1.0;  // C0, N m per unit mu
    double drag = 0.0;     // N m per rad/s
  };
  struct Interval {
    double lo = NAN, hi = NAN, mean = NAN;
    int windows = 0;
  };
  FrictionWindows() = default;
  explicit FrictionWindows(const Settings& s) : s_(s) {}
  void reset() {
    win_.close();
    count_ = 0;
    interval_ = {};
  }
  // One sample; `off_bottom`: valid, rotating, off bottom, the block at rest.
  // Returns true when a window closed into a new estimate (interval() is new).
  bool sample(double t, double omega, double tau0, bool off_bottom);
  const Interval& interval() const { return interval_; }

  template <class A>
  void serialize(A& a) {
    win_.serialize(a);
    for (double& m : mu_) a.io(m);
    a.io_in(count_, 0, std::numeric_limits<int>::max(), "count_");
    if (a.reading()) interval_ = compute();
  }

 private:
  Interval compute() const;
  Settings s_;
  SteadyWindow win_;  // the open window: |omega| by halves (channel 0), the torque signed by the rotation
  std::array<double, kMaxWindows> mu_{};   // window estimates, ring
  int count_ = 0;                          // made ever (the ring's write position is count_ % kMaxWindows)
  Interval interval_;
};

}  // namespace drillcpp
