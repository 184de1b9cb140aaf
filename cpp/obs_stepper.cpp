#include "obs_stepper.hpp"

#include <cmath>

namespace drillcpp {

WindowedStepper::WindowedStepper(const std::shared_ptr<const Model>& model, const Settings& s)
    : model_(model), s_(s), data_(model_) {
  const Model& m = *model_;
  zeta0_ = m.sections.front().zeta;
  // Two round trips: the open-loop model settles to the held speed.
  open_loop_cap_ = static_cast<std::int64_t>(std::ceil(4.0 * m.grid.travel_time / m.grid.dt));
  // The windows (docs/OBSERVER.md "Latency: two windows"): as many nodes as
  // the end node's values depend on over one sample's steps plus one (a
  // late clock), window_reach(K); J, the junctions inside the window, is
  // part of it, so the length is found by growing it until it holds.
  const std::int64_t steps = m.grid.steps_per_sample + 1;
  const int n = m.grid.nodes;
  auto joints_within = [&](Eigen::Index len) {
    int top = 0, bit = 0;
    for (const WaveCoefficients::Joint& j : m.wave.joints) {
      top += j.below < len;
      bit += j.above >= n - len;
    }
    return std::max(top, bit);
  };
  Eigen::Index len = window_reach(steps, 0), prev = -1;
  while (len != prev && 2 * len < n) prev = len, len = window_reach(steps, joints_within(prev));
  if (len == prev && 2 * len < n) {  // else a grid too short for two windows: no deferral
    win_len_ = len;
    win_joints_ = joints_within(len);
    window_steps_ = steps;
    top_win_ = data_.solver.window(0, len);
    bit_win_ = data_.solver.window(n - len, len);
    for (auto* v : {&rec_mu_s_, &rec_mu_k_, &rec_inj_, &rec_a0_, &rec_bn_}) v->assign(static_cast<std::size_t>(steps), 0.0);
    fn_win_.setZero(len);
  }
}

void WindowedStepper::reset() {
  data_.reset();
  pending_ = 0;
  nf_pending_ = held_fresh_ = false;
  anchor_t_ = 0;
  k_ = 0;
  bit_ = BitEnd{};
  e_ = tau_top_ = 0;
}

void WindowedStepper::refresh_held() {
  if (held_fresh_) return;
  sync();
  held_ = data_.solver.contact_at_rest(model_->omega_c);
  held_fresh_ = true;
}

// Replays the deferred steps on the whole string: the same source step with
// the friction and injection each used, then the boundary values the
// windows computed (a window's top or bit node is exact, so these are the
// values the whole string would have had).
void WindowedStepper::sync() {
  if (nf_pending_) {  // first the normal force the deferred steps were taken at
    data_.apply_wob(wob_pending_);
    nf_pending_ = held_fresh_ = false;
  }
  if (pending_ == 0) return;
  WaveSolver& ws = data_.solver;
  for (std::int64_t i = 0; i < pending_; ++i) {
    const auto s = static_cast<std::size_t>(i);
    ws.source_and_transport(rec_mu_s_[s], rec_mu_k_[s], rec_inj_[s]);
    ws.set_alpha_top(rec_a0_[s]);
    ws.set_beta_bit(rec_bn_[s]);
  }
  pending_ = 0;
  held_fresh_ = false;
  // Where the static-friction law runs, the next sample's normalisation now,
  // off its critical path.
  if (want_held_) refresh_held();
}

// A member added to WindowedStepper must be listed in serialize() (or be a
// setting, or deferred work that sync() empties); then update this size
// (tests/cpp/test_checkpoint.cpp checks that a restored copy continues bit for bit).
static_assert(sizeof(WindowedStepper) == sizeof(WindowedStepper::Settings) + sizeof(Data) + 2 * sizeof(WaveSolver) + 296,
              "WindowedStepper changed: list the new member in serialize(), then update this size");

}  // namespace drillcpp
