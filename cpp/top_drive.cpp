#include "top_drive.hpp"

#include <cmath>

namespace drillcpp {

namespace {
constexpr double kTwoPi = 6.283185307179586;
}

TopDrive::TopDrive(const TopDriveParams& p, double dt, double zeta_top, double mode_omega)
    : p_(p), dt_(dt), filter_gain_(p.filter_s > 0 ? 1.0 - std::exp(-dt / p.filter_s) : 1.0) {
  z_ = p.impedance > 0 ? p.impedance : zeta_top;
  // The slow loop makes the top stiffer below 1/T_s: |R| = 1/|1 + i w T_s| (docs/CONTROLLERS.md);
  // two periods of the first mode put that near 0.1 at the stick-slip frequency.
  t_slow_ = p.speed_loop_s > 0 ? p.speed_loop_s : (mode_omega > 0 ? 2.0 * kTwoPi / mode_omega : 10.0);
  w_band_ = p.band_hz > 0 ? kTwoPi * p.band_hz : mode_omega;
  q_ = p.band_q;
  t_mode_ = mode_omega > 0 ? kTwoPi / mode_omega : 10.0;
  detect_gain_ = dt > 0 ? 1.0 - std::exp(-dt / (kDetectFilter * t_mode_)) : 1.0;
  if (w_band_ > 0 && q_ > 0 && dt > 0) {
    const double k = w_band_ / std::tan(0.5 * w_band_ * dt), kw = k * w_band_ / q_, w2 = w_band_ * w_band_;
    const double norm = k * k + kw + w2;
    b0_ = kw / norm;
    a1_ = 2.0 * (w2 - k * k) / norm;
    a2_ = (k * k - kw + w2) / norm;
  }
}

void TopDrive::reset() {
  omega_ = integral_ = filtered_ = tau_m_ = tau_0_ = slow_ = s1_ = s2_ = 0;
  steps_ = 0;
  engaged_ = false;
  tau_f_ = peak_ = rise_ = 0;
  driven_ = rise_step_ = 0;
}

// Engages bumplessly: the states set as if the string torque had always been the
// last one (slow loop u = tau0/Z, band-pass at rest with output 0).
void TopDrive::engage() {
  engaged_ = true;
  slow_ = tau_0_ / z_;
  s1_ = s2_ = -b0_ * tau_0_;
}

// The automatic engagement's detector, on the string torque of the last step: while
// the set point is 0 nothing turns; then |tau0| low-passed over T1/16 rises while
// the top winds the string up and falls once the string breaks free (the bit turns
// faster than the top). The string turns once it is 10 % below its peak, or once it
// has not risen by 10 % for a first-mode period T1 (a string that turns without a
// break-off). T1/16 smooths the staircase of the wind-up (a step per round trip of
// the waves; its dips stay under 6 % on Well B, docs/CONTROLLERS.md).
bool TopDrive::string_turns() {
  if (filtered_ == 0 && driven_ == 0) return false;
  ++driven_;
  tau_f_ += detect_gain_ * (std::abs(tau_0_) - tau_f_);
  if (tau_f_ > peak_) peak_ = tau_f_;
  if (tau_f_ > (1.0 + kDetectDrop) * rise_) {
    rise_ = tau_f_;
    rise_step_ = driven_;
  }
  return tau_f_ < (1.0 - kDetectDrop) * peak_ || static_cast<double>(driven_ - rise_step_) * dt_ >= t_mode_;
}

// The mode of this step: a mitigation controller runs as plain PI until engage_s,
// or with engage_s = 0 until the string turns (string_turns), then engages.
TopDriveMode TopDrive::active_mode() {
  if (p_.mode != TopDriveMode::Impedance && p_.mode != TopDriveMode::SoftTorque) return p_.mode;
  if (!engaged_) {
    if (p_.engage_s > 0 ? static_cast<double>(++steps_) * dt_ >= p_.engage_s : string_turns()) engage();
  }
  return engaged_ ? p_.mode : TopDriveMode::PI;
}

double TopDrive::step(double command, double zeta, double beta0, double extra) {
  const double h = dt_ / p_.inertia;
  const double old = omega_;
  const TopDriveMode mode = active_mode();
  if (mode == TopDriveMode::Torque) {
    tau_m_ = command;
    omega_ = (omega_ + h * (tau_m_ + zeta * beta0 + extra)) / (1.0 + h * zeta);
  } else {
    filtered_ += filter_gain_ * (command - filtered_);
    if (mode == TopDriveMode::Speed) {
      omega_ = filtered_;
    } else {
      // The PI loop's set point is sp = a - g tau0, with the string torque of this
      // step tau0 = zeta (w' - beta0): PI a = filtered, g = 0; impedance
      // a = filtered + u, g = 1/Z; softtorque a = filtered - s1/Z, g = b0/Z (the
      // band-pass output is b0 tau0 + s1). Then
      // J (w' - w)/dt = kp (sp - w') + ki I + zeta (beta0 - w') + extra is linear in w'.
      double a = filtered_, g = 0;
      if (mode == TopDriveMode::Impedance) {
        a += slow_;
        g = 1.0 / z_;
      } else if (mode == TopDriveMode::SoftTorque) {
        a -= s1_ / z_;
        g = b0_ / z_;
      }
      omega_ = (omega_ + h * (p_.kp * (a + g * zeta * beta0) + p_.ki * integral_ + zeta * beta0 + extra)) /
               (1.0 + h * (p_.kp * (1.0 + g * zeta) + zeta));
      const double tau0 = zeta * (omega_ - beta0), sp = a - g * tau0;
      tau_m_ = p_.kp * (sp - omega_) + p_.ki * integral_;
      integral_ += dt_ * (sp - omega_);
      if (mode == TopDriveMode::Impedance) {
        // slow loop: T_s du/dt = tau0/Z + (filtered - w) - u
        slow_ += dt_ * (tau0 / z_ + (filtered_ - omega_) - slow_) / t_slow_;
      } else if (mode == TopDriveMode::SoftTorque) {
        const double y = b0_ * tau0 + s1_;  // band-pass, transposed direct form II (b1 = 0, b2 = -b0)
        s1_ = s2_ - a1_ * y;
        s2_ = -b0_ * tau0 - a2_ * y;
      }
    }
  }
  tau_0_ = zeta * (omega_ - beta0);
  if (mode == TopDriveMode::Speed)
    tau_m_ = p_.inertia * (omega_ - old) / dt_ + tau_0_;
  return omega_;
}

}  // namespace drillcpp
