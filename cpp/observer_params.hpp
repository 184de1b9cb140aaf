// Observer settings: initial estimates, gains and thresholds (docs/OBSERVER.md).
// Their defaults and bounds are rows of cpp/params.def.
#pragma once
#include "geometry.hpp"

namespace drillcpp {

// The physical bounds of every estimate: the adaptive laws clamp to them,
// and they are the upper bounds of the initial estimates in cpp/params.def
// (observer.mu_static, mu_kinetic, a1_N, a2_Nm), which use these names.
constexpr double kMuMax = 1.0, kA1Max = 5e7, kA2Max = 1e5;  // -, N, N m

enum class ObsInput { MotorTorque = 0, SurfaceTorque = 1 };
// Initial state: auto = quasi-steady from the first valid sample if it shows
// rotation, else at rest; rest; steady = always quasi-steady.
enum class ObsStart { Auto = 0, Rest = 1, Steady = 2 };
enum class ObsSplit { Fit = 0, Gradient = 1 };

struct ObserverParams {
  ObserverParams();  // the defaults of cpp/params.def
  double mu_static, mu_kinetic, a1, a2;  // initial estimates
  ObsInput input;  // the robust mode: no derivative of a noisy speed
  int cells;                 // 0: the case's resolution
  double top_reflection;   // kappa: error reflection at the top (0 = non-reflecting)
  double input_filter_s;  // first-order filter on the measured speed and torque
  double inertia_filter_s; // motor-torque mode: filter of tau_m - J_TD d(omega)/dt
  double junction_gain;    // P1
  double adapt_time_mu_s;  // time constant of the side-friction laws
  double adapt_time_bit_s; // time constant of the bit-rock laws
  double omega_on;  // rotating above this top-drive speed, rad/s (5 RPM)
  double rop_on;  // axial motion above this block speed, m/s
  double settle_s;         // on bottom this long before tuning a1, a2
  double excitation_window_s;
  double excitation_threshold;  // relative std of v/omega_b needed to separate a1 from a2
  double max_gap_s;     // a forward time jump beyond this is refused (a bad timestamp)
  double dropout_gap_s;    // an interval beyond this between samples is a dropout
  ObsStart start;
  ObsSplit split;  // a1 from the operating-point fit (the level adapts), or the gradient law alone
  double lockup_time_s;   // model bit stuck this long under steady measured rotation: lock-up
  void validate() const;
  // The grid the observer runs on: the case's, or `cells` cells when set
  // (messages then blame observer.cells, which has no cell size).
  GridRequest grid(const GridRequest& case_grid) const;
};

}  // namespace drillcpp
