// The observer's adaptive laws (MODEL.md §9, docs/OBSERVER.md "Adaptive
// laws" and "Pieces"): owns the estimates mu_s, mu_k (off bottom) and a1, a2
// (on bottom), their gains, the groups the caller froze, the recovery hold
// after a dropout or a warm start, the bit regressor's ring over one travel
// time (delayed_phi) with its running mean, variance and excitation, and the
// bit level a warm start leaves pending (averaged over the first seconds on
// bottom). The estimates' bounds are kMuMax, kA1Max, kA2Max
// (cpp/observer_params.hpp, shared with cpp/params.def).
// step() runs once per internal step: inline.
// Its settings are fixed at construction; serialize() lists its run state.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "obs_health.hpp"
#include "obs_supervisor.hpp"
#include "observer_params.hpp"

namespace drillcpp {

enum ParamGroup { kGroupSideFriction = 0, kGroupBit = 1 };

class AdaptiveLaws {
 public:
  static constexpr std::int64_t kNever = std::int64_t(1) << 40;
  struct Settings {
    double mu_static = 0, mu_kinetic = 0, a1 = 0, a2 = 0;  // initial estimates
    double gain_mu = 0, gain_bit = 0;  // 1/(T e_per_Nm contact), 1/(T e_per_Nm)
    double contact = 1;                // int r_o F_N dx at WOB 0, N m per unit mu
    double phi_avg = 0;                // dt / excitation window
    double excitation_threshold = 0, rop_on = 0;
    double dt = 0, travel_time = 0, omega_c = 0;  // the internal step; sum L/c; the string's stick threshold
    std::int64_t recovery_steps = 0;   // the hold after a dropout or warm start, internal steps
    std::size_t ring = 1;              // the regressor's delay, internal steps (one travel time)
  };
  // What one internal step's laws read.
  struct Step {
    bool valid;
    Phase phase;
    double e, bit_omega, wc_bit, rop;  // output error, model bit speed and threshold, block velocity
    bool on_bottom;
    double held;                       // contact still at rest (the mu_s law's normalisation)
  };
  AdaptiveLaws() = default;
  explicit AdaptiveLaws(const Settings& s) : s_(s), delayed_phi_(s.ring, NAN) {}
  void reset();

  double mu_s() const { return mu_s_; }
  double mu_k() const { return mu_k_; }
  double a1() const { return a1_; }
  double a2() const { return a2_; }
  bool a1_excited() const { return a1_excited_; }
  bool frozen(int group) const { return frozen_[group]; }
  void freeze(int group, bool frozen) { frozen_[group] = frozen; }
  bool recovering() const { return recovering_steps_ > 0; }
  bool mu_excited() const { return mu_excited_; }
  bool mu_s_excited() const { return mu_s_excited_; }
  bool mu_s_seen() const { return mu_s_seen_; }
  // mu_excited reports the sample being updated.
  void begin_sample() { mu_excited_ = mu_s_excited_ = false; }
  void end_sample(bool on_bottom) {
    if (!on_bottom) a1_excited_ = false;
  }
  // The next drilling interval starts its own regressor statistics.
  void clear_regressor();
  // A warm start: the hold, the regressor restarts; at a join on bottom the
  // bit level waits for averaged measurements (settle_level).
  void restart(bool level_pending);
  // The bit law's level a2 + a1 v/omega carries tau_bit (a1 kept; if a2
  // would go negative, a2 = 0 and a1 carries it), unless the bit group is frozen.
  void set_bit_level(double tau_bit, double omega, double rop, double wc_bit);
  // a1 from the operating-point fit (cpp/obs_split.hpp): a1 = the fit's, the
  // level a2 + a1 phi_mean kept where the regressor has a mean (else a2 = the
  // fit's); from then on only the level adapts (through a2). Not while the bit
  // group is frozen. reset() releases it.
  void pin_a1(double a1, double a2_fit);
  // The estimates and their flags of `old` (laws of another string length,
  // after a connection): mu_s, mu_k, a1, a2, frozen, pinned, the mu
  // excitation flags and a pending level; the delayed regressor (one value
  // per internal step over the new string's travel time) and its statistics
  // start afresh, and (`recover`: the old laws had run) adaptation waits
  // recovery_steps as after a dropout.
  void adopt(const AdaptiveLaws& old, bool recover);
  bool a1_pinned() const { return a1_pinned_; }
  // After a join on bottom: integrates the measured top torque and speed;
  // true once kLevelTime is averaged (their means in tau_mean, w_mean): the
  // caller then sets the level (set_bit_level) from them.
  bool settle_level(double tau0, double omega_f, bool on_bottom, bool rotating, double dtm, double& tau_mean,
                    double& w_mean);
  inline void step(const Step& x);

  template <class A>
  void serialize(A& a) {
    constexpr std::int64_t kBig = std::int64_t(1) << 62;  // beyond any count a run reaches
    a.io(mu_s_), a.io(mu_k_), a.io(a1_), a.io(a2_), a.io(frozen_);
    a.io(a1_excited_), a.io(mu_excited_), a.io(mu_s_excited_), a.io(mu_s_seen_);
    a.io_in(unstuck_steps_, std::int64_t(0), kBig, "unstuck_steps_");
    a.io_in(recovering_steps_, std::int64_t(0), s_.recovery_steps, "recovering_steps_");
    a.io(delayed_phi_), a.io_in(ring_pos_, std::size_t(0), delayed_phi_.size() - 1, "ring_pos_");
    a.io(phi_mean_), a.io(phi_var_), a.io_in(phi_count_, std::int64_t(0), kBig, "phi_count_");
    a.io(level_pending_), a.io(level_t_), a.io(level_tau_), a.io(level_w_);
    a.io(a1_pinned_);
  }

