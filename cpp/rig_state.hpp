// Rig-state detection and depth tracking from surface channels (docs/RIGSTATE.md).
//
// One row of a rig log (time, block position, hook load, RPM, torque, flow,
// standpipe pressure, pump strokes, bit and hole depth; NaN = not logged) in,
// one row out: the rig state, its WITS activity code, the bit and hole depth
// (as logged, or tracked from the block position while the string hangs from
// the block) and the facts the state was decided from. Owns: its settings
// (set(), by id) apart from its run state (the clock, the debounce, the
// learned block weight, the depth tracking and the bit-depth ring), which
// serialize() lists (the observer's pieces' convention, docs/OBSERVER.md
// "Pieces"). Fixed-size state only: update() allocates nothing.
#pragma once
#include <array>
#include <cmath>
#include <cstddef>
#include <string>

namespace drillcpp {

enum RigIn {
  kRigInTime = 0,
  kRigInBlockPos,   // m, height of the block (up positive)
  kRigInHookLoad,   // N
  kRigInRpm,        // rad/s
  kRigInTorque,     // N m (read, not used: the make-up torque spike must not count as rotation)
  kRigInFlowIn,     // m^3/s
  kRigInSpp,        // Pa
  kRigInPumpRate,   // strokes/s (all pumps)
  kRigInBitDepth,   // m MD
  kRigInHoleDepth,  // m MD
  kRigInputs
};

enum RigOut {
  kRigOutTime = 0,
  kRigOutState,
  kRigOutWits,
  kRigOutBitDepth,
  kRigOutHoleDepth,
  kRigOutInSlips,
  kRigOutOnBottom,
  kRigOutBitSpeed,     // m/s, positive down (deeper)
  kRigOutBlockWeight,  // N: the empty-block hook load in use (NaN: not known yet)
  kRigOutputs
};

enum RigStateCode {
  kRigUnknown = 0,
  kRigRotatingOnBottom,
  kRigSliding,
  kRigRotatingOffBottom,
  kRigReaming,
  kRigCirculating,
  kRigInSlips,
  kRigTrippingIn,
  kRigTrippingOut,
  kRigStationary,
  kRigStates
};

enum RigParam {
  kRigPBlockWeight = 0,
  kRigPSlipsMargin,
  kRigPOnBottomTol,
  kRigPFlowOn,
  kRigPPumpOn,
  kRigPSppOn,
  kRigPRpmOn,
  kRigPBlockSpeed,
  kRigPDebounce,
  kRigPSpeedWindow,
  kRigPAdvanceTime,
  kRigPInitialBitDepth,
  kRigPMaxRop,
  kRigParams
};

struct RigParamInfo {
  const char* name;  // settings key (Python, docs)
  const char* unit;  // SI
  double def;        // NaN: not set (learned or taken from the log)
  double min, max;   // valid range (NaN allowed where def is NaN)
  const char* hint;  // the likely mistake beyond max
};

const RigParamInfo& rig_param_info(int id);
const char* rig_state_name(int state);
int rig_state_wits(int state);

class RigState {
 public:
  RigState();
  // Throws InputError naming the setting, its value and the likely mistake.
  void set(int id, double value);
  double get(int id) const;
  void reset();
  // in: kRigInputs values (NaN = not provided); out: kRigOutputs values.
  // Never throws, never allocates. The time must not go backwards (checked by
  // check_time before; a non-finite time gives an unknown row).
  void update(const double* in, double* out);
  // Throws InputError for a time before the last accepted one (row i of a batch).
  void check_time(double t, bool has_prev, double prev, std::size_t row) const;
  bool started() const { return has_time_; }
  double last_time() const { return last_t_; }
  // The run state (cpp/checkpoint.hpp's archive convention).
  template <class A>
  void serialize(A& a) {
    a.io(has_time_), a.io(last_t_);
    a.io_in(current_, 0, kRigStates - 1, "current_"), a.io_in(candidate_, 0, kRigStates - 1, "candidate_");
    a.io(candidate_rows_), a.io(prev_rot_), a.io(prev_hl_), a.io(hl_min_), a.io(hl_max_), a.io(slips_), a.io(on_bottom_);
    a.io(prev_block_), a.io(bit_), a.io(hole_), a.io(hole_given_), a.io(adv_t_), a.io(adv_depth_);
    for (double& x : ring_t_) a.io(x);
    for (double& x : ring_x_) a.io(x);
    a.io_in(ring_n_, 0, kRing, "ring_n_"), a.io_in(ring_head_, 0, kRing - 1, "ring_head_");
  }

 private:
  static constexpr int kRing = 64;
  std::array<double, kRigParams> p_{};
  // time and debounce
  bool has_time_ = false;
  double last_t_ = 0;
  int current_ = kRigUnknown, candidate_ = kRigUnknown, candidate_rows_ = 0;
  // hook load: spike-guarded running min and max (learned block weight)
  int prev_rot_ = -1;
  double prev_hl_ = NAN, hl_min_ = NAN, hl_max_ = NAN;
  bool slips_ = false;
  bool on_bottom_ = false;
  // depth tracking
  double prev_block_ = NAN, bit_ = NAN, hole_ = NAN;
  bool hole_given_ = false;
  // sliding: the last time the hole deepened by kAdvanceStep
  double adv_t_ = -INFINITY, adv_depth_ = NAN;
  // bit-depth history for the bit speed
  std::array<double, kRing> ring_t_{}, ring_x_{};
  int ring_n_ = 0, ring_head_ = 0;
  double block_weight() const;
};

}  // namespace drillcpp
