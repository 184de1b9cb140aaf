// Adaptive observer and self-tuning supervisor (paper §III, MODEL.md §9;
// design in docs/OBSERVER.md). The distributed model (an immutable Model and
// its run Data with the same WaveSolver as the simulator, cpp/model.hpp,
// cpp/run_data.hpp) driven by the measured top-drive speed and torque, with a
// top boundary that lets the error waves leave (cpp/boundary.hpp), adaptive
// laws for mu_s, mu_k (off bottom) and a1, a2 (on bottom), and a supervisor
// that decides the estimation phase from the measured channels.
// Observer is the thin composition update() orchestrates; each piece owns
// its state and serializes it (docs/OBSERVER.md "Pieces"):
//   cpp/obs_input.hpp       input conditioning: filters, spikes, plausibility
//   cpp/obs_health.hpp      health: flags, model checks, events
//   cpp/obs_supervisor.hpp  the phase supervisor: phase, on bottom, phase log
//   cpp/obs_laws.hpp        the adaptive laws: estimates, gains, regressor ring, excitation
//   cpp/obs_stepper.hpp     the windowed stepper: the string, windows, deferred replay, sync
//   cpp/obs_split.hpp       the a1/a2 split from operating points (observer.split = fit)
//   cpp/obs_friction.hpp    mu_k's interval from steady windows off bottom
// The Observer itself owns only the sample clock (started, the last time)
// and when the state is to be (re)initialised.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "case_spec.hpp"
#include "model.hpp"
#include "obs_friction.hpp"
#include "obs_health.hpp"
#include "obs_input.hpp"
#include "obs_laws.hpp"
#include "obs_split.hpp"
#include "obs_stepper.hpp"
#include "obs_supervisor.hpp"
#include "observer_params.hpp"
#include "run_data.hpp"
#include "wave_solver.hpp"

namespace drillcpp {

enum EstColumn { kEstTime = 0, kEstOmegaTD, kEstOmegaBit, kEstTauBit, kEstBitAngle, kEstMuS, kEstMuK, kEstA1, kEstA2,
                 kEstPhase, kEstError, kEstValid, kEstA1Excited, kEstOnBottom, kEstTauTop, kEstHealth, kEstFlags,
                 kEstMuExcited, kEstA1Lo, kEstA1Hi, kEstA2Lo, kEstA2Hi, kEstSplit, kEstMuKLo, kEstMuKHi, kEstColumns };

class Observer {
 public:
  Observer(const CaseSpec& spec, const ObserverParams& p);
  void reset();
  // Carries the run state of `old`, an observer of the same case and
  // settings on another string length (after a connection:
  // drillcpp_obs_set_bit_depth), into this one: the input filters, health,
  // the phase, the estimates (AdaptiveLaws::adopt), the operating points and
  // their formations, the mu_k windows, the held fit and the clock. The
  // string itself starts afresh: the next sample warm-starts it. Allocates
  // (a buffer per piece): not for the step loop.
  void adopt(const Observer& old);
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
  void prepare() { stepper_.sync(); }
  bool deferred_pending() const { return stepper_.pending(); }
  // Refuses a time that is not finite, goes backwards from `prev` or jumps
  // beyond max_gap_s after it; `row` names the row in the message.
  void check_time(double t, bool has_prev, double prev, std::size_t row) const;
  bool started() const { return started_; }
  double last_time() const { return t_last_; }
  void freeze(int group, bool frozen) { laws_.freeze(group, frozen); }
  // The whole string's state (after prepare() when an update was deferred).
  const WaveSolver& solver() const { return stepper_.solver(); }
  // Sets every node's speed and torque (nodes() values each, or scalars).
  template <class W, class T>
  void set_state(const W& omega, const T& tau) {
    stepper_.set_state(omega, tau);
  }
  const Model& model() const { return *model_; }
  const Data& data() const { return stepper_.data(); }
  std::int64_t phase_changes() const { return supervisor_.changes(); }
  const PhaseChange& phase_change(std::int64_t i) const { return supervisor_.change(i); }
  std::int64_t event_count() const { return health_.event_count(); }
  const Event& event(std::int64_t i) const { return health_.event(i); }
  static constexpr int kLogSize = Supervisor::kLogSize;  // most recent phase changes and events kept
  static_assert(Supervisor::kLogSize == HealthMonitor::kLogSize, "one log size for phases and events");
  // Checkpoints (cpp/checkpoint.hpp): the fingerprint of the case and
  // settings this observer was built from, and its whole run state.
  std::uint64_t fingerprint() const { return fingerprint_; }
  template <class A>
  void serialize(A& a);

  // The pieces, for the checkpoint tests (tests/cpp/test_checkpoint.cpp).
  struct Pieces {
    InputConditioner& input;
    HealthMonitor& health;
    Supervisor& supervisor;
    AdaptiveLaws& laws;
    WindowedStepper& stepper;
    SplitFromFit& split;
    FrictionWindows& friction;
  };
  Pieces pieces() { return {input_, health_, supervisor_, laws_, stepper_, split_, friction_}; }
  const SplitFromFit& split() const { return split_; }

 private:
  // One internal step of the whole string, or (windowed) of the two windows,
  // then the adaptive laws.
  void internal_step(bool valid, double omega_m, double tau0, double wc_bit, double rop, bool on_bottom,
                     bool windowed = false);
  // Quasi-steady state from a measured speed and top torque (docs/OBSERVER.md
  // "Warm start"); allocates nothing.
  // What the warm start does with the bit law's level: at a join, set it from
  // the mean of the first seconds on bottom; after a gap, keep it (it was
  // tracking before); after a lock-up, set it now from the averages given.
  enum class Level { AfterJoin, Keep, Now };
  void warm_start(double omega, double tau0, double rop, bool on_bottom, Level level);
  double string_load(double omega);  // side friction and drag below each node, into scratch_
  void phase_changed() { stepper_.want_held(supervisor_.phase() == Phase::OffBottomTuning); }
  ObserverParams p_;
  std::shared_ptr<const Model> model_;
  std::uint64_t fingerprint_ = 0;
  InputConditioner input_;
  HealthMonitor health_;
  Supervisor supervisor_;
  AdaptiveLaws laws_;
  WindowedStepper stepper_;
  SplitFromFit split_;
  FrictionWindows friction_;
  OperatingFit held_;  // the last fit that held (status Ok): the a1, a2 given out while a1 is pinned
  Eigen::ArrayXd scratch_;  // per node, for the warm start
  bool started_ = false, need_init_ = true, rejoin_ = false;
  double t_last_ = 0;
};

// Every piece lists its own run state (a member left out would make a
// restored run differ: tests/cpp/test_checkpoint.cpp restores each piece
// alone and runs through dropouts, spikes, a lock-up, on-bottom tuning and
// deferred windows to catch that).
template <class A>
void Observer::serialize(A& a) {
  stepper_.serialize(a);  // first: syncs the deferred work when writing
  input_.serialize(a);
  health_.serialize(a);
  supervisor_.serialize(a);
  laws_.serialize(a);
  split_.serialize(a);
  friction_.serialize(a);
  a.io(held_.a1), a.io(held_.a1_lo), a.io(held_.a1_hi), a.io(held_.a2), a.io(held_.a2_lo), a.io(held_.a2_hi);
  a.io(started_), a.io(t_last_), a.io(need_init_), a.io(rejoin_);
  if (a.reading()) phase_changed();
}

}  // namespace drillcpp
