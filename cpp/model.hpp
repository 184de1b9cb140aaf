// The model of a string: everything a run reads but never changes, solved
// once from a CaseSpec (geometry, grid, survey, the wave solver's per-node
// coefficients, the normal force's WOB-independent ingredients, and the
// settings: the true side friction, omega_c, the viscous damping, the top
// drive, the bit law with its formations, the schedules and the start
// depths). The simulator and the observer keep no CaseSpec. A Model is
// immutable after build_model: the simulator and the observer hold theirs
// as std::shared_ptr<const Model> and only ever read it; what a run changes
// (wave state, the normal force for the current WOB, the friction capacity)
// is its Data (cpp/run_data.hpp), built from the Model. Pinocchio's split.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "bit.hpp"
#include "case_spec.hpp"
#include "geometry.hpp"
#include "survey.hpp"
#include "wave_solver.hpp"

namespace drillcpp {

struct Model {
  std::vector<Section> sections;
  Grid grid;
  Survey survey;
  NormalForceModel normal_force = NormalForceModel::WeightOnly;
  // The normal force evaluated at zero WOB: its per-node geometry (MD,
  // buoyed weight, tangent and curvature) is what every WOB shares; a run's
  // Data copies it and updates the copy for its WOB.
  NormalForce nf;
  WaveCoefficients wave;      // impedance, inertia, contact radius, node weights, junctions
  double weight_in_mud = 0;   // the string's weight in mud, N (no WOB can exceed it)
  // The axial waves ([axial] enabled, MODEL.md §12): the sections on their
  // own characteristic grid with the same dt (empty when axial is off), and
  // the static hook load sum w_b cos(theta) dx (the hanging equilibrium).
  bool axial = false;
  std::vector<Section> axial_sections;
  Grid axial_grid;
  WaveCoefficients axial_wave;
  double static_hook_load = 0;
  // The case's settings, as the runs read them.
  double mu_static = 0, mu_kinetic = 0;      // the true side friction (the simulator's)
  double omega_c = 0, viscous_damping = 0;   // rad/s, 1/s (also in `wave`: omega_c, exp(-k_t dt))
  TopDriveParams top_drive;
  BitParams bit;                             // with a1, a2 from the physical bit when given (with_coefficients)
  std::vector<Formation> formations;         // [bit] formations (empty: `bit` everywhere)
  AxialParams axial_params;                  // [axial]: damping, top, autodriller, its WOB set point
  Schedule setpoint, torque, rop, wob;       // rad/s, N m, m/s, N
  double initial_bit_depth = 0, hole_depth = NAN;  // MD, m (NaN: never reached)
  double ssi_window_s = 0;
  // The top drive's command schedule: the torque in torque mode, else the set point.
  const Schedule& command() const { return top_drive.mode == TopDriveMode::Torque ? torque : setpoint; }
};

// Validates the case and solves its model (InputError naming the field), on
// the case's grid or on `grid` (the observer's own resolution).
Model build_model(const CaseSpec& spec);
Model build_model(const CaseSpec& spec, const GridRequest& grid);

// int r_o F_N dx over the string (N m per unit friction coefficient) and the
// twist at the top when every element carries that distribution, per unit mu.
struct ContactTorque {
  double torque, twist;
};
ContactTorque contact_torque(const std::vector<Section>& sections, const Eigen::ArrayXd& fn);

// The load the string below each node carries while turning at omega
// (the observer's warm start, docs/OBSERVER.md): kinetic side friction
// mu_k r_o F_N and viscous drag k_t (zeta / c_eff) |omega| per metre,
// integrated from the bit up by the trapezoid of contact_torque, into
// below[k] (nodes() values); returns the whole string's.
double string_load(const Model& m, const Eigen::ArrayXd& fn, double mu_k, double omega, Eigen::ArrayXd& below);

}  // namespace drillcpp
