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

// The coupled axial model (MODEL.md §12): [axial].
enum class AxialTop { Velocity = 0, Autodriller = 1 };
struct AxialParams {
  bool enabled = false;
  double damping = 0;   // k_a, 1/s
  AxialTop top = AxialTop::Velocity;
  double ad_kp = 0, ad_ki = 0, ad_max_rop = 0;  // (m/s)/N, (m/s)/(N s), m/s
  Schedule wob_setpoint;  // N (autodriller)
};

// Scalar defaults come from the parameter table (cpp/params.def) through the
// constructors of CaseSpec, BitParams and SectionSpec (params.cpp); nothing
// else holds a default.
struct CaseSpec {
  CaseSpec();
  std::vector<SectionSpec> sections;
  std::vector<double> survey_md, survey_inc, survey_azi;  // m, rad, rad
  NormalForceModel normal_force;
  double mud_density, gravity;                              // kg/m^3, m/s^2
  double mu_static, mu_kinetic, omega_c, viscous_damping;   // -, -, rad/s, 1/s
  TopDriveParams top_drive;
  Schedule setpoint;  // rad/s (PI, speed modes)
  Schedule torque;    // N m   (torque mode)
  GridRequest grid;
  BitParams bit;
  // [bit] formations: rock layers by top MD, increasing (MODEL.md §8); empty: the bit's rock everywhere.
  std::vector<Formation> formations;
  Schedule rop;       // block velocity, m/s, positive down
  Schedule wob;       // N, applied on bottom
  double bit_depth;   // MD of the bit at t = 0 (NaN: the string length)
  double hole_depth;  // MD of the hole bottom (NaN: never reached)
  double ssi_window_s;
  double duration_s;  // length of a run from the case (the CLI and Python read it)
  AxialParams axial;

  // Validates every scalar field against the table and the relations
  // between fields (names in messages). Geometry, survey and grid are
  // validated by their own constructors.
  void validate() const;
  // What a simulator needs beyond validate(): a bit law. [bit] radius_m alone
  // serves an observer (it estimates a1, a2); a simulator is refused, naming the keys.
  void validate_for_simulator() const;
  // The physical bit: all five of radius_m, specific_energy_Pa, mu_gamma,
  // wear_flat_m and contact_stress_Pa, radius_m alone (a bit size), or none.
  void validate_physical_bit() const;
  double string_length() const;
  // Refuses bad layers (names in messages): tops finite and strictly increasing, eps > 0, sigma >= 0, the
  // physical bit given. Called by validate() and the C setter.
  void validate_formations() const;
  void validate_formations_values() const;  // the same without the physical bit (the loader, per line)
  double initial_bit_depth() const { return std::isnan(bit_depth) ? string_length() : bit_depth; }
};

struct ObserverParams;
// The whole case as the loader checks it once every key is read: each section,
// CaseSpec::validate, the observer's settings (drillcpp_case_validate, load_case).
void validate_case(const CaseSpec& spec, const ObserverParams& obs);

}  // namespace drillcpp
