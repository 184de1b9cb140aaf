// The observer's windowed stepper (docs/OBSERVER.md "Latency: two windows"
// and "Pieces"): owns the model string's run state (its Data: the wave
// state and the normal force at the current WOB), the model's clock (anchor
// and internal step count), the two ends' outputs (the output error, the
// top torque, the bit's speed, torque and angle), and the deferred work:
// the top and bit windows, the steps recorded for the replay, a normal
// force waiting for the new WOB, and the contact still at rest (the mu_s
// law's normalisation). step() runs once per internal step: inline.
// Its settings are fixed at construction; serialize() lists its run state
// (after sync(): a checkpoint holds no deferred work).
#pragma once
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "bit.hpp"
#include "boundary.hpp"
#include "model.hpp"
#include "run_data.hpp"
#include "wave_solver.hpp"

namespace drillcpp {

class WindowedStepper {
 public:
  struct Settings {
    double junction_gain = 0, top_reflection = 0;
  };
  WindowedStepper(const std::shared_ptr<const Model>& model, const Settings& s);
  void reset();

  // The model's clock: anchor_t + k dt, anchored at the first sample and
  // re-anchored after a long gap, so k never goes negative and stays far
  // from overflow whatever the measured clock reads.
  void anchor(double t) {
    anchor_t_ = t;
    k_ = 0;
  }
  // Internal steps to bring the clock to the step nearest t.
  std::int64_t steps_to(double t) const {
    const double dt = model_->grid.dt;
    std::int64_t steps = 0;
    while (static_cast<double>(k_ + steps + 1) * dt <= t - anchor_t_ + 0.5 * dt) ++steps;
    return steps;
  }
  // A gap's open-loop steps towards t: at most open_loop_cap() (two round trips).
  std::int64_t open_loop_steps(double t) const {
    const double need = (t - anchor_t_) / model_->grid.dt + 0.5 - static_cast<double>(k_);
    return need < static_cast<double>(open_loop_cap_) ? static_cast<std::int64_t>(need) : open_loop_cap_;
  }
  std::int64_t open_loop_cap() const { return open_loop_cap_; }

  // The normal force at this sample's WOB: deferred (`defer`, with windows)
  // to sync(), else now.
  inline void set_wob(double wob, bool defer);
  // Whether a sample of `steps` steps runs on the windows.
  bool windowed(std::int64_t steps, bool defer) const { return defer && steps > 0 && steps <= window_steps_; }
  // Before a sample's steps: on the windows, load them from the string.
  inline void begin_sample(std::int64_t steps, bool windowed);
  // One internal step of the whole string or (windowed) of the two windows,
  // recording what sync() needs: the source with mu_s, mu_k and the junction
  // injection, the top boundary (the measured speed and torque; open loop:
  // the held speed, or the held torque before any speed), the bit law.
  inline void step(bool valid, bool have_speed, double omega_m, double tau0, double mu_s, double mu_k,
                   const BitParams& bit, double rop, bool on_bottom, bool windowed);
  // Replays the deferred steps on the whole string (nothing to do otherwise).
  void sync();
  // The contact still at rest at the start of this sample's steps, from the
  // whole string (computed when stale; `refresh_held` also after each sync
  // while the mu_s law can run).
  void refresh_held();
  void want_held(bool on) { want_held_ = on; }
  double held() const { return held_; }
  bool pending() const { return pending_ > 0; }

  // A state of every node's speed and top torque (after sync()).
  template <class W, class T>
  void set_state(const W& omega, const T& tau) {
    sync();
    held_fresh_ = false;
    data_.solver.set_state(omega, tau);
  }
  const Data& data() const { return data_; }
  const WaveSolver& solver() const { return data_.solver; }
  WaveSolver& solver_mut() {
    sync();
    held_fresh_ = false;
    return data_.solver;
  }
  BitEnd& bit() { return bit_; }
  const BitEnd& bit() const { return bit_; }
  double e() const { return e_; }
  double tau_top() const { return tau_top_; }
  // The model's top-drive speed (the top window's while work is deferred).
  double omega_top() const {
    const WaveSolver& top = pending_ > 0 ? top_win_ : data_.solver;
    return 0.5 * (top.alpha()[0] + top.beta_top());
  }
  // The nodes next to a window's real end (the top, the bit) that its values
  // depend on over `left` more steps: one a step, three per sub-lattice
  // coupling (its stencil), one per junction (a junction's outgoing value
  // takes the incoming one of the node beyond) and two (the step's own
  // shift, and the boundary reading one node in). In whole 8-double vectors,
  // so the source loop has no scalar tail. Once per windowed step: inline.
  static Eigen::Index window_reach(std::int64_t left, int joints) {
    const Eigen::Index k = left + 3 * (left / kSublatticeStride + 1) + 2 + joints;
    return (k + 7) / 8 * 8;
  }

