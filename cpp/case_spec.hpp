// The whole case as plain values: what the C ABI's case handle collects and
// what the simulator and the observer are built from.
#pragma once
#include <cmath>
#include <vector>

#include "bit.hpp"
#include "geometry.hpp"
#include "schedule.hpp"
#include "survey.hpp"
#include "top_drive.hpp"

namespace drillcpp {

struct CaseSpec {
  std::vector<SectionSpec> sections;
  std::vector<double> survey_md, survey_inc, survey_azi;  // m, rad, rad
  NormalForceModel normal_force = NormalForceModel::WeightOnly;
  double mud_density = 0, gravity = 9.81;
  double mu_static = 0, mu_kinetic = 0, omega_c = 0.1, viscous_damping = 0;
  TopDriveParams top_drive;
  Schedule setpoint{0.0};  // rad/s (PI, speed modes)
  Schedule torque{0.0};    // N m   (torque mode)
  GridRequest grid{1000, 0, 0.01};
  BitParams bit;
  Schedule rop{0.0};       // block velocity, m/s, positive down
  Schedule wob{0.0};       // N, applied on bottom
  double bit_depth = NAN;  // MD of the bit at t = 0 (default: string length)
  double hole_depth = NAN; // MD of the hole bottom (default: never reached)
  double ssi_window_s = 20;

  // Validates every scalar field (names in messages). Geometry, survey and
  // grid are validated by their own constructors.
  void validate() const;
  double string_length() const;
  double initial_bit_depth() const { return std::isnan(bit_depth) ? string_length() : bit_depth; }
};

}  // namespace drillcpp
