// The observer's input conditioning (docs/OBSERVER.md "Pieces"): owns what
// it makes of the measured channels before the model sees them. The
// first-order filters on speed and torque (and, in motor-torque mode, the
// reconstruction tau(0) = tau_m - J_TD domega/dt), the values held through a
// dropout, the spike guard (typical sample-to-sample changes and the run of
// refused samples), the 5 s averages of the measured speed and torque (their
// steadiness, the model bit's threshold), and the plausibility checks of the
// raw channels (unit slips, a dead speed sensor) with their timers.
// Its settings are fixed at construction; serialize() lists its run state.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "observer_params.hpp"

namespace drillcpp {

// Measurement columns (NaN in an optional channel means "not provided"; NaN
// in speed or torque is a dropout).
enum MeasColumn { kMeasTime = 0, kMeasOmega, kMeasTorque, kMeasRop, kMeasBitDepth, kMeasHoleDepth, kMeasWob,
                  kMeasOnBottom, kMeasColumns };

// The model bit's regularisation threshold is at least this share of the mean
// measured speed, so its restart torque a2 + a1 v / omega_c stays within 2x the
// level at that speed: a model bit that sticks where the real one does not
// cannot stay stuck for want of a torque the string never carries.
constexpr double kRestartShare = 0.5;

// Spikes: a change from the filtered value beyond kSpikeDevs typical changes
// plus kSpikeShare of the value's scale is not physical in one interval; the
// sample is replaced by the held (filtered) values, at most kSpikeRun in a
// row (a longer run is a real step).
constexpr double kSpikeDevs = 20.0, kSpikeShare = 0.5, kDevTime = 1.0;
constexpr int kSpikeRun = 3;
constexpr double kTorqueAbsurd = 1e7, kSpeedAbsurd = 1e3;  // N m, rad/s: never real

class InputConditioner {
 public:
  struct Settings {
    ObsInput input = ObsInput::SurfaceTorque;
    double input_filter_s = 0, inertia_filter_s = 0;
    double inertia = 0;          // J_TD, kg m^2 (motor-torque mode)
    double setpoint_max = 0;     // largest |set point| of the case's schedule, rad/s
    double weight_in_mud = 0;    // N: no WOB can exceed it
    double contact = 1;          // int r_o F_N dx at WOB 0, N m per unit mu
    double omega_on = 0;         // rotating above this, rad/s
  };
  InputConditioner() = default;
  explicit InputConditioner(const Settings& s) : s_(s) {}
  void reset();

  // A sample whose speed or torque jumps beyond any physical change in one
  // interval (or is absurd); mu_k is the current estimate (its sliding torque
  // scales the torque's jump). Once per sample, like filter(): inline.
  inline bool is_spike(const double* m, double mu_k);
  // Sample and hold: the filtered values stand in for a refused sample.
  void replace(double* m) const {
    m[kMeasOmega] = omega_f_;
    m[kMeasTorque] = torque_f_;
  }
  // Filters a valid sample (`fresh`: the filters restart from it); returns
  // the torque at the top tau(0), which is also held for open-loop steps.
  inline double filter(const double* m, double dtm, bool fresh);
  // After a valid sample's steps: the speed held through the next dropout.
  void hold() {
    omega_hold_ = omega_f_;
    have_speed_ = true;
  }
  // Plausibility of one valid sample's raw channels and the 5 s averages;
  // returns the input flags (speed, torque and ROP scale, torque sign, WOB,
  // dead speed).
  unsigned check(const double* m, double tau0, double rop, bool rotating, bool on_bottom, double dtm, double mu_k);

  double omega_f() const { return omega_f_; }
  double omega_hold() const { return omega_hold_; }
  double tau0_hold() const { return tau0_hold_; }
  bool have_speed() const { return have_speed_; }
  // The 5 s means of the measured speed (and its mean deviation) and top torque.
  double w_avg() const { return w_avg_; }
  double w_dev() const { return w_dev_; }
  double tau_avg() const { return tau_avg_; }
  // The model bit's threshold: the law's, at least kRestartShare of the mean speed.
  double bit_omega_c(double law_omega_c) const { return std::max(law_omega_c, kRestartShare * std::abs(w_avg_)); }