  template <class A>
  void serialize(A& a) {
    if (a.reading()) pending_ = 0, nf_pending_ = held_fresh_ = false;  // the whole string comes from the checkpoint
    else sync();
    constexpr std::int64_t kBig = std::int64_t(1) << 62;  // beyond any count a run reaches
    data_.serialize(a);
    a.io(anchor_t_), a.io_in(k_, std::int64_t(0), kBig, "k_");
    a.io(bit_.omega), a.io(bit_.tau), a.io(bit_.angle), a.io(e_), a.io(tau_top_);
  }

 private:
  std::shared_ptr<const Model> model_;
  Settings s_;
  double zeta0_ = 0;
  std::int64_t open_loop_cap_ = 0;  // internal steps
  Data data_;
  double anchor_t_ = 0;
  std::int64_t k_ = 0;
  BitEnd bit_;  // the model bit's speed, torque and angle
  double e_ = 0, tau_top_ = 0;
  // Deferred updates: windows of win_len_ nodes at the top and at the bit,
  // exact for up to window_steps_ steps from a loaded state; per deferred
  // step the friction, injection and the two boundary values, replayed on
  // the whole string by sync().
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
  bool held_fresh_ = false, want_held_ = false;
};

inline void WindowedStepper::step(bool valid, bool have_speed, double omega_m, double tau0, double mu_s, double mu_k,
                                  const BitParams& bit, double rop, bool on_bottom, bool windowed) {
  ++k_;
  const double dt = model_->grid.dt;
  const double injection = valid ? s_.junction_gain * e_ : 0.0;
  WaveSolver& ws = windowed ? top_win_ : data_.solver;  // the top end
  WaveSolver& bs = windowed ? bit_win_ : data_.solver;  // the bit end
  if (windowed) {
    const auto s = static_cast<std::size_t>(pending_);
    rec_mu_s_[s] = mu_s, rec_mu_k_[s] = mu_k, rec_inj_[s] = injection;
    // Step s of the sample (s = pending_ + 1) needs the source only where
    // it can still reach the window's real end in the K - s steps left.
    const std::int64_t left = sample_steps_ - pending_ - 1;
    const auto reach = std::min<Eigen::Index>(win_len_, window_reach(left, win_joints_));
    top_win_.source_and_transport(mu_s, mu_k, injection, 0, reach);
    bit_win_.source_and_transport(mu_s, mu_k, injection, win_len_ - reach);
  } else {
    data_.solver.source_and_transport(mu_s, mu_k, injection);
    held_fresh_ = false;
  }
  // The measured downgoing invariant omega + tau(0)/zeta, blended with the
  // speed-held boundary 2 omega - beta: the error reflects with -kappa.
  // Open loop (dropout): the top drive is held at the last measured speed,
  // which keeps the model bounded (a held torque could spin it up without
  // limit). Before any valid sample there is no speed to hold: the top
  // carries the last torque (0 after a reset: a free end).
  const TopNode top = valid        ? measured_top(ws, omega_m, tau0, s_.top_reflection)
                      : have_speed ? hold_top_speed(ws, omega_m)
                                   : hold_top_torque(ws, tau0);
  e_ = valid ? omega_m - top.omega() : 0.0;
  tau_top_ = top.torque(zeta0_);
  bit_.step(bs, bit, rop, on_bottom, dt);
  if (windowed) {
    const auto s = static_cast<std::size_t>(pending_++);
    rec_a0_[s] = top.alpha;
    rec_bn_[s] = bs.beta()[bs.nodes() - 1];
  }
}

inline void WindowedStepper::set_wob(double wob, bool defer) {
  // A new WOB's normal force: on a live update it waits for prepare (the
  // windows take theirs in begin_sample); the contact at rest is the new force's.
  if (defer && window_steps_ > 0 && data_.wob_changes(wob)) {
    nf_pending_ = true;
    wob_pending_ = wob;
    held_fresh_ = false;
  } else if (data_.apply_wob(wob)) {
    held_fresh_ = false;
  }
}

inline void WindowedStepper::begin_sample(std::int64_t steps, bool windowed) {
  sample_steps_ = steps;
  if (!windowed) return;
  const Eigen::Index lo = model_->grid.nodes - win_len_;
  top_win_.load_window(data_.solver, 0);
  bit_win_.load_window(data_.solver, lo);
  if (nf_pending_) {  // the windows' friction at the new WOB, from their own nodes
    data_.nf.force_range(wob_pending_, 0, win_len_, fn_win_.data());
    top_win_.set_normal_force(fn_win_);
    data_.nf.force_range(wob_pending_, lo, win_len_, fn_win_.data());
    bit_win_.set_normal_force(fn_win_);
  }
}

}  // namespace drillcpp