 private:
  Settings s_;
  double mu_s_ = 0, mu_k_ = 0, a1_ = 0, a2_ = 0;
  bool frozen_[2] = {false, false};
  bool a1_excited_ = false;
  bool mu_excited_ = false, mu_s_excited_ = false, mu_s_seen_ = false;  // mu adapted in this sample; mu_s in it / ever
  std::int64_t unstuck_steps_ = kNever;  // internal steps since the estimated BHA last stuck
  std::int64_t recovering_steps_ = 0;    // after a dropout: steps before adaptation resumes
  std::vector<double> delayed_phi_;      // bit regressor over the last travel time (ring, one per step)
  std::size_t ring_pos_ = 0;             // next slot of the ring, in [0, size)
  double phi_mean_ = 0, phi_var_ = 0;    // its running mean and variance
  std::int64_t phi_count_ = 0;
  bool a1_pinned_ = false;                            // a1 from the operating-point fit: only the level adapts
  bool level_pending_ = false;                        // the bit level waits for averaged measurements
  double level_t_ = 0, level_tau_ = 0, level_w_ = 0;  // their time, integral of tau0, of omega
};

constexpr double kHeldFloor = 0.4;  // floor of the at-rest share in the mu_s gain

inline void AdaptiveLaws::step(const Step& x) {
  const double dt = s_.dt, e = x.e;
  // After a dropout the state first reconverges (the error leaves within a
  // few round trips) before the parameters adapt again.
  if (!x.valid) recovering_steps_ = s_.recovery_steps;
  else if (recovering_steps_ > 0) --recovering_steps_;
  const bool adapt = x.valid && recovering_steps_ == 0;
  // Adaptive laws (MODEL.md §9): an over-estimate makes the model slower,
  // e > 0, so every estimate moves by -gain * e.
  if (adapt && x.phase == Phase::OffBottomTuning && !frozen_[kGroupSideFriction] && s_.contact > kMinContact) {
    mu_excited_ = true;
    // mu_s while the estimated BHA sticks and for two round trips after it
    // breaks free (the static limit shows at the top only through the
    // break-free wave), mu_k otherwise.
    if (std::abs(x.bit_omega) <= s_.omega_c) unstuck_steps_ = 0;
    else ++unstuck_steps_;
    // The gain is normalised by the contact still at rest (the part whose
    // friction mu_s sets), floored at 40% of the whole so it grows at most 2.5x.
    if (unstuck_steps_ * dt < 4.0 * s_.travel_time) {
      const double held = std::max(x.held, kHeldFloor * s_.contact);
      mu_s_ -= s_.gain_mu * s_.contact / held * dt * e;
      mu_s_excited_ = mu_s_seen_ = true;
    }
    else mu_k_ -= s_.gain_mu * dt * e;
    mu_k_ = std::clamp(mu_k_, 0.0, kMuMax);
    mu_s_ = std::clamp(std::max(mu_s_, mu_k_), 0.0, kMuMax);
  }
  // Bit-rock laws on tau_b = a2 + a1 phi, phi = v / omega_b, written as a
  // level a2 + a1 phi_mean and a slope a1 on the centred regressor
  // (phi - phi_mean) / phi_std, so that both directions converge at the same
  // rate (a gradient on (a2, a1) directly is ill-conditioned: a1 phi is a
  // small, slowly varying part of the torque). An over-estimate makes the
  // model slower (e > 0), so the level moves with -e. A mismatch at the bit
  // reaches the top one travel time later (the grid carries it one cell per
  // step), so the error now is paired with the model's bit of that long ago,
  // and only if the bit was cutting then (a stuck bit's torque is set by the
  // string, not by the law).
  const double rop = x.rop;
  const bool cutting = x.on_bottom && rop > 0 && x.bit_omega > x.wc_bit;
  const double phi = delayed_phi_[ring_pos_];  // written one travel time ago (NaN: not cutting)
  delayed_phi_[ring_pos_] = cutting ? rop / x.bit_omega : NAN;
  if (++ring_pos_ == delayed_phi_.size()) ring_pos_ = 0;
  if (!std::isnan(phi)) {
    if (phi_count_++ == 0) phi_mean_ = phi;
    phi_mean_ += s_.phi_avg * (phi - phi_mean_);
    phi_var_ += s_.phi_avg * ((phi - phi_mean_) * (phi - phi_mean_) - phi_var_);
    // Excitation: phi varies enough over the window to separate a1 from a2.
    a1_excited_ = phi_count_ * s_.phi_avg > 1.0 && std::sqrt(phi_var_) > s_.excitation_threshold * phi_mean_;
  }
  if (adapt && x.phase == Phase::OnBottomTuning && !frozen_[kGroupBit] && rop > s_.rop_on && !std::isnan(phi)) {
    const double dlevel = -s_.gain_bit * dt * e;
    const double a1_new =
        (a1_excited_ && !a1_pinned_) ? std::clamp(a1_ + dlevel * (phi - phi_mean_) / phi_var_, 0.0, kA1Max) : a1_;
    a2_ += dlevel - (a1_new - a1_) * phi_mean_;  // the level a2 + a1 phi_mean moves by dlevel
    a1_ = a1_new;
    a1_ = std::clamp(a1_, 0.0, kA1Max);
    a2_ = std::clamp(a2_, 0.0, kA2Max);
  }
}

}  // namespace drillcpp
