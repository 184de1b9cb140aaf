#include "obs_health.hpp"

#include <algorithm>
#include <cmath>

#include "observer_params.hpp"

namespace drillcpp {

namespace {
// mu_k beyond this with no axial data at all: more than open-hole friction
// usually is, so the torque is probably the bit cutting (flag, not a bound).
constexpr double kMuImplausible = 0.4;
constexpr double kErrorShare = 0.1;        // persistent |e| beyond this share of the speed: degraded
constexpr double kErrorTime = 2.0;         // s, averaging time of the output error
// Model mismatch: the output error, low-passed at kResidualLowpass, keeps an
// RMS over kResidualTime beyond kResidualShare of the speed. Noise alone
// stays near 2 % (1-5 % noise on the paper case); a 5 % shear-modulus
// mismatch, another bit threshold or a lost excitation reach 5-10 %.
constexpr double kResidualLowpass = 0.5, kResidualTime = 10.0, kResidualShare = 0.04;
// Side friction counts as tuned after this many of its time constants of
// adaptation; on bottom before that (and not frozen as known) the bit-law
// estimates absorb its error: degraded.
constexpr double kMuTunedTime = 3.0;
}  // namespace

const char* flag_description(int code) {
  switch (code) {
    case kFlagSpeedScale: return "speed implausibly high for the case: given in RPM instead of rad/s?";
    case kFlagTorqueScale: return "torque tiny against the string's side friction: given in kN m instead of N m?";
    case kFlagTorqueSign: return "torque opposes the rotation: sign flipped?";
    case kFlagRopScale: return "block velocity implausibly high: given in m/h instead of m/s?";
    case kFlagDeadSpeed: return "speed channel frozen while the torque varies: dead sensor?";
    case kFlagNoOnBottom:
      return "side friction estimate beyond what is plausible and no ROP or on-bottom data: is the bit cutting?";
    case kFlagAtBound: return "an estimate sits at its physical bound";
    case kFlagLockup: return "model lock-up (bit stuck under steady measured rotation): re-initialised";
    case kFlagOutputError: return "persistent output error beyond 10% of the measured speed";
    case kFlagWarmStart: return "state initialised quasi-steady from the measurements";
    case kFlagGap: return "gap in time or dropout: open loop";
    case kFlagResidual:
      return "persistent output-error oscillation: the model does not match the string (shear modulus, length, "
             "bit law?)";
    case kFlagWobScale:
      return "WOB negative or beyond the string's weight in mud: hook load instead of WOB, or a unit slip?";
    case kFlagMuSUnseen:
      return "static friction not seen yet (the string has not stuck since the start): mu_static is the initial "
             "guess";
    case kFlagSpike: return "a speed or torque sample far beyond any physical change: replaced by the held value";
    case kFlagMuUntuned:
      return "on bottom with side friction never tuned (nor frozen as known): the bit-law estimates absorb its error";
    default: return "unknown event code";
  }
}

void HealthMonitor::reset() {
  flags_ = 0;
  event_count_ = 0;
  stuck_s_ = e_avg_ = err_s_ = e_lp_ = e_ms_ = resid_s_ = mu_tuned_s_ = 0;
}

void HealthMonitor::restart() { stuck_s_ = e_avg_ = err_s_ = e_lp_ = e_ms_ = resid_s_ = 0; }

unsigned HealthMonitor::check(const Sample& x) {
  unsigned f = 0;
  const double dtm = x.dtm, w = x.w;
  if (!x.axial_info && x.rotating && x.mu_k > kMuImplausible) f |= kFlagNoOnBottom;
  if (x.mu_s >= kMuMax || x.mu_k >= kMuMax ||
      (x.on_bottom && (x.a1 <= 0 || x.a1 >= kA1Max || x.a2 <= 0 || x.a2 >= kA2Max)))
    f |= kFlagAtBound;
  // Output error (a first-order average).
  const double ae = std::exp(-dtm / kErrorTime);
  e_avg_ = ae * e_avg_ + (1 - ae) * x.e;
  const double scale = std::max(std::abs(w), s_.omega_on);
  err_s_ = (x.rotating && std::abs(e_avg_) > kErrorShare * scale) ? err_s_ + dtm : 0.0;
  if (err_s_ > kErrorTime) f |= kFlagOutputError;
  const double al = std::exp(-dtm / kResidualLowpass), am = std::exp(-dtm / kResidualTime);
  e_lp_ = al * e_lp_ + (1 - al) * x.e;
  e_ms_ = am * e_ms_ + (1 - am) * e_lp_ * e_lp_;
  resid_s_ = (x.rotating && e_ms_ > kResidualShare * kResidualShare * scale * scale) ? resid_s_ + dtm : 0.0;
  if (resid_s_ > kResidualTime) f |= kFlagResidual;
  // Lock-up: the model bit stopped for the lock-up time while the measured
  // surface rotates steadily. (A large output error alone is not one: it is
  // what drives the adaptation while parameters are far off.)
  const bool steady = x.rotating && x.w_dev < 0.1 * std::abs(x.w_avg);
  // "Stopped": on bottom, not cutting (at or below the bit's threshold, where
  // its law cannot adapt); off bottom, the BHA held by static friction.
  const bool stopped = x.on_bottom ? std::abs(x.bit_omega) <= x.wc_bit
                                   : std::abs(x.bit_omega) <= std::max(x.omega_c, 0.05 * std::abs(w));
  stuck_s_ = (steady && stopped && !x.recovering) ? stuck_s_ + dtm : 0.0;
  if (stuck_s_ > s_.lockup_time_s) f |= kFlagLockup;
  // Side friction on bottom: untuned (the bit law absorbs its error) unless
  // frozen as known; mu_s is seen only while the string sticks
  // (informational: the running estimates do not use it until it stops).
  if (x.mu_excited) mu_tuned_s_ += dtm;
  const bool tuned = mu_tuned_s_ >= kMuTunedTime * s_.adapt_time_mu_s;
  if (x.on_bottom_phase && !x.mu_frozen && !tuned) f |= kFlagMuUntuned;
  if (!x.mu_s_seen && !x.mu_frozen && (x.on_bottom_phase || tuned)) f |= kFlagMuSUnseen;
  return f;
}

}  // namespace drillcpp
