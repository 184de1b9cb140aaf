// Adaptive observer and self-tuning supervisor (paper §III, MODEL.md §9;
// design in docs/OBSERVER.md). The distributed model (an immutable Model and
// its run Data with the same WaveSolver as the simulator, cpp/model.hpp,
// cpp/run_data.hpp) driven by the measured top-drive speed and torque, with a
// top boundary that lets the error waves leave (cpp/boundary.hpp), adaptive
// laws for mu_s, mu_k (off bottom) and a1, a2 (on bottom), and a supervisor
// that decides the estimation phase from the measured channels.
#pragma once
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "axial.hpp"
#include "bit.hpp"
#include "boundary.hpp"
#include "case_spec.hpp"
#include "model.hpp"
#include "observer_params.hpp"
#include "run_data.hpp"
#include "wave_solver.hpp"

namespace drillcpp {

enum class Phase {
  Idle = 0,           // not rotating: nothing adapts
  OffBottomTuning,    // rotating off bottom, no axial motion: tune mu_s, mu_k
  AxialMotion,        // block moving, bit off bottom: side friction frozen
  OnBottomSettling,   // just tagged or not drilling ahead: all frozen
  OnBottomTuning,     // quasi-steady drilling: tune a1, a2
};


// Measurement columns (NaN in an optional channel means "not provided"; NaN
// in speed or torque is a dropout).
enum MeasColumn { kMeasTime = 0, kMeasOmega, kMeasTorque, kMeasRop, kMeasBitDepth, kMeasHoleDepth, kMeasWob,
                  kMeasOnBottom, kMeasColumns };
enum EstColumn { kEstTime = 0, kEstOmegaTD, kEstOmegaBit, kEstTauBit, kEstBitAngle, kEstMuS, kEstMuK, kEstA1, kEstA2,
                 kEstPhase, kEstError, kEstValid, kEstA1Excited, kEstOnBottom, kEstTauTop, kEstHealth, kEstFlags,
                 kEstMuExcited, kEstColumns };
enum class Health { Ok = 0, Degraded = 1, Lost = 2 };
// Row flags and event codes (the C ABI's DRILLCPP_FLAG_*).
enum Flag : unsigned {
  kFlagSpeedScale = 1, kFlagTorqueScale = 2, kFlagTorqueSign = 4, kFlagRopScale = 8, kFlagDeadSpeed = 16,
  kFlagNoOnBottom = 32, kFlagAtBound = 64, kFlagLockup = 128, kFlagOutputError = 256, kFlagWarmStart = 512,
  kFlagGap = 1024, kFlagSpike = 2048, kFlagMuUntuned = 4096, kFlagResidual = 8192,
  kFlagMuSUnseen = 16384, kFlagWobScale = 32768
};
// Flags that make a row's estimates untrustworthy (health degraded).
constexpr unsigned kFlagsDegrading = kFlagSpeedScale | kFlagTorqueScale | kFlagTorqueSign | kFlagRopScale |
                                     kFlagDeadSpeed | kFlagNoOnBottom | kFlagAtBound | kFlagOutputError |
                                     kFlagSpike | kFlagMuUntuned | kFlagResidual | kFlagWobScale;
constexpr unsigned kFlagLast = kFlagWobScale;
const char* flag_description(int code);
enum ParamGroup { kGroupSideFriction = 0, kGroupBit = 1 };

struct PhaseChange {
  double time;
  Phase phase;
};
struct Event {
  double time;
  int code;  // one Flag
};

class Observer {
 public:
  Observer(const CaseSpec& spec, const ObserverParams& p);
  void reset();
  // One measurement sample (kMeasColumns values) in, kEstColumns out. Throws
  // InputError only for a refused time (check_time), before any state changes.
  // Work per call is bounded: a gap longer than dropout_gap_s runs at most
  // two round trips open loop, then the model's clock jumps to the sample.
  // `m` is scratch of the caller: a spike sample is overwritten by the held
  // values (no second copy of the row in the step path).
  // `defer`: step only the two windows the estimate needs (the top and the
  // bit, docs/OBSERVER.md "Latency: two windows") and leave the rest of the
  // string for prepare() or the next call. Outputs and state are the same to
  // the bit either way.
  void update(double* m, double* est, bool defer = false);
  // Brings the whole string up to the last update (the work a deferred
  // update left); nothing to do otherwise. No allocation.
  void prepare() { sync(); }
  bool deferred_pending() const { return pending_ > 0; }
  // Refuses a time that is not finite, goes backwards from `prev` or jumps
  // beyond max_gap_s after it; `row` names the row in the message.
  void check_time(double t, bool has_prev, double prev, std::size_t row) const;
  bool started() const { return started_; }
  double last_time() const { return t_last_; }
  void freeze(int group, bool frozen) { frozen_[group] = frozen; }
  // The whole string's state (after prepare() when an update was deferred).
  const WaveSolver& solver() const { return data_.solver; }
  WaveSolver& solver_mut() {
    sync();
    held_fresh_ = false;
    return data_.solver;
  }
  const Model& model() const { return *model_; }
  const Data& data() const { return data_; }
  std::int64_t phase_changes() const { return log_count_; }
  const PhaseChange& phase_change(std::int64_t i) const { return log_[static_cast<std::size_t>(i % kLogSize)]; }
  std::int64_t event_count() const { return event_count_; }
  const Event& event(std::int64_t i) const { return events_[static_cast<std::size_t>(i % kLogSize)]; }
  static constexpr int kLogSize = 256;  // most recent phase changes and events kept
  // Checkpoints (cpp/checkpoint.hpp): the fingerprint of the case and
  // settings this observer was built from, and its whole run state.
  std::uint64_t fingerprint() const;
  template <class A>
  void serialize(A& a);

