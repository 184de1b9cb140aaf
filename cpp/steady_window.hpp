// A window of samples for the steadiness tests of the operating points
// (cpp/operating_points.hpp) and of mu_k's windows off bottom
// (cpp/obs_friction.hpp): the samples of `length` seconds from the first,
// cut into two halves by time. Per half it keeps, for each of kChannels
// channels, the count of samples where the channel was given and their sum;
// over the window the torque's sum and sum of squares. Steady is then
//   * drift(c): the means of a channel over the two halves differ by a share
//     of the window's mean (halves, not a standard deviation: stick-slip
//     makes the speed swing by its whole mean within a cycle, and that is
//     part of the level, while a step or a ramp of the level is not);
//   * torque_sd() / |torque_mean()|: the torque's swing within the window
//     (stick-slip beyond a share).
// Owns: only its run state (serialize() lists it). add() allocates nothing.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace drillcpp {

class SteadyWindow {
 public:
  static constexpr int kChannels = 3;
  bool open() const { return open_; }
  double t0() const { return t0_; }
  // Starts a window at time t (the sums cleared).
  void start(double t) {
    open_ = true;
    t0_ = t;
    for (Half& h : half_)
      for (int c = 0; c < kChannels; ++c) h.n[c] = 0, h.s[c] = 0;
    st_ = sq_ = 0;
    nt_ = 0;
  }
  void close() { open_ = false; }
  // One sample at time t of a window `length` s long: x[c] NaN where channel c is not given.
  void add(double t, double length, const double (&x)[kChannels], double tau) {
    Half& h = half_[t - t0_ < 0.5 * length ? 0 : 1];
    for (int c = 0; c < kChannels; ++c)
      if (std::isfinite(x[c])) ++h.n[c], h.s[c] += x[c];
    st_ += tau;
    sq_ += tau * tau;
    ++nt_;
  }
  // Whether a sample at time t fills a window `length` s long.
  bool full(double t, double length) const { return t - t0_ >= length; }
  // Whether both halves have samples of channel c.
  bool halves(int c) const { return half_[0].n[c] > 0 && half_[1].n[c] > 0; }
  // Channel c's mean over the window (both halves: halves(c)).
  double mean(int c) const {
    return (half_[0].s[c] + half_[1].s[c]) / static_cast<double>(half_[0].n[c] + half_[1].n[c]);
  }
  // |mean over half 0 - mean over half 1| / |mean(c)| (halves(c)).
  double drift(int c) const {
    return std::abs(half_[0].s[c] / static_cast<double>(half_[0].n[c]) -
                    half_[1].s[c] / static_cast<double>(half_[1].n[c])) /
           std::abs(mean(c));
  }
  std::int64_t samples() const { return nt_; }
  double torque_mean() const { return st_ / static_cast<double>(nt_); }
  // The torque's standard deviation over the window (population).
  double torque_sd() const {
    const double m = torque_mean();
    return std::sqrt(std::max(0.0, sq_ / static_cast<double>(nt_) - m * m));
  }

  template <class A>
  void serialize(A& a) {
    a.io(open_), a.io(t0_);
    for (Half& h : half_)
      for (int c = 0; c < kChannels; ++c) a.io(h.n[c]), a.io(h.s[c]);
    a.io(st_), a.io(sq_), a.io(nt_);
  }

 private:
  struct Half {
    std::int64_t n[kChannels] = {0, 0, 0};
    double s[kChannels] = {0, 0, 0};
  };
  bool open_ = false;
  double t0_ = 0;
  Half half_[2];
  double st_ = 0, sq_ = 0;  // the torque's sum and sum of squares
  std::int64_t nt_ = 0;     // samples
};

}  // namespace drillcpp

namespace drillcpp {
// A member added to SteadyWindow must be listed in serialize(); then update this.
static_assert(sizeof(SteadyWindow) == 8 + 8 + 2 * SteadyWindow::kChannels * 16 + 3 * 8,
              "SteadyWindow changed: list the new member in serialize(), then update this");
}  // namespace drillcpp
