#include "top_drive.hpp"

#include <cmath>

namespace drillcpp {

TopDrive::TopDrive(const TopDriveParams& p, double dt)
    : p_(p), dt_(dt), filter_gain_(p.filter_s > 0 ? 1.0 - std::exp(-dt / p.filter_s) : 1.0) {}

void TopDrive::reset() { omega_ = integral_ = filtered_ = tau_m_ = tau_0_ = 0; }

double TopDrive::step(double command, double zeta, double beta0, double extra) {
  const double h = dt_ / p_.inertia;
  const double old = omega_;
  if (p_.mode == TopDriveMode::Torque) {
    tau_m_ = command;
    omega_ = (omega_ + h * (tau_m_ + zeta * beta0 + extra)) / (1.0 + h * zeta);
  } else {
    filtered_ += filter_gain_ * (command - filtered_);
    if (p_.mode == TopDriveMode::Speed) {
      omega_ = filtered_;
    } else {
      // J (w' - w)/dt = kp (sp - w') + ki I + zeta (beta0 - w') + extra
      omega_ = (omega_ + h * (p_.kp * filtered_ + p_.ki * integral_ + zeta * beta0 + extra)) /
               (1.0 + h * (p_.kp + zeta));
      tau_m_ = p_.kp * (filtered_ - omega_) + p_.ki * integral_;
      integral_ += dt_ * (filtered_ - omega_);
    }
  }
  tau_0_ = zeta * (omega_ - beta0);
  if (p_.mode == TopDriveMode::Speed)
    tau_m_ = p_.inertia * (omega_ - old) / dt_ + tau_0_;
  return omega_;
}

}  // namespace drillcpp
