// The string at a bit depth: the steady loads of the case's string when its
// bit hangs at another depth than the case's (docs/OPERATING_POINTS.md
// "The string follows the depth"). A rig adds a stand at each connection, so
// the string of a log grows with the hole: here the top section is
// lengthened (or shortened) so that the bit sits at the asked depth, the BHA
// and the sections below the top one unchanged, in the same survey, mud and
// normal-force model as the simulator's (cpp/survey.hpp).
//
// Owns: the case's section list, survey and the fixed values the loads need
// (MD of the top, mud density, gravity, normal-force model, viscous damping).
// No run state (nothing to checkpoint). at() builds the string's nodes for
// that depth (it allocates: it is for the operating-point path, a table over
// depth, not for a real-time step).
#pragma once
#include <vector>

#include "case_spec.hpp"
#include "geometry.hpp"
#include "survey.hpp"

namespace drillcpp {

struct StringLoads {
  double length = 0;           // m, string length at that bit depth
  double torque_per_mu = 0;    // N m per unit mu: int r_o F_N ds (rotating, at the WOB)
  double drag_per_rad_s = 0;   // N m per rad/s: viscous drag of the whole string
  double hanging = 0;          // N: the rotating string's effective tension at the top (no axial friction)
  double pick_up = 0;          // N: the same moving up with axial friction mu_axial
  double slack_off = 0;        // N: the same moving down
};

// The case with its bit at `bit_depth` m MD: the top section lengthened or
// shortened by as much (the string the observer models after a connection,
// drillcpp_obs_set_bit_depth), the hole bottom no shallower than the bit.
// InputError (field "bit_depth") as StringAtDepth::at refuses a depth.
CaseSpec spec_at_depth(const CaseSpec& spec, double bit_depth);

class StringAtDepth {
 public:
  // Validates the case as the simulator does (InputError naming the field).
  explicit StringAtDepth(const CaseSpec& spec);
  // The loads with the bit at `bit_depth` m MD and `wob` N on it (0: off
  // bottom), pick-up and slack-off at axial friction `mu_axial`. InputError
  // when the depth leaves no room for the sections below the top one, or
  // the survey does not reach it.
  StringLoads at(double bit_depth, double wob, double mu_axial) const;
  double case_bit_depth() const { return case_bit_depth_; }
  double min_bit_depth() const { return md_top_ + below_top_; }  // the top section at zero length
  // Refuses a bit depth that leaves no room for the top section or lies beyond the survey.
  void check_depth(double bit_depth) const;

 private:
  std::vector<SectionSpec> specs_;
  Survey survey_;
  NormalForceModel model_;
  double md_top_, mud_density_, gravity_, viscous_damping_, below_top_, case_bit_depth_, cell_m_;
};

}  // namespace drillcpp