  template <class A>
  void serialize(A& a) {
    a.io(omega_f_), a.io(torque_f_), a.io(omega_d_), a.io(tau0_hold_), a.io(omega_hold_), a.io(have_speed_);
    a.io(dev_tau_), a.io(dev_w_), a.io_in(spikes_, 0, std::numeric_limits<int>::max(), "spikes_");
    a.io(w_avg_), a.io(w_dev_), a.io(tau_avg_);
    a.io(torque_low_s_), a.io(torque_neg_s_), a.io(dead_s_), a.io(dead_tmin_), a.io(dead_tmax_), a.io(last_raw_omega_);
  }

 private:
  Settings s_;
  double omega_f_ = 0, torque_f_ = 0, omega_d_ = 0, tau0_hold_ = 0, omega_hold_ = 0;
  bool have_speed_ = false;
  double dev_tau_ = 0, dev_w_ = 0;  // typical sample-to-sample changes
  int spikes_ = 0;                  // consecutive samples refused as spikes
  double w_avg_ = 0, w_dev_ = 0, tau_avg_ = 0;
  double torque_low_s_ = 0, torque_neg_s_ = 0, dead_s_ = 0, dead_tmin_ = 0, dead_tmax_ = 0, last_raw_omega_ = NAN;
};

inline bool InputConditioner::is_spike(const double* m, double mu_k) {
  const double w = m[kMeasOmega], tq = m[kMeasTorque];
  if (!std::isfinite(w) || !std::isfinite(tq)) return false;  // a dropout, not a spike
  const double sliding = std::max(mu_k, 0.1) * s_.contact;
  const double dw = std::abs(w - omega_f_), dt = std::abs(tq - torque_f_);
  const bool absurd = std::abs(w) > kSpeedAbsurd || std::abs(tq) > kTorqueAbsurd;
  const bool jump = dw > kSpikeDevs * dev_w_ + kSpikeShare * std::max(std::abs(omega_f_), 2.0) ||
                    dt > kSpikeDevs * dev_tau_ + kSpikeShare * std::max(std::abs(torque_f_), sliding);
  if (absurd || (jump && spikes_ < kSpikeRun)) {
    ++spikes_;
    return true;
  }
  spikes_ = 0;
  const double a = std::exp(-0.01 / kDevTime);  // per sample; the typical change is a scale, not a rate
  dev_w_ = a * dev_w_ + (1 - a) * dw;
  dev_tau_ = a * dev_tau_ + (1 - a) * dt;
  return false;
}

inline double InputConditioner::filter(const double* m, double dtm, bool fresh) {
  // First-order filter on speed and torque; in motor-torque mode the string
  // torque at the top follows from the top-drive equation (11):
  // tau(0) = tau_m - J_TD d(omega)/dt.
  // The reconstruction differentiates the speed, so it has its own, slower
  // filter (applied to both terms, which keeps them in phase).
  auto gain = [&](double tf) { return (fresh || tf <= 0) ? 0.0 : std::exp(-dtm / tf); };
  const double a = gain(s_.input_filter_s);
  double tau0;
  omega_f_ = a * omega_f_ + (1 - a) * m[kMeasOmega];
  if (s_.input == ObsInput::MotorTorque) {
    const double ad = gain(s_.inertia_filter_s);
    const double prev = fresh ? m[kMeasOmega] : omega_d_;
    omega_d_ = ad * omega_d_ + (1 - ad) * m[kMeasOmega];
    torque_f_ = ad * torque_f_ + (1 - ad) * m[kMeasTorque];
    tau0 = torque_f_ - (dtm > 0 && !fresh ? s_.inertia * (omega_d_ - prev) / dtm : 0.0);
  } else {
    torque_f_ = a * torque_f_ + (1 - a) * m[kMeasTorque];
    tau0 = torque_f_;
  }
  tau0_hold_ = tau0;
  return tau0;
}

}  // namespace drillcpp
