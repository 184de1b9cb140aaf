// Rig-state detection and depth tracking (rig_state.hpp; decisions and
// thresholds in docs/RIGSTATE.md).
#include "rig_state.hpp"

#include <algorithm>
#include <cmath>

#include "errors.hpp"

namespace drillcpp {

namespace {

constexpr double kRpm = 2.0 * M_PI / 60.0;   // rad/s per rpm
constexpr double kAdvanceStep = 0.05;        // m the hole must deepen to count as "bit advancing"
constexpr double kLearnDrop = 3.0;           // a learned block weight: the hook load fell 3 margins
constexpr double kSlipsExit = 1.5;           // leave slips above block weight + 1.5 margins
constexpr double kOffBottomExit = 2.0;       // leave "on bottom" beyond 2 tolerances
constexpr double kMaxSpeedGap = 60.0;        // s: no bit speed across a longer gap

const RigParamInfo kInfo[kRigParams] = {
    {"block_weight_N", "N", NAN, 0, 5e6,
     "5 MN is beyond any block: a hook load in kN or lbf read as N? (NaN: learned from the log)"},
    {"slips_margin_N", "N", 80e3, 1e3, 2e6, "2 MN is beyond any block: a value in kgf or lbf read as N?"},
    {"on_bottom_tolerance_m", "m", 0.3, 0.01, 10, "more than 10 m off the bottom is not on bottom: a value in cm?"},
    {"flow_on_m3_s", "m^3/s", 100.0 / 60000.0, 1e-6, 0.2,
     "0.2 m^3/s is 12 000 L/min: a value in L/min or gal/min read as m^3/s?"},
    {"pump_on_1_s", "1/s", 5.0 / 60.0, 1e-4, 10, "10 strokes/s is 600 spm: a value in spm read as strokes/s?"},
    {"spp_on_Pa", "Pa", 1e6, 1e3, 1e8, "100 MPa is beyond any standpipe: a value in kPa or psi read as Pa?"},
    {"rpm_on_rad_s", "rad/s", 5.0 * kRpm, 1e-3, 10,
     "10 rad/s is 95 rpm, beyond any 'not rotating' threshold: a value in rpm? the core takes rad/s"},
    {"block_speed_m_s", "m/s", 0.03, 1e-3, 2, "2 m/s is 120 m/min, faster than any trip: a value in m/min or m/h?"},
    {"debounce_rows", "rows", 2, 1, 100, "over 100 rows a state would lag by minutes"},
    {"speed_window_s", "s", 3.0, 0.1, 120, "a bit-speed window over 2 min smears every trip stand"},
    {"advance_time_s", "s", 60.0, 1, 3600, "sliding would be kept an hour after the bit stopped advancing"},
    {"initial_bit_depth_m", "m", NAN, 0, 2e4, "beyond 20 km MD: a depth in ft or cm?"},
    {"max_rop_m_s", "m/s", 0.05, 1e-3, 1, "1 m/s is 3600 m/h, beyond any drilling: a value in m/h?"},
};

const char* const kNames[kRigStates] = {"unknown",     "rotating_on_bottom", "sliding",      "rotating_off_bottom",
                                        "reaming",     "circulating",        "in_slips",     "tripping_in",
                                        "tripping_out", "stationary"};
const int kWits[kRigStates] = {0, 2, 2, 7, 4, 7, 3, 8, 9, 0};

}  // namespace

const RigParamInfo& rig_param_info(int id) { return kInfo[id]; }
const char* rig_state_name(int state) { return state >= 0 && state < kRigStates ? kNames[state] : nullptr; }
int rig_state_wits(int state) { return state >= 0 && state < kRigStates ? kWits[state] : -1; }

RigState::RigState() {
  for (int i = 0; i < kRigParams; ++i) p_[i] = kInfo[i].def;
}

void RigState::set(int id, double v) {
  if (id < 0 || id >= kRigParams)
    throw InputError("rig: unknown setting id " + std::to_string(id) + " (0 to " + std::to_string(kRigParams - 1) +
                     ", DRILLCPP_RIG_P_*)");
  const RigParamInfo& in = kInfo[id];
  // the message is built only on a refusal (a setting accepted allocates nothing)
  auto what = [&] { return std::string("rig.") + in.name + " = " + fmt_num(v) + " " + in.unit; };
  if (std::isnan(v) && std::isnan(in.def)) {
    p_[id] = v;  // back to "not set"
    return;
  }
  if (!std::isfinite(v)) throw InputError(what() + ": must be a finite number");
  if (v < in.min) throw InputError(what() + " is below " + fmt_num(in.min) + " " + in.unit);
  if (v > in.max) throw InputError(what() + " is beyond " + fmt_num(in.max) + " " + in.unit + ": " + in.hint);
  if (id == kRigPDebounce && v != std::floor(v)) throw InputError(what() + ": must be a whole number of rows");
  p_[id] = v;
}

double RigState::get(int id) const {
  if (id < 0 || id >= kRigParams) throw InputError("rig: unknown setting id " + std::to_string(id));
  return p_[id];
}

void RigState::reset() {
  const auto keep = p_;
  *this = RigState();
  p_ = keep;
}

void RigState::check_time(double t, bool has_prev, double prev, std::size_t row) const {
  if (std::isfinite(t) && has_prev && t < prev)
    throw InputError("rig: row " + std::to_string(row) + " time " + fmt_num(t) +
                     " s is before the previous row's " + fmt_num(prev) +
                     " s (rows must be in time order; an unsorted log or a clock reset?)");
}

double RigState::block_weight() const {
  if (!std::isnan(p_[kRigPBlockWeight])) return p_[kRigPBlockWeight];
  // Learned: the lowest hook load seen without rotation, once the log has shown a drop of more
  // than kLearnDrop margins below the highest (before that the minimum is the string).
  if (std::isfinite(hl_min_) && hl_max_ - hl_min_ > kLearnDrop * p_[kRigPSlipsMargin]) return hl_min_;
  return NAN;
}

void RigState::update(const double* in, double* out) {
  for (int k = 0; k < kRigOutputs; ++k) out[k] = NAN;
  const double t = in[kRigInTime];
  out[kRigOutTime] = t;
  out[kRigOutState] = kRigUnknown;
  out[kRigOutWits] = kWits[kRigUnknown];
  if (!std::isfinite(t)) return;  // an unknown row; nothing learned from it

  // ---- hook load: learned block weight and slips (with hysteresis) ----
  const double hl = in[kRigInHookLoad];
  const double rpm = in[kRigInRpm];
  const int rot = std::isfinite(rpm) ? (std::fabs(rpm) > p_[kRigPRpmOn] ? 1 : 0) : -1;
  if (std::isfinite(hl)) {
    if (std::isfinite(prev_hl_)) {
      // a single spike moves neither: the max of two rows for the minimum, the min for the maximum
      const double lo = std::max(hl, prev_hl_), hi = std::min(hl, prev_hl_);
      // the empty block is looked for among rows without rotation only (drilling's hook load, less
      // the weight on bit, would pass for it)
      if (rot == 0 && prev_rot_ == 0) hl_min_ = std::isfinite(hl_min_) ? std::min(hl_min_, lo) : lo;
      hl_max_ = std::isfinite(hl_max_) ? std::max(hl_max_, hi) : hi;
    }
    prev_hl_ = hl;
  }
  prev_rot_ = rot;
  const double bw = block_weight();
  const bool slips_known = std::isfinite(hl) && std::isfinite(bw);
  if (slips_known) {
    const double m = p_[kRigPSlipsMargin];
    slips_ = slips_ ? hl < bw + kSlipsExit * m : hl < bw + m;
  }
  const bool in_slips = slips_known && slips_;
  out[kRigOutBlockWeight] = bw;
  out[kRigOutInSlips] = slips_known ? (slips_ ? 1.0 : 0.0) : NAN;

  // ---- depths: as logged, else tracked from the block ----
  const double bd = in[kRigInBitDepth], hd = in[kRigInHoleDepth], bp = in[kRigInBlockPos];
  if (std::isnan(bit_)) {
    if (std::isfinite(bd)) bit_ = bd;
    else if (std::isfinite(p_[kRigPInitialBitDepth])) bit_ = p_[kRigPInitialBitDepth];
    else if (std::isfinite(hd)) bit_ = hd;  // the log starts on bottom
    else if (std::isfinite(bp)) bit_ = 0.0;  // depths relative to the start, on bottom
  }
  if (std::isfinite(bd)) {
    bit_ = bd;
  } else if (std::isfinite(bp) && std::isfinite(prev_block_) && std::isfinite(bit_)) {
    // the string moves with the block only while it hangs from it: the motion since the last row
    // counts when this row hangs (a pick-up out of the slips moves the string; the block settles
    // still before the slips are set, then moves without it)
    if (!in_slips) bit_ -= bp - prev_block_;
  }
  if (std::isfinite(bp)) prev_block_ = bp;
  if (std::isfinite(hd)) {
    hole_ = hd;
    hole_given_ = true;
    if (!std::isfinite(bd) && std::isfinite(bit_)) bit_ = std::min(bit_, hole_);  // the bit cannot be below the bottom
  } else if (std::isfinite(bit_)) {
    // tracked (or after the log's hole depth dropped out): the deepest bit depth reached, deepening
    // no faster than max_rop (a faster advance below the bottom is a jump of the block-position
    // sensor, not drilling: the bit is held at the bottom)
    if (!std::isfinite(hole_)) {
      hole_ = bit_;
    } else if (bit_ > hole_) {
      const double dt = has_time_ && t > last_t_ ? t - last_t_ : 0.0;
      if (std::isfinite(bd)) hole_ = bit_;  // a logged bit depth is believed
      else hole_ = bit_ = std::min(bit_, hole_ + p_[kRigPMaxRop] * dt);
    }
  }
  if (!std::isfinite(bit_)) bit_ = NAN;
  out[kRigOutBitDepth] = bit_;
  out[kRigOutHoleDepth] = hole_;
  const bool depth_known = std::isfinite(bit_) && std::isfinite(hole_) && (std::isfinite(bd) || std::isfinite(bp));

  // bit speed over the window (positive down)
  double speed = NAN;
  if (depth_known) {
    if (ring_n_ > 0) {
      int best = -1;
      for (int k = 0; k < ring_n_; ++k) {
        const int i = (ring_head_ - 1 - k + kRing) % kRing;
        if (k == 0 || t - ring_t_[i] <= p_[kRigPSpeedWindow]) best = i;
        else break;
      }
      const double dt = t - ring_t_[best];
      if (dt > 0 && dt <= kMaxSpeedGap) speed = (bit_ - ring_x_[best]) / dt;
    }
    if (ring_n_ == 0 || t > ring_t_[(ring_head_ - 1 + kRing) % kRing]) {
      ring_t_[ring_head_] = t;
      ring_x_[ring_head_] = bit_;
      ring_head_ = (ring_head_ + 1) % kRing;
      ring_n_ = std::min(ring_n_ + 1, kRing);
    }
  } else {
    ring_n_ = 0;  // the history no longer joins on
  }
  out[kRigOutBitSpeed] = speed;

  // on bottom (hysteresis)
  bool bottom_known = depth_known;
  if (bottom_known) {
    const double off = hole_ - bit_, tol = p_[kRigPOnBottomTol];
    on_bottom_ = on_bottom_ ? off < kOffBottomExit * tol : off < tol;
    if (in_slips) on_bottom_ = false;  // a string in the slips is off bottom
  }
  out[kRigOutOnBottom] = bottom_known ? (on_bottom_ ? 1.0 : 0.0) : NAN;
  // the bit advancing: the hole deepened by kAdvanceStep within advance_time
  if (std::isfinite(hole_)) {
    if (!std::isfinite(adv_depth_) || hole_ < adv_depth_) adv_depth_ = hole_;
    else if (hole_ >= adv_depth_ + kAdvanceStep) {
      adv_depth_ = hole_;
      adv_t_ = t;
    }
  }
  const bool advancing = t - adv_t_ <= p_[kRigPAdvanceTime];

  // rotation and flow (unknown when their channels are NaN)
  int flow = -1;
  if (std::isfinite(in[kRigInFlowIn])) flow = in[kRigInFlowIn] > p_[kRigPFlowOn];
  else if (std::isfinite(in[kRigInPumpRate])) flow = in[kRigInPumpRate] > p_[kRigPPumpOn];
  else if (std::isfinite(in[kRigInSpp])) flow = in[kRigInSpp] > p_[kRigPSppOn];

  // ---- the raw state of this row ----
  int raw = kRigUnknown;
  if (in_slips) {
    raw = kRigInSlips;
  } else if (!bottom_known) {
    raw = kRigUnknown;
  } else if (on_bottom_) {
    if (rot == 1) raw = kRigRotatingOnBottom;
    else if (rot == 0 && flow == 1) raw = advancing ? kRigSliding : kRigCirculating;
    else if (rot == 0 && flow == 0) raw = kRigStationary;
  } else if (std::isfinite(speed)) {
    const double v = p_[kRigPBlockSpeed];
    const bool moving = std::fabs(speed) > v;
    if (moving) {
      if (rot == 1 && flow == 1) raw = kRigReaming;
      else if (rot == 0 || (rot == 1 && flow == 0)) raw = speed > 0 ? kRigTrippingIn : kRigTrippingOut;
    } else {
      if (rot == 1) raw = kRigRotatingOffBottom;
      else if (rot == 0 && flow == 1) raw = kRigCirculating;
      else if (rot == 0 && flow == 0) raw = kRigStationary;
    }
  }

  // ---- debounce: a change needs the same raw state on debounce_rows rows ----
  int state;
  if (raw == kRigUnknown) {
    state = kRigUnknown;  // reported at once; the debounced state is kept
    candidate_rows_ = 0;
  } else if (current_ == kRigUnknown || raw == current_) {
    current_ = raw;
    candidate_rows_ = 0;
    state = current_;
  } else {
    if (raw == candidate_) ++candidate_rows_;
    else {
      candidate_ = raw;
      candidate_rows_ = 1;
    }
    if (candidate_rows_ >= static_cast<int>(p_[kRigPDebounce])) {
      current_ = raw;
      candidate_rows_ = 0;
    }
    state = current_;
  }
  has_time_ = true;
  last_t_ = t;
  out[kRigOutState] = state;
  out[kRigOutWits] = kWits[state];
}

// A member added to RigState must be listed in serialize() (or be a setting
// in p_); then update this size (tests/cpp/test_checkpoint.cpp checks that a
// restored copy continues bit for bit).
static_assert(sizeof(RigState) == sizeof(double) * kRigParams + 1144,
              "RigState changed: list the new member in serialize(), then update this size");

}  // namespace drillcpp
