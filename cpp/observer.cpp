#include "observer.hpp"

#include <algorithm>

#include "checkpoint.hpp"
#include "errors.hpp"
#include "params.hpp"

namespace drillcpp {

namespace {
// Physical bounds on every estimate (the upper bounds of the initial
// estimates in cpp/params.def).
constexpr double kMuMax = 1.0, kA1Max = 5e7, kA2Max = 1e5;
constexpr double kHeldFloor = 0.4;  // floor of the at-rest share in the mu_s gain
// Side friction is observable only with contact: int r_o F_N dx below this
// (N m per unit mu, e.g. a vertical well without a normal force) freezes mu.
constexpr double kMinContact = 100.0;
// Health checks (docs/OBSERVER.md "Health").
constexpr double kSpeedMax = 30.0;         // rad/s (286 RPM): beyond, and 3x the case's set point: RPM?
constexpr double kRopMax = 2.0;            // m/s: beyond is not a block velocity
constexpr double kRopOnBottomMax = 0.05;   // m/s (180 m/h) while cutting
constexpr double kCheckHold = 2.0;         // s a torque condition must persist before it is flagged
constexpr double kDeadSpeedTime = 10.0;    // s of an unchanged speed channel under varying torque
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
constexpr double kSteadyTime = 5.0;        // s, averaging time of the measured speed's steadiness
// The model bit's regularisation threshold is at least this share of the mean
// measured speed, so its restart torque a2 + a1 v / omega_c stays within 2x the
// level at that speed: a model bit that sticks where the real one does not
// cannot stay stuck for want of a torque the string never carries.
constexpr double kRestartShare = 0.5;
// Side friction counts as tuned after this many of its time constants of
// adaptation; on bottom before that (and not frozen as known) the bit-law
// estimates absorb its error: degraded.
constexpr double kMuTunedTime = 3.0;
// Spikes: a change from the filtered value beyond kSpikeDevs typical changes
// plus kSpikeShare of the value's scale is not physical in one interval; the
// sample is replaced by the held (filtered) values, at most kSpikeRun in a
// row (a longer run is a real step).
constexpr double kSpikeDevs = 20.0, kSpikeShare = 0.5, kDevTime = 1.0;
constexpr int kSpikeRun = 3;
constexpr double kLevelTime = 8.0;  // s of measurements averaged for the bit level after a join
constexpr double kTorqueAbsurd = 1e7, kSpeedAbsurd = 1e3;  // N m, rad/s: never real
}  // namespace

double Observer::bit_omega_c() const { return std::max(spec_.bit.omega_c, kRestartShare * std::abs(w_avg_)); }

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

void ObserverParams::validate() const {
  check_observer_params(*this);
  if (dropout_gap_s > max_gap_s)
    throw InputError("observer.dropout_gap_s (" + fmt_num(dropout_gap_s) + ") must not exceed observer.max_gap_s (" +
                     fmt_num(max_gap_s) + ")");
}

static CaseSpec observer_spec(const CaseSpec& spec, const ObserverParams& p) {
  CaseSpec s = spec;
  if (p.cells > 0) {
    s.grid.cells = p.cells;
    s.grid.cell_size = 0;
    s.grid.field = "observer";  // messages name observer.cells
  }
  return s;
}

Observer::Observer(const CaseSpec& spec, const ObserverParams& p)
    : spec_(observer_spec(spec, p)), p_(p), model_(std::make_shared<const Model>(build_model(spec_))), data_(model_) {
  p_.validate();
  zeta0_ = model_->sections.front().zeta;
  // Steady-state sensitivity of the output error to a torque mismatch dT
  // somewhere in the string: the top boundary couples the model to the
  // measured speed like a damper D = zeta0 (1 + kappa)/(1 - kappa), so
  // e = dT / D (docs/OBSERVER.md). The side-friction gain makes that law first
  // order with the given time constant.
  const double k = p_.top_reflection;
  const double e_per_Nm = (1.0 - k) / (zeta0_ * (1.0 + k));
  const double contact = contact_torque(model_->sections, model_->nf.force()).torque;
  contact_ = std::max(contact, 1.0);
  gain_mu_ = 1.0 / (p_.adapt_time_mu_s * e_per_Nm * contact_);
  gain_bit_ = 1.0 / (p_.adapt_time_bit_s * e_per_Nm);
  const double dt = model_->grid.dt;
  phi_avg_ = dt / p_.excitation_window_s;
  delayed_phi_.assign(static_cast<std::size_t>(std::max(1, model_->grid.nodes - static_cast<int>(model_->sections.size()))),
                      NAN);
  // Two round trips: the open-loop model settles to the held speed; the
  // recovery hold is three round trips.
  open_loop_cap_ = static_cast<std::int64_t>(std::ceil(4.0 * model_->grid.travel_time / dt));
  recovery_steps_ = static_cast<std::int64_t>(std::ceil(6.0 * model_->grid.travel_time / dt));
  scratch_.setZero(model_->grid.nodes);
  // The windows (docs/OBSERVER.md "Latency: two windows"): as many nodes as
  // the end node's values depend on over one sample's steps plus one (a
  // late clock), window_reach(K); J, the junctions inside the window, is
  // part of it, so the length is found by growing it until it holds.
  const std::int64_t steps = model_->grid.steps_per_sample + 1;
  const int n = model_->grid.nodes;
  auto joints_within = [&](Eigen::Index len) {
    int top = 0, bit = 0;
    for (const WaveCoefficients::Joint& j : model_->wave.joints) {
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
  setpoint_max_ = std::max(std::abs(spec_.setpoint.max_value()), std::abs(spec_.setpoint.min_value()));
  reset();
}

void Observer::reset() {
  data_.reset();
  pending_ = 0;
  nf_pending_ = held_fresh_ = false;
  anchor_t_ = 0;
  k_ = 0;
  started_ = lost_ = false;
  t_last_ = omega_f_ = torque_f_ = omega_d_ = tau0_hold_ = omega_hold_ = 0;
  mu_s_ = p_.mu_static;
  mu_k_ = std::min(p_.mu_kinetic, p_.mu_static);
  a1_ = p_.a1;
  a2_ = p_.a2;
  bit_ = BitEnd{};
  e_ = tau_top_ = 0;
  axial_ = Axial::at(spec_.initial_bit_depth(), spec_.hole_depth);
  phase_ = Phase::Idle;
  on_bottom_since_ = 0;
  a1_excited_ = false;
  unstuck_steps_ = kNever;
  recovering_steps_ = 0;
  std::fill(delayed_phi_.begin(), delayed_phi_.end(), NAN);
  clear_regressor();
  log_count_ = event_count_ = 0;
  need_init_ = true;
  rejoin_ = false;
  axial_info_ = was_on_bottom_ = mu_excited_ = mu_s_excited_ = mu_s_seen_ = have_speed_ = false;
  flags_ = 0;
  e_lp_ = e_ms_ = resid_s_ = 0;
  dev_tau_ = dev_w_ = mu_tuned_s_ = level_t_ = level_tau_ = level_w_ = 0;
  spikes_ = 0;
  level_pending_ = false;
  stuck_s_ = e_avg_ = w_avg_ = w_dev_ = tau_avg_ = dead_s_ = dead_tmin_ = dead_tmax_ = torque_low_s_ = torque_neg_s_ = err_s_ = 0;
  last_raw_omega_ = NAN;
}

void Observer::clear_regressor() {
  std::fill(delayed_phi_.begin(), delayed_phi_.end(), NAN);
  ring_pos_ = 0;
  phi_mean_ = phi_var_ = 0;
  phi_count_ = 0;
  a1_excited_ = false;
}

void Observer::log_event(int code, double t) {
  events_[static_cast<std::size_t>(event_count_ % kLogSize)] = {t, code};
  ++event_count_;
}

double Observer::string_load(double omega) {
  // Kinetic side friction and viscous drag carried at each node from below
  // (current estimates, trapezoid as contact_torque) into scratch_; returns
  // the whole string's.
  sync();
  const Eigen::ArrayXd& fn = data_.nf.force();  // at the current WOB
  const double w = std::abs(omega);
  double below = 0;
  for (auto s = model_->sections.rbegin(); s != model_->sections.rend(); ++s) {
    const double drag = spec_.viscous_damping * s->inertia_per_length() * w;  // N m per m
    for (int j = s->cells; j >= 0; --j) {
      const int k = s->first_node + j;
      scratch_[k] = below;
      if (j > 0) below += 0.5 * s->dx * (mu_k_ * s->r_o * (fn[k] + fn[k - 1]) + 2.0 * drag);
    }
  }
  return below;
}

void Observer::set_bit_level(double tau_bit, double omega, double rop) {
  // The bit law's level a2 + a1 v/omega carries tau_bit, a1 kept (if a2
  // would go negative, a2 = 0 and a1 carries it), unless the bit group is
  // frozen (pinned by the caller).
  if (!(rop > 0 && tau_bit > 0) || frozen_[kGroupBit]) return;
  const double phi = rop / std::max(std::abs(omega), bit_omega_c());
  a2_ = std::clamp(tau_bit - a1_ * phi, 0.0, kA2Max);
  if (a2_ == 0) a1_ = std::clamp(tau_bit / phi, 0.0, kA1Max);
}

void Observer::warm_start(double omega, double tau0, double rop, bool on_bottom, Level level) {
  // Every node at the measured speed; the torque at each node is the string
  // load below it plus what the bit carries: on bottom the rest of the
  // measured top torque, off bottom nothing.
  sync();
  held_fresh_ = false;
  const double sgn = omega >= 0 ? 1.0 : -1.0;
  const double below = string_load(omega);
  const double tau_bit = on_bottom ? std::max(0.0, sgn * tau0 - below) : 0.0;
  scratch_ = sgn * (scratch_ + tau_bit);
  data_.solver.alpha_mut() = omega + scratch_ / data_.solver.zeta_profile();
  data_.solver.beta_mut() = omega - scratch_ / data_.solver.zeta_profile();
  bit_.omega = omega;
  bit_.tau = sgn * tau_bit;
  // The bit law's level: after a lock-up from the averaged measurements
  // given here; at a join from the mean over the first kLevelTime on bottom
  // (one sample in stick-slip says little: the level depends on where in
  // the cycle the log starts).
  if (level == Level::Now && on_bottom) set_bit_level(tau_bit, omega, rop);
  level_pending_ = on_bottom && level == Level::AfterJoin;
  level_t_ = level_tau_ = level_w_ = 0;
  unstuck_steps_ = kNever;
  recovering_steps_ = recovery_steps_;  // the state converges before anything adapts
  clear_regressor();
  stuck_s_ = e_avg_ = err_s_ = e_lp_ = e_ms_ = resid_s_ = 0;
}

void Observer::settle_bit_level(double tau0, double rop, bool on_bottom, bool rotating, double dtm) {
  if (!level_pending_) return;
  if (!on_bottom || !rotating) {
    level_pending_ = false;
    return;
  }
  level_t_ += dtm;
  level_tau_ += tau0 * dtm;
  level_w_ += omega_f_ * dtm;
  if (level_t_ < kLevelTime) return;
  const double w = level_w_ / level_t_;
  set_bit_level(std::max(0.0, (w >= 0 ? 1.0 : -1.0) * level_tau_ / level_t_ - string_load(w)), w, rop);
  level_pending_ = false;
}

bool Observer::is_spike(const double* m) {
  const double w = m[kMeasOmega], tq = m[kMeasTorque];
  if (!std::isfinite(w) || !std::isfinite(tq)) return false;  // a dropout, not a spike
  const double sliding = std::max(mu_k_, 0.1) * contact_;
  const double dw = std::abs(w - omega_f_), dt = std::abs(tq - torque_f_);
  const bool absurd = std::abs(w) > kSpeedAbsurd || std::abs(tq) > kTorqueAbsurd;
  const bool jump = dw > kSpikeDevs * dev_w_ + kSpikeShare * std::max(std::abs(omega_f_), 2.0) ||
                    dt > kSpikeDevs * dev_tau_ + kSpikeShare * std::max(std::abs(torque_f_), sliding);
  if (absurd || (jump && spikes_ < kSpikeRun)) {
    ++spikes_;
    return true;
  }
  spikes_ = 0;
  const double a = std::exp(-0.01 / kDevTime);  // per sample; the typical change is a scale, not a rate
  dev_w_ = a * dev_w_ + (1 - a) * dw;
  dev_tau_ = a * dev_tau_ + (1 - a) * dt;
  return false;
}

unsigned Observer::check_sample(const double* m, double tau0, double rop, bool rotating, bool on_bottom, double dtm) {
  unsigned f = 0;
  const double w = omega_f_;
  if (std::abs(m[kMeasOmega]) > std::max(kSpeedMax, 3.0 * setpoint_max_)) f |= kFlagSpeedScale;
  // Torque scale and sign against the string's sliding torque at the current
  // estimate (mu_k at least 0.1 so that a low estimate cannot hide a unit slip).
  const double sliding = std::max(mu_k_, 0.1) * contact_;
  const bool judge = rotating && contact_ > kMinContact;
  torque_low_s_ = (judge && std::abs(tau0) < 0.02 * sliding) ? torque_low_s_ + dtm : 0.0;
  torque_neg_s_ = (judge && (w >= 0 ? tau0 : -tau0) < -0.2 * sliding) ? torque_neg_s_ + dtm : 0.0;
  if (torque_low_s_ > kCheckHold) f |= kFlagTorqueScale;
  if (torque_neg_s_ > kCheckHold) f |= kFlagTorqueSign;
  if (std::abs(rop) > kRopMax || (on_bottom && rop > kRopOnBottomMax)) f |= kFlagRopScale;
  const double wob = m[kMeasWob];
  if (std::isfinite(wob) && (wob < -0.05 * model_->weight_in_mud || wob > model_->weight_in_mud)) f |= kFlagWobScale;
  // A frozen speed channel: the same value for long while the torque varies.
  const double tq = m[kMeasTorque];
  if (m[kMeasOmega] == last_raw_omega_) {
    dead_s_ += dtm;
    dead_tmin_ = std::min(dead_tmin_, tq);
    dead_tmax_ = std::max(dead_tmax_, tq);
  } else {
    dead_s_ = 0;
    dead_tmin_ = dead_tmax_ = tq;
  }
  last_raw_omega_ = m[kMeasOmega];
  if (rotating && dead_s_ > kDeadSpeedTime &&
      dead_tmax_ - dead_tmin_ > 0.2 * std::max(0.5 * std::abs(dead_tmax_ + dead_tmin_), 0.05 * sliding))
    f |= kFlagDeadSpeed;
  if (!axial_info_ && rotating && mu_k_ > kMuImplausible) f |= kFlagNoOnBottom;
  if (mu_s_ >= kMuMax || mu_k_ >= kMuMax ||
      (on_bottom && (a1_ <= 0 || a1_ >= kA1Max || a2_ <= 0 || a2_ >= kA2Max)))
    f |= kFlagAtBound;
  // Output error and steadiness of the measured speed (first-order averages).
  const double ae = std::exp(-dtm / kErrorTime), as = dtm > 0 ? std::exp(-dtm / kSteadyTime) : 0.0;
  e_avg_ = ae * e_avg_ + (1 - ae) * e_;
  w_avg_ = as * w_avg_ + (1 - as) * w;
  tau_avg_ = as * tau_avg_ + (1 - as) * tau0;
  w_dev_ = as * w_dev_ + (1 - as) * std::abs(w - w_avg_);
  const double scale = std::max(std::abs(w), p_.omega_on);
  err_s_ = (rotating && std::abs(e_avg_) > kErrorShare * scale) ? err_s_ + dtm : 0.0;
  if (err_s_ > kErrorTime) f |= kFlagOutputError;
  const double al = std::exp(-dtm / kResidualLowpass), am = std::exp(-dtm / kResidualTime);
  e_lp_ = al * e_lp_ + (1 - al) * e_;
  e_ms_ = am * e_ms_ + (1 - am) * e_lp_ * e_lp_;
  resid_s_ = (rotating && e_ms_ > kResidualShare * kResidualShare * scale * scale) ? resid_s_ + dtm : 0.0;
  if (resid_s_ > kResidualTime) f |= kFlagResidual;
  // Lock-up: the model bit stopped for the lock-up time while the measured
  // surface rotates steadily. (A large output error alone is not one: it is
  // what drives the adaptation while parameters are far off.)
  const bool steady = rotating && w_dev_ < 0.1 * std::abs(w_avg_);
  // "Stopped": on bottom, not cutting (at or below the bit's threshold, where
  // its law cannot adapt); off bottom, the BHA held by static friction.
  const bool stopped = on_bottom ? std::abs(bit_.omega) <= bit_omega_c()
                                 : std::abs(bit_.omega) <= std::max(spec_.omega_c, 0.05 * std::abs(w));
  stuck_s_ = (steady && stopped && recovering_steps_ == 0) ? stuck_s_ + dtm : 0.0;
  if (stuck_s_ > p_.lockup_time_s) f |= kFlagLockup;
  // Side friction on bottom: untuned (the bit law absorbs its error) unless
  // frozen as known; mu_s is seen only while the string sticks
  // (informational: the running estimates do not use it until it stops).
  if (mu_excited_) mu_tuned_s_ += dtm;
  const bool tuned = mu_tuned_s_ >= kMuTunedTime * p_.adapt_time_mu_s;
  const bool on_bottom_phase = phase_ == Phase::OnBottomSettling || phase_ == Phase::OnBottomTuning;
  if (on_bottom_phase && !frozen_[kGroupSideFriction] && !tuned) f |= kFlagMuUntuned;
  if (!mu_s_seen_ && !frozen_[kGroupSideFriction] && (on_bottom_phase || tuned)) f |= kFlagMuSUnseen;
  return f;
}

void Observer::check_time(double t, bool has_prev, double prev, std::size_t row) const {
  const auto field = [&] { return "measurements[" + std::to_string(row) + "].t_s = " + fmt_num(t); };
  if (!std::isfinite(t)) throw InputError(field() + " is not finite");
  if (has_prev && t < prev) throw InputError(field() + " goes backwards (previous " + fmt_num(prev) + ")");
  if (has_prev && t - prev > p_.max_gap_s)
    throw InputError(field() + " jumps " + fmt_num(t - prev) + " s ahead of the previous sample, more than " +
                     "observer.max_gap_s = " + fmt_num(p_.max_gap_s) +
                     " s: a bad timestamp? (the sample is refused; for a new run, reset the observer)");
}

void Observer::set_phase(Phase p, double t) {
  if (p == phase_ && log_count_ > 0) return;
  phase_ = p;
  log_[log_count_ % kLogSize] = {t, p};
  ++log_count_;
}

Phase Observer::decide_phase(bool rotating, bool moving, bool on_bottom, double t) {
  if (!rotating) return Phase::Idle;
  if (on_bottom) return (t - on_bottom_since_ >= p_.settle_s && moving) ? Phase::OnBottomTuning : Phase::OnBottomSettling;
  return moving ? Phase::AxialMotion : Phase::OffBottomTuning;
}

void Observer::update(double* m, double* est, bool defer) {
  const double t = m[kMeasTime];
  check_time(t, started_, t_last_, 0);
  sync();  // the whole string first, if the last update left part of it
  const double rop = std::isfinite(m[kMeasRop]) ? m[kMeasRop] : 0.0;
  const double dtm = started_ ? t - t_last_ : 0.0;
  // A long interval is a dropout: the filters restart from this sample.
  const bool gap = started_ && dtm > p_.dropout_gap_s;
  const bool fresh = !started_ || gap;
  const bool spike = !fresh && have_speed_ && is_spike(m);
  if (spike) {  // sample and hold: the filtered values stand in for the refused sample
    m[kMeasOmega] = omega_f_;
    m[kMeasTorque] = torque_f_;
  }
  const bool valid = std::isfinite(m[kMeasOmega]) && std::isfinite(m[kMeasTorque]);
  mu_excited_ = mu_s_excited_ = false;
  if (std::isfinite(m[kMeasRop]) || std::isfinite(m[kMeasOnBottom]) || std::isfinite(m[kMeasBitDepth])) axial_info_ = true;
  // Axial state: explicit flag, else measured depths, else our own tracking.
  axial_.advance(rop, dtm);
  bool on_bottom = axial_.on_bottom;
  if (std::isfinite(m[kMeasOnBottom])) on_bottom = m[kMeasOnBottom] > 0.5;
  else if (std::isfinite(m[kMeasBitDepth]) && std::isfinite(m[kMeasHoleDepth]))
    on_bottom = m[kMeasBitDepth] >= m[kMeasHoleDepth] - 1e-3;
  if (on_bottom && !(phase_ == Phase::OnBottomSettling || phase_ == Phase::OnBottomTuning)) on_bottom_since_ = t;
  const double wob = (on_bottom && std::isfinite(m[kMeasWob])) ? std::max(0.0, m[kMeasWob]) : 0.0;
  // A new WOB's normal force: on a live update it waits for prepare (the
  // windows take theirs below); the contact at rest is the new force's.
  if (defer && window_steps_ > 0 && data_.wob_changes(wob)) {
    nf_pending_ = true;
    wob_pending_ = wob;
    held_fresh_ = false;
  } else if (data_.apply_wob(wob)) {
    held_fresh_ = false;
  }
  if (was_on_bottom_ && !on_bottom) clear_regressor();  // the next drilling interval starts its own statistics
  was_on_bottom_ = on_bottom;
  bool rotating = false;
  double tau0 = 0;
  if (valid) {
    // First-order filter on speed and torque; in motor-torque mode the string
    // torque at the top follows from the top-drive equation (11):
    // tau(0) = tau_m - J_TD d(omega)/dt.
    // The reconstruction differentiates the speed, so it has its own, slower
    // filter (applied to both terms, which keeps them in phase).
    auto gain = [&](double tf) { return (fresh || tf <= 0) ? 0.0 : std::exp(-dtm / tf); };
    const double a = gain(p_.input_filter_s);
    omega_f_ = a * omega_f_ + (1 - a) * m[kMeasOmega];
    if (p_.input == ObsInput::MotorTorque) {
      const double ad = gain(p_.inertia_filter_s);
      const double prev = fresh ? m[kMeasOmega] : omega_d_;
      omega_d_ = ad * omega_d_ + (1 - ad) * m[kMeasOmega];
      torque_f_ = ad * torque_f_ + (1 - ad) * m[kMeasTorque];
      tau0 = torque_f_ - (dtm > 0 && !fresh ? spec_.top_drive.inertia * (omega_d_ - prev) / dtm : 0.0);
    } else {
      torque_f_ = a * torque_f_ + (1 - a) * m[kMeasTorque];
      tau0 = torque_f_;
    }
    tau0_hold_ = tau0;
    rotating = omega_f_ > p_.omega_on;
    set_phase(decide_phase(rotating, std::abs(rop) > p_.rop_on, on_bottom, t), t);
  }
  const double dt = model_->grid.dt;
  if (!started_) {  // the model's clock starts with the data, whatever it reads
    anchor_t_ = t;
    k_ = 0;
  }
  started_ = true;
  t_last_ = t;
  bool lost = false;
  unsigned flags = (gap || !valid ? unsigned(kFlagGap) : 0u) | (spike ? unsigned(kFlagSpike) : 0u);
  if (gap) {
    // The interval was not observed: the model runs open loop at the last
    // speed for at most two round trips (bounded work), then its clock
    // jumps to this sample; adaptation then waits for the recovery hold.
    sync();  // the open-loop steps run on the whole string, at this sample's normal force
    const double need = (t - anchor_t_) / dt + 0.5 - static_cast<double>(k_);
    const std::int64_t run = need < static_cast<double>(open_loop_cap_) ? static_cast<std::int64_t>(need) : open_loop_cap_;
    for (std::int64_t i = 0; i < run; ++i) internal_step(false, omega_hold_, tau0_hold_, rop, on_bottom);
    if (run == open_loop_cap_) {
      anchor_t_ = t;
      k_ = 0;
      lost = need_init_ = rejoin_ = true;  // start again from this sample (warm start when rotating)
    }
  }
  if (valid && need_init_) {
    need_init_ = false;
    if (p_.start == ObsStart::Steady || (p_.start == ObsStart::Auto && rotating)) {
      warm_start(omega_f_, tau0, rop, on_bottom, rejoin_ ? Level::Keep : Level::AfterJoin);
      flags |= kFlagWarmStart;
    }
    rejoin_ = false;
  }
  std::int64_t steps = 0;
  while (static_cast<double>(k_ + steps + 1) * dt <= t - anchor_t_ + 0.5 * dt) ++steps;
  const bool windowed = defer && steps > 0 && steps <= window_steps_;
  if (!windowed) sync();  // the whole string at this sample's normal force
  // The static-friction law's normalisation, only where that law can run
  // (off bottom; the WOB, and so the normal force, is 0 there).
  if (phase_ == Phase::OffBottomTuning) refresh_held();
  sample_steps_ = steps;
  if (windowed) {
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
  for (std::int64_t i = 0; i < steps; ++i)
    internal_step(valid, valid ? omega_f_ : omega_hold_, tau0_hold_, rop, on_bottom, windowed);
  if (valid) {
    omega_hold_ = omega_f_;
    have_speed_ = true;
    flags |= check_sample(m, tau0, rop, rotating, on_bottom, dtm);
    settle_bit_level(tau0, rop, on_bottom, rotating, dtm);
    if (flags & kFlagLockup) {  // re-initialise from the averaged measurements, hold adaptation
      warm_start(w_avg_, tau_avg_, rop, on_bottom, Level::Now);
      lost = true;
    }
  }
  for (unsigned bit = 1; bit <= kFlagLast; bit <<= 1)
    if ((flags & bit) && !(flags_ & bit)) log_event(static_cast<int>(bit), t);
  flags_ = flags;
  if (!on_bottom) a1_excited_ = false;
  const Health health = lost                                                          ? Health::Lost
                        : (!valid || recovering_steps_ > 0 || (flags & kFlagsDegrading)) ? Health::Degraded
                                                                                         : Health::Ok;
  est[kEstTime] = t;
  const WaveSolver& top = pending_ > 0 ? top_win_ : data_.solver;
  est[kEstOmegaTD] = 0.5 * (top.alpha()[0] + top.beta_top());
  est[kEstOmegaBit] = bit_.omega;
  est[kEstTauBit] = bit_.tau;
  est[kEstBitAngle] = bit_.angle;
  est[kEstMuS] = mu_s_;
  est[kEstMuK] = mu_k_;
  est[kEstA1] = a1_;
  est[kEstA2] = a2_;
  est[kEstPhase] = static_cast<double>(phase_);
  est[kEstError] = e_;
  est[kEstValid] = valid ? 1.0 : 0.0;
  est[kEstA1Excited] = a1_excited_ ? 1.0 : 0.0;
  est[kEstOnBottom] = on_bottom ? 1.0 : 0.0;
  est[kEstTauTop] = tau_top_;
  est[kEstHealth] = static_cast<double>(health);
  est[kEstFlags] = static_cast<double>(flags);
  est[kEstMuExcited] = mu_s_excited_ ? 2.0 : mu_excited_ ? 1.0 : 0.0;
}

// The nodes next to a window's real end (the top, the bit) that its values
// depend on over `left` more steps: one a step, three per sub-lattice
// coupling (its stencil), one per junction (a junction's outgoing value
// takes the incoming one of the node beyond) and two (the step's own
// shift, and the boundary reading one node in). In whole 8-double vectors,
// so the source loop has no scalar tail.
Eigen::Index Observer::window_reach(std::int64_t left, int joints) {
  const Eigen::Index k = left + 3 * (left / kSublatticeStride + 1) + 2 + joints;
  return (k + 7) / 8 * 8;
}

void Observer::refresh_held() {
  if (held_fresh_) return;
  sync();
  held_ = data_.solver.contact_at_rest(spec_.omega_c);
  held_fresh_ = true;
}

// Replays the deferred steps on the whole string: the same source step with
// the friction and injection each used, then the boundary values the
// windows computed (a window's top or bit node is exact, so these are the
// values the whole string would have had).
void Observer::sync() {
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
  if (phase_ == Phase::OffBottomTuning) refresh_held();
}

void Observer::internal_step(bool valid, double omega_m, double tau0, double rop, bool on_bottom, bool windowed) {
  ++k_;
  const double dt = model_->grid.dt;
  const double injection = valid ? p_.junction_gain * e_ : 0.0;
  WaveSolver& ws = windowed ? top_win_ : data_.solver;  // the top end
  WaveSolver& bs = windowed ? bit_win_ : data_.solver;  // the bit end
  if (windowed) {
    const auto s = static_cast<std::size_t>(pending_);
    rec_mu_s_[s] = mu_s_, rec_mu_k_[s] = mu_k_, rec_inj_[s] = injection;
    // Step s of the sample (s = pending_ + 1) needs the source only where
    // it can still reach the window's real end in the K - s steps left.
    const std::int64_t left = sample_steps_ - pending_ - 1;
    const auto reach = std::min<Eigen::Index>(win_len_, window_reach(left, win_joints_));
    top_win_.source_and_transport(mu_s_, mu_k_, injection, 0, reach);
    bit_win_.source_and_transport(mu_s_, mu_k_, injection, win_len_ - reach);
  } else {
    data_.solver.source_and_transport(mu_s_, mu_k_, injection);
    held_fresh_ = false;
  }
  // The measured downgoing invariant omega + tau(0)/zeta, blended with the
  // speed-held boundary 2 omega - beta: the error reflects with -kappa.
  // Open loop (dropout): the top drive is held at the last measured speed,
  // which keeps the model bounded (a held torque could spin it up without
  // limit). Before any valid sample there is no speed to hold: the top
  // carries the last torque (0 after a reset: a free end).
  const TopNode top = valid         ? measured_top(ws, omega_m, tau0, p_.top_reflection)
                      : have_speed_ ? hold_top_speed(ws, omega_m)
                                    : hold_top_torque(ws, tau0);
  e_ = valid ? omega_m - top.omega() : 0.0;
  tau_top_ = top.torque(zeta0_);
  const double wc_bit = bit_omega_c();
  bit_.step(bs, {a1_, a2_, wc_bit}, rop, on_bottom, dt);
  if (windowed) {
    const auto s = static_cast<std::size_t>(pending_++);
    rec_a0_[s] = top.alpha;
    rec_bn_[s] = bs.beta()[bs.nodes() - 1];
  }
  // After a dropout the state first reconverges (the error leaves within a
  // few round trips) before the parameters adapt again.
  if (!valid) recovering_steps_ = recovery_steps_;
  else if (recovering_steps_ > 0) --recovering_steps_;
  const bool adapt = valid && recovering_steps_ == 0;
  // Adaptive laws (MODEL.md §9): an over-estimate makes the model slower,
  // e > 0, so every estimate moves by -gain * e.
  if (adapt && phase_ == Phase::OffBottomTuning && !frozen_[kGroupSideFriction] && contact_ > kMinContact) {
    mu_excited_ = true;
    // mu_s while the estimated BHA sticks and for two round trips after it
    // breaks free (the static limit shows at the top only through the
    // break-free wave), mu_k otherwise.
    if (std::abs(bit_.omega) <= spec_.omega_c) unstuck_steps_ = 0;
    else ++unstuck_steps_;
    // The gain is normalised by the contact still at rest (the part whose
    // friction mu_s sets), floored at 40% of the whole so it grows at most 2.5x.
    if (unstuck_steps_ * dt < 4.0 * model_->grid.travel_time) {
      const double held = std::max(held_, kHeldFloor * contact_);
      mu_s_ -= gain_mu_ * contact_ / held * dt * e_;
      mu_s_excited_ = mu_s_seen_ = true;
    }
    else mu_k_ -= gain_mu_ * dt * e_;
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
  const bool cutting = on_bottom && rop > 0 && bit_.omega > wc_bit;
  const double phi = delayed_phi_[ring_pos_];  // written one travel time ago (NaN: not cutting)
  delayed_phi_[ring_pos_] = cutting ? rop / bit_.omega : NAN;
  if (++ring_pos_ == delayed_phi_.size()) ring_pos_ = 0;
  if (!std::isnan(phi)) {
    if (phi_count_++ == 0) phi_mean_ = phi;
    phi_mean_ += phi_avg_ * (phi - phi_mean_);
    phi_var_ += phi_avg_ * ((phi - phi_mean_) * (phi - phi_mean_) - phi_var_);
    // Excitation: phi varies enough over the window to separate a1 from a2.
    a1_excited_ = phi_count_ * phi_avg_ > 1.0 && std::sqrt(phi_var_) > p_.excitation_threshold * phi_mean_;
  }
  if (adapt && phase_ == Phase::OnBottomTuning && !frozen_[kGroupBit] && rop > p_.rop_on && !std::isnan(phi)) {
    const double dlevel = -gain_bit_ * dt * e_;
    const double a1_new =
        a1_excited_ ? std::clamp(a1_ + dlevel * (phi - phi_mean_) / phi_var_, 0.0, kA1Max) : a1_;
    a2_ += dlevel - (a1_new - a1_) * phi_mean_;  // the level a2 + a1 phi_mean moves by dlevel
    a1_ = a1_new;
    a1_ = std::clamp(a1_, 0.0, kA1Max);
    a2_ = std::clamp(a2_, 0.0, kA2Max);
  }
}

std::uint64_t Observer::fingerprint() const {
  Fingerprint f;
  for (std::size_t i = 0; i < key_count(); ++i) {
    const KeyRow& r = key_row(i);
    if (r.domain == kCase && !r.is_alt()) f.add(get_param(spec_, p_, r.id));
  }
  const WaveCoefficients& w = model_->wave;
  f.add(model_->grid.dt);
  f.add(static_cast<double>(model_->grid.nodes));
  f.add(w.zeta), f.add(w.inv_inertia_dt), f.add(w.r_o), f.add(w.weight), f.add(model_->nf.force());
  return f.h;
}

}  // namespace drillcpp
