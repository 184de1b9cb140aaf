#include "obs_laws.hpp"

namespace drillcpp {

namespace {
constexpr double kLevelTime = 8.0;  // s of measurements averaged for the bit level after a join
}  // namespace

void AdaptiveLaws::reset() {
  mu_s_ = s_.mu_static;
  mu_k_ = std::min(s_.mu_kinetic, s_.mu_static);
  a1_ = s_.a1;
  a2_ = s_.a2;
  unstuck_steps_ = kNever;
  recovering_steps_ = 0;
  clear_regressor();
  mu_excited_ = mu_s_excited_ = mu_s_seen_ = false;
  level_pending_ = false;
  level_t_ = level_tau_ = level_w_ = 0;
  a1_pinned_ = false;
}

void AdaptiveLaws::clear_regressor() {
  std::fill(delayed_phi_.begin(), delayed_phi_.end(), NAN);
  ring_pos_ = 0;
  phi_mean_ = phi_var_ = 0;
  phi_count_ = 0;
  a1_excited_ = false;
}

void AdaptiveLaws::restart(bool level_pending) {
  level_pending_ = level_pending;
  level_t_ = level_tau_ = level_w_ = 0;
  unstuck_steps_ = kNever;
  recovering_steps_ = s_.recovery_steps;  // the state converges before anything adapts
  clear_regressor();
}

void AdaptiveLaws::set_bit_level(double tau_bit, double omega, double rop, double wc_bit) {
  if (!(rop > 0 && tau_bit > 0) || frozen_[kGroupBit]) return;
  const double phi = rop / std::max(std::abs(omega), wc_bit);
  a2_ = std::clamp(tau_bit - a1_ * phi, 0.0, kA2Max);
  if (a2_ == 0 && !a1_pinned_) a1_ = std::clamp(tau_bit / phi, 0.0, kA1Max);
}

void AdaptiveLaws::adopt(const AdaptiveLaws& old, bool recover) {
  mu_s_ = old.mu_s_, mu_k_ = old.mu_k_, a1_ = old.a1_, a2_ = old.a2_;
  frozen_[0] = old.frozen_[0], frozen_[1] = old.frozen_[1];
  mu_excited_ = old.mu_excited_, mu_s_excited_ = old.mu_s_excited_, mu_s_seen_ = old.mu_s_seen_;
  unstuck_steps_ = old.unstuck_steps_;
  recovering_steps_ = recover ? s_.recovery_steps : 0;
  clear_regressor();  // its ring is as long as the new string's travel time
  a1_pinned_ = old.a1_pinned_;
  level_pending_ = old.level_pending_, level_t_ = old.level_t_, level_tau_ = old.level_tau_, level_w_ = old.level_w_;
}

void AdaptiveLaws::pin_a1(double a1, double a2_fit) {
  if (frozen_[kGroupBit] || !std::isfinite(a1) || !std::isfinite(a2_fit)) return;
  const double a1_new = std::clamp(a1, 0.0, kA1Max);
  a2_ = std::clamp(phi_count_ > 0 ? a2_ + (a1_ - a1_new) * phi_mean_ : a2_fit, 0.0, kA2Max);
  a1_ = a1_new;
  a1_pinned_ = true;
}

bool AdaptiveLaws::settle_level(double tau0, double omega_f, bool on_bottom, bool rotating, double dtm,
                                double& tau_mean, double& w_mean) {
  if (!level_pending_) return false;
  if (!on_bottom || !rotating) {
    level_pending_ = false;
    return false;
  }
  level_t_ += dtm;
  level_tau_ += tau0 * dtm;
  level_w_ += omega_f * dtm;
  if (level_t_ < kLevelTime) return false;
  tau_mean = level_tau_ / level_t_;
  w_mean = level_w_ / level_t_;
  level_pending_ = false;
  return true;
}

// A member added to AdaptiveLaws must be listed in serialize() (or, if it is
// a setting, in Settings); then update this size (tests/cpp/test_checkpoint.cpp
// checks that a restored copy continues bit for bit).
static_assert(sizeof(AdaptiveLaws) == sizeof(AdaptiveLaws::Settings) + 144,
              "AdaptiveLaws changed: list the new member in serialize(), then update this size");

}  // namespace drillcpp