 private:
  void set_phase(Phase p, double t);
  Phase decide_phase(bool rotating, bool moving, bool on_bottom, double t);
  // One internal step of the whole string, or (windowed) of the two windows
  // only, recording what sync() needs to bring the string after them.
  void internal_step(bool valid, double omega_f, double tau0, double rop, bool on_bottom, bool windowed = false);
  void sync();
  static Eigen::Index window_reach(std::int64_t left, int joints);
  // The contact still at rest at the start of this sample's steps (the mu_s
  // law's normalisation), from the whole string.
  void refresh_held();
  // Quasi-steady state from a measured speed and top torque (docs/OBSERVER.md
  // "Warm start"); allocates nothing.
  // What the warm start does with the bit law's level: at a join, set it from
  // the mean of the first kLevelTime on bottom; after a gap, keep it (it was
  // tracking before); after a lock-up, set it now from the averages given.
  enum class Level { AfterJoin, Keep, Now };
  void warm_start(double omega, double tau0, double rop, bool on_bottom, Level level);
  // A sample whose speed or torque jumps beyond any physical change in one
  // interval (or is absurd): replaced by the held values.
  bool is_spike(const double* m);
  double string_load(double omega);  // side friction and drag below each node, into scratch_
  void set_bit_level(double tau_bit, double omega, double rop);
  // After a join on bottom: the bit level from the mean of the first kLevelTime.
  void settle_bit_level(double tau0, double rop, bool on_bottom, bool rotating, double dtm);
  // Input plausibility and model health checks of one valid sample.
  unsigned check_sample(const double* m, double tau0, double rop, bool rotating, bool on_bottom, double dtm);
  void log_event(int code, double t);
  double bit_omega_c() const;  // the model bit's regularisation threshold (kRestartShare)
  void clear_regressor();
  static constexpr std::int64_t kNever = std::int64_t(1) << 40;
  CaseSpec spec_;
  ObserverParams p_;
  std::shared_ptr<const Model> model_;
  Data data_;
  double gain_mu_ = 0, gain_bit_ = 0, zeta0_ = 0, contact_ = 1;
  std::int64_t open_loop_cap_ = 0, recovery_steps_ = 0;  // internal steps
  // state. The model's clock is anchor_t_ + k_ dt: anchored at the first
  // sample and re-anchored after a long gap, so k_ never goes negative and
  // stays far from overflow whatever the measured clock reads.
  double anchor_t_ = 0;
  std::int64_t k_ = 0;
  bool started_ = false, frozen_[2] = {false, false}, lost_ = false;
  double t_last_ = 0, omega_f_ = 0, torque_f_ = 0, omega_d_ = 0, tau0_hold_ = 0, omega_hold_ = 0;
  double mu_s_ = 0, mu_k_ = 0, a1_ = 0, a2_ = 0;
  BitEnd bit_;  // the model bit's speed, torque and angle
  double e_ = 0, tau_top_ = 0;
  Axial axial_;
  Phase phase_ = Phase::Idle;
  double on_bottom_since_ = 0;
  bool a1_excited_ = false;
  std::int64_t unstuck_steps_ = kNever;  // internal steps since the estimated BHA last stuck
  std::int64_t recovering_steps_ = 0;    // after a dropout: steps before adaptation resumes
  std::vector<double> delayed_phi_;      // bit regressor over the last travel time (ring, one per step)
  std::size_t ring_pos_ = 0;             // next slot of the ring, in [0, size)
  double phi_mean_ = 0, phi_var_ = 0, phi_avg_ = 0;  // its running mean and variance
  std::int64_t phi_count_ = 0;
  std::array<PhaseChange, kLogSize> log_{};
  std::int64_t log_count_ = 0;
  std::array<Event, kLogSize> events_{};
  std::int64_t event_count_ = 0;
  Eigen::ArrayXd scratch_;  // per node, for the warm start
  // Deferred updates (docs/OBSERVER.md "Latency: two windows"): windows of
  // win_len_ nodes at the top and at the bit, exact for up to window_steps_
  // steps from a loaded state; per deferred step the friction, injection and
  // the two boundary values, replayed on the whole string by sync().
  WaveSolver top_win_, bit_win_;
  Eigen::Index win_len_ = 0;
  int win_joints_ = 0;  // the most junctions inside either window
  std::int64_t window_steps_ = 0, pending_ = 0;  // 0 window steps: no windows (a short grid)
  std::int64_t sample_steps_ = 0;                // internal steps of the sample being updated
  std::vector<double> rec_mu_s_, rec_mu_k_, rec_inj_, rec_a0_, rec_bn_;
  // A new WOB's normal force on the whole string (O(nodes)) waits for sync()
  // too; the windows get theirs from their own nodes (fn_win_).
  bool nf_pending_ = false;
  double wob_pending_ = 0;
  Eigen::ArrayXd fn_win_;
  double held_ = 0;
  bool held_fresh_ = false;
  double setpoint_max_ = 0;  // largest set point of the case's schedule, rad/s
  // health state
  bool need_init_ = true, rejoin_ = false, axial_info_ = false, was_on_bottom_ = false, mu_excited_ = false, have_speed_ = false;
  bool mu_s_excited_ = false, mu_s_seen_ = false;  // the mu_s law ran in this sample / ever
  unsigned flags_ = 0;
  double stuck_s_ = 0, e_avg_ = 0, w_avg_ = 0, w_dev_ = 0, tau_avg_ = 0, dead_s_ = 0, dead_tmin_ = 0, dead_tmax_ = 0;
  double last_raw_omega_ = NAN, torque_low_s_ = 0, torque_neg_s_ = 0, err_s_ = 0;
  double dev_tau_ = 0, dev_w_ = 0, mu_tuned_s_ = 0, e_lp_ = 0, e_ms_ = 0, resid_s_ = 0;  // typical sample-to-sample change; time mu adapted
  int spikes_ = 0;                                   // consecutive samples refused as spikes
  bool level_pending_ = false;                       // the bit level waits for averaged measurements
  double level_t_ = 0, level_tau_ = 0, level_w_ = 0;  // their time, integral of tau0, of omega
};

// A phase read back must be one of the enum's values.
template <class A>
void io_phase(A& a, Phase& p) {
  int v = static_cast<int>(p);
  a.io_in(v, static_cast<int>(Phase::Idle), static_cast<int>(Phase::OnBottomTuning), "phase");
  p = static_cast<Phase>(v);
}

// Every member after model_ that a run changes is listed here once (a
// member left out would make a restored run differ: the checkpoint test runs
// through dropouts, spikes, a lock-up and on-bottom tuning to catch that).
template <class A>
void Observer::serialize(A& a) {
  if (a.reading()) pending_ = 0, nf_pending_ = held_fresh_ = false;  // the whole string comes from the checkpoint
  else sync();
  constexpr std::int64_t kBig = std::int64_t(1) << 62;  // beyond any count a run reaches
  data_.serialize(a);
  a.io(anchor_t_), a.io_in(k_, std::int64_t(0), kBig, "k_"), a.io(started_), a.io(frozen_), a.io(lost_);
  a.io(t_last_), a.io(omega_f_), a.io(torque_f_), a.io(omega_d_), a.io(tau0_hold_), a.io(omega_hold_);
  a.io(mu_s_), a.io(mu_k_), a.io(a1_), a.io(a2_), a.io(bit_.omega), a.io(bit_.tau), a.io(bit_.angle);
  a.io(e_), a.io(tau_top_), a.io(axial_.bit_depth), a.io(axial_.hole_depth), a.io(axial_.on_bottom);
  io_phase(a, phase_), a.io(on_bottom_since_), a.io(a1_excited_);
  a.io_in(unstuck_steps_, std::int64_t(0), kBig, "unstuck_steps_");
  a.io_in(recovering_steps_, std::int64_t(0), recovery_steps_, "recovering_steps_");
  a.io(delayed_phi_), a.io_in(ring_pos_, std::size_t(0), delayed_phi_.size() - 1, "ring_pos_");
  a.io(phi_mean_), a.io(phi_var_), a.io_in(phi_count_, std::int64_t(0), kBig, "phi_count_");
  for (PhaseChange& c : log_) a.io(c.time), io_phase(a, c.phase);
  for (Event& e : events_) a.io(e.time), a.io(e.code);
  a.io_in(log_count_, std::int64_t(0), kBig, "log_count_"), a.io_in(event_count_, std::int64_t(0), kBig, "event_count_");
  a.io(need_init_), a.io(rejoin_), a.io(axial_info_), a.io(was_on_bottom_), a.io(mu_excited_), a.io(have_speed_);
  a.io(mu_s_excited_), a.io(mu_s_seen_), a.io(flags_);
  a.io(stuck_s_), a.io(e_avg_), a.io(w_avg_), a.io(w_dev_), a.io(tau_avg_), a.io(dead_s_), a.io(dead_tmin_);
  a.io(dead_tmax_), a.io(last_raw_omega_), a.io(torque_low_s_), a.io(torque_neg_s_), a.io(err_s_);
  a.io(dev_tau_), a.io(dev_w_), a.io(mu_tuned_s_), a.io(e_lp_), a.io(e_ms_), a.io(resid_s_);
  a.io_in(spikes_, 0, std::numeric_limits<int>::max(), "spikes_");
  a.io(level_pending_), a.io(level_t_), a.io(level_tau_), a.io(level_w_);
}

}  // namespace drillcpp
