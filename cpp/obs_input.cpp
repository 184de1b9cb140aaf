#include "obs_input.hpp"

#include "obs_health.hpp"

namespace drillcpp {

namespace {
constexpr double kSpeedMax = 30.0;         // rad/s (286 RPM): beyond, and 3x the case's set point: RPM?
constexpr double kRopMax = 2.0;            // m/s: beyond is not a block velocity
constexpr double kRopOnBottomMax = 0.05;   // m/s (180 m/h) while cutting
constexpr double kDeadSpeedTime = 10.0;    // s of an unchanged speed channel under varying torque
constexpr double kSteadyTime = 5.0;        // s, averaging time of the measured speed's steadiness
}  // namespace

void InputConditioner::reset() {
  omega_f_ = torque_f_ = omega_d_ = tau0_hold_ = omega_hold_ = 0;
  have_speed_ = false;
  dev_tau_ = dev_w_ = 0;
  spikes_ = 0;
  w_avg_ = w_dev_ = tau_avg_ = 0;
  torque_low_s_ = torque_neg_s_ = dead_s_ = dead_tmin_ = dead_tmax_ = 0;
  last_raw_omega_ = NAN;
}

unsigned InputConditioner::check(const double* m, double tau0, double rop, bool rotating, bool on_bottom, double dtm,
                                 double mu_k) {
  unsigned f = 0;
  const double w = omega_f_;
  if (std::abs(m[kMeasOmega]) > std::max(kSpeedMax, 3.0 * s_.setpoint_max)) f |= kFlagSpeedScale;
  // Torque scale and sign against the string's sliding torque at the current
  // estimate (mu_k at least 0.1 so that a low estimate cannot hide a unit slip).
  const double sliding = std::max(mu_k, 0.1) * s_.contact;
  const bool judge = rotating && s_.contact > kMinContact;
  torque_low_s_ = (judge && std::abs(tau0) < 0.02 * sliding) ? torque_low_s_ + dtm : 0.0;
  torque_neg_s_ = (judge && (w >= 0 ? tau0 : -tau0) < -0.2 * sliding) ? torque_neg_s_ + dtm : 0.0;
  if (torque_low_s_ > kCheckHold) f |= kFlagTorqueScale;
  if (torque_neg_s_ > kCheckHold) f |= kFlagTorqueSign;
  if (std::abs(rop) > kRopMax || (on_bottom && rop > kRopOnBottomMax)) f |= kFlagRopScale;
  const double wob = m[kMeasWob];
  if (std::isfinite(wob) && (wob < -0.05 * s_.weight_in_mud || wob > s_.weight_in_mud)) f |= kFlagWobScale;
  // A frozen speed channel: the same value for long while the torque varies.
  const double tq = m[kMeasTorque];
  if (m[kMeasOmega] == last_raw_omega_) {
    dead_s_ += dtm;
    dead_tmin_ = std::min(dead_tmin_, tq);
    dead_tmax_ = std::max(dead_tmax_, tq);
  } else {
    dead_s_ = 0;
    dead_tmin_ = dead_tmax_ = tq;
  }
  last_raw_omega_ = m[kMeasOmega];
  if (rotating && dead_s_ > kDeadSpeedTime &&
      dead_tmax_ - dead_tmin_ > 0.2 * std::max(0.5 * std::abs(dead_tmax_ + dead_tmin_), 0.05 * sliding))
    f |= kFlagDeadSpeed;
  // Steadiness of the measured speed (first-order averages).
  const double as = dtm > 0 ? std::exp(-dtm / kSteadyTime) : 0.0;
  w_avg_ = as * w_avg_ + (1 - as) * w;
  tau_avg_ = as * tau_avg_ + (1 - as) * tau0;
  w_dev_ = as * w_dev_ + (1 - as) * std::abs(w - w_avg_);
  return f;
}

// A member added to InputConditioner must be listed in serialize() (or, if it
// is a setting, in Settings); then update this size (tests/cpp/test_checkpoint.cpp
// checks that a restored copy continues bit for bit).
static_assert(sizeof(InputConditioner) == sizeof(InputConditioner::Settings) + 17 * sizeof(double) + 8,
              "InputConditioner changed: list the new member in serialize(), then update this size");

}  // namespace drillcpp
