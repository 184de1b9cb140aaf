#include "obs_input.hpp"

#include "obs_health.hpp"

namespace drillcpp {

namespace {
constexpr double kSpeedMax = 30.0;         // rad/s (286 RPM): beyond, and 3x the case's set point: RPM?
constexpr double kRopMax = 2.0;            // m/s: beyond is not a block velocity
constexpr double kRopOnBottomMax = 0.05;   // m/s (180 m/h) while cutting
constexpr double kDeadSpeedTime = 10.0;    // s of an unchanged speed channel under varying torque
constexpr double kSteadyTime = 5.0;        // s, averaging time of the measured speed's steadiness
// Spikes: a change from the filtered value beyond kSpikeDevs typical changes
// plus kSpikeShare of the value's scale is not physical in one interval; the
// sample is replaced by the held (filtered) values, at most kSpikeRun in a
// row (a longer run is a real step).
constexpr double kSpikeDevs = 20.0, kSpikeShare = 0.5, kDevTime = 1.0;
constexpr int kSpikeRun = 3;
constexpr double kTorqueAbsurd = 1e7, kSpeedAbsurd = 1e3;  // N m, rad/s: never real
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

bool InputConditioner::is_spike(const double* m, double mu_k) {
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

double InputConditioner::filter(const double* m, double dtm, bool fresh) {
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
