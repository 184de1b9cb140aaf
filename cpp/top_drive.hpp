// Top drive (MODEL.md §6): inertia J_TD driven by the motor torque against the
// string torque tau(0) = zeta (omega_TD - beta(0)). Modes: PI speed control
// with an optional first-order set-point filter, prescribed speed, prescribed
// motor torque, and two stick-slip mitigation controllers on top of the PI
// speed loop (docs/CONTROLLERS.md): impedance (the top absorbs upgoing
// torsional waves, with a slow speed loop) and softtorque (the string torque,
// band-passed around the first torsional mode, fed back into the set point).
// Integration is implicit in omega_TD (unconditionally stable).
#pragma once

namespace drillcpp {

enum class TopDriveMode { PI = 0, Speed = 1, Torque = 2, Impedance = 3, SoftTorque = 4 };

struct TopDriveParams {
  // defaults: cpp/params.def (CaseSpec's constructor)
  TopDriveMode mode = TopDriveMode::PI;
  double inertia = 0;   // kg m^2
  double kp = 0;        // N m s/rad
  double ki = 0;        // N m/rad
  double filter_s = 0;  // set-point filter time constant, 0 = none
  double impedance = 0;     // N m s/rad: the top's impedance (impedance, softtorque); 0: the top section's zeta
  double speed_loop_s = 0;  // s: impedance mode's slow speed loop; 0: the first-mode period
  double band_hz = 0;       // Hz: softtorque's band-pass centre; 0: the first torsional mode
  double band_q = 0;        // softtorque's band-pass quality factor
  double engage_s = 0;      // s: impedance, softtorque: plain PI before this time; 0: once the string turns
};

class TopDrive {
 public:
  TopDrive() = default;
  // zeta_top: the top section's impedance; mode_omega: the string's first
  // torsional mode (rad/s). They tune the mitigation controllers' defaults.
  TopDrive(const TopDriveParams& p, double dt, double zeta_top = 0, double mode_omega = 0);
  void reset();
  // Advances one internal step. `command` is the speed set point (rad/s) in PI
  // and speed modes, the motor torque (N m) in torque mode. `beta0` is the
  // incoming invariant at the top, `extra_torque` an additional torque on the
  // top-drive inertia (observer injection, 0 for the simulator).
  // Returns the new omega_TD; motor_torque() and string_torque() follow.
  double step(double command, double zeta, double beta0, double extra_torque = 0.0);
  double omega() const { return omega_; }
  double motor_torque() const { return tau_m_; }
  double string_torque() const { return tau_0_; }
  const TopDriveParams& params() const { return p_; }
  // The gains in use (defaults resolved): impedance (N m s/rad), slow-loop time
  // constant (s), band-pass centre (rad/s) and Q.
  double impedance() const { return z_; }
  double speed_loop_s() const { return t_slow_; }
  double band_omega() const { return w_band_; }
  double band_q() const { return q_; }
  // Whether a mitigation controller has engaged (always false in the other modes).
  bool engaged() const { return engaged_; }
  // The automatic engagement (engage_s = 0, docs/CONTROLLERS.md "Engaging"): the string
  // torque low-passed over kDetectFilter first-mode periods; the string turns once it
  // falls kDetectDrop below its peak (the break-off) or has not risen by kDetectDrop
  // over one first-mode period (a steady start without a break-off).
  static constexpr double kDetectFilter = 1.0 / 16.0, kDetectDrop = 0.1;

 private:
  TopDriveParams p_;
  double dt_ = 0, filter_gain_ = 1;
  double z_ = 0, t_slow_ = 0, w_band_ = 0, q_ = 0;
  double b0_ = 0, a1_ = 0, a2_ = 0;  // band-pass (bilinear, prewarped at w_band_): b1 = 0, b2 = -b0
  double omega_ = 0, integral_ = 0, filtered_ = 0, tau_m_ = 0, tau_0_ = 0;
  double slow_ = 0, s1_ = 0, s2_ = 0;  // slow speed loop output (rad/s), band-pass states (N m)
  long long steps_ = 0;                // steps before the controller engaged
  bool engaged_ = false;
  double t_mode_ = 0, detect_gain_ = 0;  // first-mode period (s), the detector's low-pass gain per step
  double tau_f_ = 0, peak_ = 0, rise_ = 0;  // low-passed |string torque|, its peak, its last 10 % rise (N m)
  long long driven_ = 0, rise_step_ = 0;    // steps since the set point left 0; the step of the last rise
  TopDriveMode active_mode();
  bool string_turns();
  void engage();
};

}  // namespace drillcpp
