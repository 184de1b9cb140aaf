// The observer's phase supervisor (paper §III.B, docs/OBSERVER.md
// "Supervisor" and "Pieces"): owns the estimation phase and its log, whether
// the bit is on bottom (from the on-bottom flag, else the bit and hole
// depths, else its own tracking of the block velocity from the case's start
// depths) and since when, and whether any axial channel was ever given.
// Its settings are fixed at construction; serialize() lists its run state.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>

#include "axial.hpp"
#include "obs_input.hpp"

namespace drillcpp {

enum class Phase {
  Idle = 0,           // not rotating: nothing adapts
  OffBottomTuning,    // rotating off bottom, no axial motion: tune mu_s, mu_k
  AxialMotion,        // block moving, bit off bottom: side friction frozen
  OnBottomSettling,   // just tagged or not drilling ahead: all frozen
  OnBottomTuning,     // quasi-steady drilling: tune a1, a2
};

struct PhaseChange {
  double time;
  Phase phase;
};

// A phase read back must be one of the enum's values.
template <class A>
void io_phase(A& a, Phase& p) {
  int v = static_cast<int>(p);
  a.io_in(v, static_cast<int>(Phase::Idle), static_cast<int>(Phase::OnBottomTuning), "phase");
  p = static_cast<Phase>(v);
}

class Supervisor {
 public:
  static constexpr int kLogSize = 256;  // most recent phase changes kept
  struct Settings {
    double settle_s = 0;                  // on bottom this long before tuning a1, a2
    double bit_depth = 0, hole_depth = 0;  // at the start (MD, m; hole NaN: never reached)
  };
  Supervisor() = default;
  explicit Supervisor(const Settings& s) : s_(s) {}
  void reset();
  // One sample's axial channels (m: the measurement row, rop its block
  // velocity or 0): whether the bit is on bottom.
  inline bool observe(const double* m, double rop, double dtm, double t);
  // True when the bit just left bottom (the regressor's statistics restart).
  bool left_bottom(bool on_bottom) {
    const bool left = was_on_bottom_ && !on_bottom;
    was_on_bottom_ = on_bottom;
    return left;
  }
  // The phase of a valid sample, logged when it changes.
  inline void decide(bool rotating, bool moving, bool on_bottom, double t);
  Phase phase() const { return phase_; }
  bool on_bottom_phase() const { return phase_ == Phase::OnBottomSettling || phase_ == Phase::OnBottomTuning; }
  bool axial_info() const { return axial_info_; }
  // The string moved to put its bit at `bit_depth` (drillcpp_obs_set_bit_depth):
  // the own tracking follows, the hole no shallower than the bit.
  void move_bit(double bit_depth) {
    axial_.bit_depth = bit_depth;
    axial_.hole_depth = std::max(axial_.hole_depth, bit_depth);
    axial_.on_bottom = axial_.bit_depth >= axial_.hole_depth;
  }
  std::int64_t changes() const { return log_count_; }
  const PhaseChange& change(std::int64_t i) const { return log_[static_cast<std::size_t>(i % kLogSize)]; }

  template <class A>
  void serialize(A& a) {
    constexpr std::int64_t kBig = std::int64_t(1) << 62;  // beyond any count a run reaches
    io_phase(a, phase_), a.io(on_bottom_since_);
    a.io(axial_.bit_depth), a.io(axial_.hole_depth), a.io(axial_.on_bottom), a.io(axial_info_), a.io(was_on_bottom_);
    for (PhaseChange& c : log_) a.io(c.time), io_phase(a, c.phase);
    a.io_in(log_count_, std::int64_t(0), kBig, "log_count_");
  }

 private:
  Settings s_;
  Phase phase_ = Phase::Idle;
  double on_bottom_since_ = 0;
  Axial axial_;  // the observer's own tracking from the block velocity
  bool axial_info_ = false, was_on_bottom_ = false;
  std::array<PhaseChange, kLogSize> log_{};
  std::int64_t log_count_ = 0;
};

inline bool Supervisor::observe(const double* m, double rop, double dtm, double t) {
  if (std::isfinite(m[kMeasRop]) || std::isfinite(m[kMeasOnBottom]) || std::isfinite(m[kMeasBitDepth])) axial_info_ = true;
  // Axial state: explicit flag, else measured depths, else our own tracking.
  axial_.advance(rop, dtm);
  bool on_bottom = axial_.on_bottom;
  if (std::isfinite(m[kMeasOnBottom])) on_bottom = m[kMeasOnBottom] > 0.5;
  else if (std::isfinite(m[kMeasBitDepth]) && std::isfinite(m[kMeasHoleDepth]))
    on_bottom = m[kMeasBitDepth] >= m[kMeasHoleDepth] - 1e-3;
  if (on_bottom && !on_bottom_phase()) on_bottom_since_ = t;
  return on_bottom;
}

inline void Supervisor::decide(bool rotating, bool moving, bool on_bottom, double t) {
  const Phase p = !rotating ? Phase::Idle
                  : on_bottom ? (t - on_bottom_since_ >= s_.settle_s && moving ? Phase::OnBottomTuning
                                                                               : Phase::OnBottomSettling)
                  : moving ? Phase::AxialMotion
                           : Phase::OffBottomTuning;
  if (p == phase_ && log_count_ > 0) return;
  phase_ = p;
  log_[static_cast<std::size_t>(log_count_ % kLogSize)] = {t, p};
  ++log_count_;
}

}  // namespace drillcpp
