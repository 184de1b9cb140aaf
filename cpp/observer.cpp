#include "observer.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../include/drillcpp.h"
#include "checkpoint.hpp"
#include "errors.hpp"
#include "params.hpp"

namespace drillcpp {

void ObserverParams::validate() const {
  check_observer_params(*this);
  if (dropout_gap_s > max_gap_s)
    throw InputError("observer.dropout_gap_s (" + fmt_num(dropout_gap_s) + ") must not exceed observer.max_gap_s (" +
                     fmt_num(max_gap_s) + ")");
}

GridRequest ObserverParams::grid(const GridRequest& case_grid) const {
  GridRequest g = case_grid;
  if (cells > 0) {
    g.cells = cells;
    g.cell_size = 0;
    g.table = "observer";  // messages name observer.cells
    g.takes_cell_size = false;
  }
  return g;
}

namespace {
// The case and observer settings an observer was built from, and its model:
// every case parameter (the grid as the observer runs it), the step, the
// node count and the coefficients.
std::uint64_t case_fingerprint(const CaseSpec& spec, const ObserverParams& p, const GridRequest& grid,
                               const Model& m) {
  Fingerprint f;
  for (std::size_t i = 0; i < key_count(); ++i) {
    const KeyRow& r = key_row(i);
    if (r.domain != kCase || r.is_alt()) continue;
    f.add(r.id == DRILLCPP_P_CELLS ? static_cast<double>(grid.cells)
          : r.id == DRILLCPP_P_CELL_SIZE ? grid.cell_size
                                         : get_param(spec, p, r.id));
  }
  const WaveCoefficients& w = m.wave;
  f.add(m.grid.dt);
  f.add(static_cast<double>(m.grid.nodes));
  f.add(w.zeta), f.add(w.inv_inertia_dt), f.add(w.r_o), f.add(w.weight), f.add(m.nf.force());
  return f.h;
}

// The pieces' settings from the case's model and the observer's settings.
// Steady-state sensitivity of the output error to a torque mismatch dT
// somewhere in the string: the top boundary couples the model to the
// measured speed like a damper D = zeta0 (1 + kappa)/(1 - kappa), so
// e = dT / D (docs/OBSERVER.md). The side-friction gain makes that law first
// order with the given time constant.
AdaptiveLaws::Settings laws_settings(const Model& m, const ObserverParams& p, double contact) {
  AdaptiveLaws::Settings s;
  s.mu_static = p.mu_static, s.mu_kinetic = p.mu_kinetic, s.a1 = p.a1, s.a2 = p.a2;
  const double k = p.top_reflection;
  const double e_per_Nm = (1.0 - k) / (m.sections.front().zeta * (1.0 + k));
  s.contact = contact;
  s.gain_mu = 1.0 / (p.adapt_time_mu_s * e_per_Nm * contact);
  s.gain_bit = 1.0 / (p.adapt_time_bit_s * e_per_Nm);
  s.dt = m.grid.dt;
  s.phi_avg = s.dt / p.excitation_window_s;
  s.excitation_threshold = p.excitation_threshold;
  s.rop_on = p.rop_on;
  s.travel_time = m.grid.travel_time;
  s.omega_c = m.omega_c;
  // The recovery hold is three round trips.
  s.recovery_steps = static_cast<std::int64_t>(std::ceil(6.0 * m.grid.travel_time / s.dt));
  s.ring = static_cast<std::size_t>(std::max(1, m.grid.nodes - static_cast<int>(m.sections.size())));
  return s;
}

double contact_at_wob0(const Model& m) { return std::max(contact_torque(m.sections, m.nf.force()).torque, 1.0); }

// The split's settings: the fit as the operating-point path runs it over
// the last 30 m (docs/OPERATING_POINTS.md), the bit radius for eps, the
// string's contact torque per unit mu tabulated over the WOB (kWobPoints
// from 0 to the weight in mud: C is smooth in the WOB, linear between
// points is well within the fit's intervals) and the viscous drag.
SplitFromFit::Settings split_settings(const Model& m, const ObserverParams& p) {
  constexpr int kWobPoints = 65;
  SplitFromFit::Settings s;
  s.enabled = p.split == ObsSplit::Fit;
  s.fit.depth_span_m = 30.0;
  s.fit.bit_radius = std::isfinite(m.bit.radius) ? m.bit.radius : 0.0;
  s.wob_step = std::max(m.weight_in_mud, 1.0) / (kWobPoints - 1);
  Eigen::ArrayXd fn(m.grid.nodes), below(m.grid.nodes);
  s.contact.resize(kWobPoints);
  for (int j = 0; j < kWobPoints; ++j) {
    m.nf.force_range(j * s.wob_step, 0, m.grid.nodes, fn.data());
    s.contact[j] = contact_torque(m.sections, fn).torque;
  }
  s.drag = drillcpp::string_load(m, fn, 0.0, 1.0, below);
  return s;
}

// mu_k's windows: the split's contact torque with no WOB and its drag.
FrictionWindows::Settings friction_settings(const SplitFromFit::Settings& split) {
  FrictionWindows::Settings s;
  s.contact = std::max(split.contact.front(), 1.0);
  s.drag = split.drag;
  return s;
}

InputConditioner::Settings input_settings(const Model& m, const ObserverParams& p) {
  InputConditioner::Settings s;
  s.input = p.input;
  s.input_filter_s = p.input_filter_s;
  s.inertia_filter_s = p.inertia_filter_s;
  s.inertia = m.top_drive.inertia;
  s.setpoint_max = std::max(std::abs(m.setpoint.max_value()), std::abs(m.setpoint.min_value()));
  s.weight_in_mud = m.weight_in_mud;
  s.contact = contact_at_wob0(m);
  s.omega_on = p.omega_on;
  return s;
}

}  // namespace

Observer::Observer(const CaseSpec& spec, const ObserverParams& p)
    : p_(p),
      model_(std::make_shared<const Model>(build_model(spec, p.grid(spec.grid)))),
      fingerprint_(case_fingerprint(spec, p, p.grid(spec.grid), *model_)),
      input_(input_settings(*model_, p_)),
      health_({p_.omega_on, p_.lockup_time_s, p_.adapt_time_mu_s}),
      supervisor_({p_.settle_s, model_->initial_bit_depth, model_->hole_depth}),
      laws_(laws_settings(*model_, p_, contact_at_wob0(*model_))),
      stepper_(model_, {p_.junction_gain, p_.top_reflection}),
      split_(split_settings(*model_, p_)),
      friction_(friction_settings(split_.settings())) {  // split_ is built first (member order)
  p_.validate();  // after the model's checks, as their messages come first
  scratch_.setZero(model_->grid.nodes);
  reset();
}

namespace {
// One piece's run state from `from` into `to` through its serialize() list
// (the checkpoint's: the same code measures, writes and reads).
template <class P>
void copy_run_state(const P& from, P& to) {
  P& src = const_cast<P&>(from);  // serialize() is not const; measuring and writing only read
  Archive measure(Archive::kMeasure, nullptr, 0);
  src.serialize(measure);
  std::vector<unsigned char> buf(measure.used());
  Archive write(Archive::kWrite, buf.data(), buf.size());
  src.serialize(write);
  Archive read(Archive::kRead, buf.data(), buf.size());
  to.serialize(read);
}
}  // namespace

void Observer::adopt(const Observer& old) {
  copy_run_state(old.input_, input_);
  copy_run_state(old.health_, health_);
  copy_run_state(old.supervisor_, supervisor_);
  supervisor_.move_bit(model_->initial_bit_depth);  // its own depth tracking: the bit where the string now puts it
  copy_run_state(old.split_, split_);
  copy_run_state(old.friction_, friction_);
  laws_.adopt(old.laws_, old.started_);
  held_ = old.held_;
  started_ = old.started_, t_last_ = old.t_last_, rejoin_ = old.rejoin_;
  need_init_ = true;
  phase_changed();
}

void Observer::reset() {
  stepper_.reset();
  input_.reset();
  health_.reset();
  supervisor_.reset();
  laws_.reset();
  split_.reset();
  friction_.reset();
  held_ = OperatingFit{};
  phase_changed();
  started_ = false;
  t_last_ = 0;
  need_init_ = true;
  rejoin_ = false;
}

double Observer::string_load(double omega) {
  // Kinetic side friction and viscous drag carried at each node from below
  // (current estimates, at the current WOB) into scratch_; returns the whole string's.
  stepper_.sync();
  return drillcpp::string_load(*model_, stepper_.data().nf.force(), laws_.mu_k(), omega, scratch_);
}

void Observer::warm_start(double omega, double tau0, double rop, bool on_bottom, Level level) {
  // Every node at the measured speed; the torque at each node is the string
  // load below it plus what the bit carries: on bottom the rest of the
  // measured top torque, off bottom nothing.
  const double sgn = omega >= 0 ? 1.0 : -1.0;
  const double below = string_load(omega);
  const double tau_bit = on_bottom ? std::max(0.0, sgn * tau0 - below) : 0.0;
  scratch_ = sgn * (scratch_ + tau_bit);
  stepper_.set_state(omega, scratch_);
  stepper_.bit().omega = omega;
  stepper_.bit().tau = sgn * tau_bit;
  // The bit law's level: after a lock-up from the averaged measurements
  // given here; at a join from the mean over the first seconds on bottom
  // (one sample in stick-slip says little: the level depends on where in
  // the cycle the log starts).
  if (level == Level::Now && on_bottom) laws_.set_bit_level(tau_bit, omega, rop, input_.bit_omega_c(model_->bit.omega_c));
  laws_.restart(on_bottom && level == Level::AfterJoin);
  health_.restart();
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

void Observer::internal_step(bool valid, double omega_m, double tau0, double wc_bit, double rop, bool on_bottom,
                             bool windowed) {
  stepper_.step(valid, input_.have_speed(), omega_m, tau0, laws_.mu_s(), laws_.mu_k(),
                rate_law(laws_.a1(), laws_.a2(), wc_bit), rop, on_bottom, windowed);
  laws_.step({valid, supervisor_.phase(), stepper_.e(), stepper_.bit().omega, wc_bit, rop, on_bottom, stepper_.held()});
}

void Observer::update(double* m, double* est, bool defer) {
  const double t = m[kMeasTime];
  check_time(t, started_, t_last_, 0);
  stepper_.sync();  // the whole string first, if the last update left part of it
  const double rop = std::isfinite(m[kMeasRop]) ? m[kMeasRop] : 0.0;
  const double dtm = started_ ? t - t_last_ : 0.0;
  // A long interval is a dropout: the filters restart from this sample.
  const bool gap = started_ && dtm > p_.dropout_gap_s;
  const bool fresh = !started_ || gap;
  const bool spike = !fresh && input_.have_speed() && input_.is_spike(m, laws_.mu_k());
  if (spike) input_.replace(m);  // sample and hold: the filtered values stand in for the refused sample
  const bool valid = std::isfinite(m[kMeasOmega]) && std::isfinite(m[kMeasTorque]);
  laws_.begin_sample();
  const bool on_bottom = supervisor_.observe(m, rop, dtm, t);
  const double wob = (on_bottom && std::isfinite(m[kMeasWob])) ? std::max(0.0, m[kMeasWob]) : 0.0;
  stepper_.set_wob(wob, defer);
  if (supervisor_.left_bottom(on_bottom)) laws_.clear_regressor();  // the next drilling interval starts its own statistics
  bool rotating = false;
  double tau0 = 0;
  if (valid) {
    tau0 = input_.filter(m, dtm, fresh);
    rotating = input_.omega_f() > p_.omega_on;
    supervisor_.decide(rotating, std::abs(rop) > p_.rop_on, on_bottom, t);
    phase_changed();
  }
  if (!started_) stepper_.anchor(t);  // the model's clock starts with the data, whatever it reads
  started_ = true;
  t_last_ = t;
  bool lost = false;
  unsigned flags = (gap || !valid ? unsigned(kFlagGap) : 0u) | (spike ? unsigned(kFlagSpike) : 0u);
  // The model bit's threshold for this sample's steps (the 5 s mean speed
  // changes only after them).
  const double wc_bit = input_.bit_omega_c(model_->bit.omega_c);
  if (gap) {
    // The interval was not observed: the model runs open loop at the last
    // speed for at most two round trips (bounded work), then its clock
    // jumps to this sample; adaptation then waits for the recovery hold.
    stepper_.sync();  // the open-loop steps run on the whole string, at this sample's normal force
    const std::int64_t run = stepper_.open_loop_steps(t);
    for (std::int64_t i = 0; i < run; ++i)
      internal_step(false, input_.omega_hold(), input_.tau0_hold(), wc_bit, rop, on_bottom);
    if (run == stepper_.open_loop_cap()) {
      stepper_.anchor(t);
      lost = need_init_ = rejoin_ = true;  // start again from this sample (warm start when rotating)
    }
  }
  if (valid && need_init_) {
    need_init_ = false;
    if (p_.start == ObsStart::Steady || (p_.start == ObsStart::Auto && rotating)) {
      warm_start(input_.omega_f(), tau0, rop, on_bottom, rejoin_ ? Level::Keep : Level::AfterJoin);
      flags |= kFlagWarmStart;
    }
    rejoin_ = false;
  }
  const std::int64_t steps = stepper_.steps_to(t);
  const bool windowed = stepper_.windowed(steps, defer);
  if (!windowed) stepper_.sync();  // the whole string at this sample's normal force
  // The static-friction law's normalisation, only where that law can run
  // (off bottom; the WOB, and so the normal force, is 0 there).
  if (supervisor_.phase() == Phase::OffBottomTuning) stepper_.refresh_held();
  stepper_.begin_sample(steps, windowed);
  for (std::int64_t i = 0; i < steps; ++i)
    internal_step(valid, valid ? input_.omega_f() : input_.omega_hold(), input_.tau0_hold(), wc_bit, rop, on_bottom,
                  windowed);
  // A dropout or a gap ends the split's window without a point, and mu_k's.
  if (split_.enabled() && (gap || !valid)) split_.sample(t, 0.0, 0.0, 0.0, false, false, NAN, NAN, 0.0);
  if (gap || !valid) friction_.sample(t, 0.0, 0.0, false);
  else friction_.sample(t, input_.omega_f(), tau0, supervisor_.phase() == Phase::OffBottomTuning);
  if (valid) {
    input_.hold();
    flags |= input_.check(m, tau0, rop, rotating, on_bottom, dtm, laws_.mu_k());
    const BitEnd& bit = stepper_.bit();
    flags |= health_.check({stepper_.e(), input_.omega_f(), input_.w_avg(), input_.w_dev(), dtm, bit.omega,
                            input_.bit_omega_c(model_->bit.omega_c), model_->omega_c, laws_.mu_s(), laws_.mu_k(),
                            laws_.a1(), laws_.a2(), rotating, on_bottom, supervisor_.on_bottom_phase(),
                            supervisor_.axial_info(), laws_.recovering(), laws_.frozen(kGroupSideFriction),
                            laws_.mu_excited(), laws_.mu_s_seen()});
    // After a join on bottom: the bit level from the mean of the first seconds.
    double tau_mean = 0, w = 0;
    if (laws_.settle_level(tau0, input_.omega_f(), on_bottom, rotating, dtm, tau_mean, w))
      laws_.set_bit_level(std::max(0.0, (w >= 0 ? 1.0 : -1.0) * tau_mean - string_load(w)), w, rop,
                          input_.bit_omega_c(model_->bit.omega_c));
    // The split from operating points: a fit that holds pins a1 (and gives
    // the intervals); the level keeps adapting.
    if (split_.enabled() &&
        split_.sample(t, rop, input_.omega_f(), tau0, true, on_bottom && rotating, m[kMeasBitDepth],
                      std::isfinite(m[kMeasWob]) ? m[kMeasWob] : NAN, laws_.mu_k())) {
      const OperatingFit& f = split_.fit();
      if (f.status == OpStatus::Ok && !laws_.frozen(kGroupBit)) {
        laws_.pin_a1(f.a1, f.a2);
        held_ = f;
      }
    }
    if (flags & kFlagLockup) {  // re-initialise from the averaged measurements, hold adaptation
      warm_start(input_.w_avg(), input_.tau_avg(), rop, on_bottom, Level::Now);
      lost = true;
    }
  }
  health_.set_flags(flags, t);
  laws_.end_sample(on_bottom);
  const Health health = lost                                                            ? Health::Lost
                        : (!valid || laws_.recovering() || (flags & kFlagsDegrading)) ? Health::Degraded
                                                                                        : Health::Ok;
  const BitEnd& bit = stepper_.bit();
  est[kEstTime] = t;
  est[kEstOmegaTD] = stepper_.omega_top();
  est[kEstOmegaBit] = bit.omega;
  est[kEstTauBit] = bit.tau;
  est[kEstBitAngle] = bit.angle;
  est[kEstMuS] = laws_.mu_s();
  est[kEstMuK] = laws_.mu_k();
  // While a1 is pinned, the formation's a1 and a2 are the last holding fit's
  // (measured means, with intervals); the model runs on the pinned a1 and its
  // own adapted level (laws_.a2(), what tau_bit_Nm follows).
  const bool pinned = laws_.a1_pinned();
  est[kEstA1] = laws_.a1();
  est[kEstA2] = pinned ? held_.a2 : laws_.a2();
  est[kEstPhase] = static_cast<double>(supervisor_.phase());
  est[kEstError] = stepper_.e();
  est[kEstValid] = valid ? 1.0 : 0.0;
  est[kEstA1Excited] = laws_.a1_excited() ? 1.0 : 0.0;
  est[kEstOnBottom] = on_bottom ? 1.0 : 0.0;
  est[kEstTauTop] = stepper_.tau_top();
  est[kEstHealth] = static_cast<double>(health);
  est[kEstFlags] = static_cast<double>(flags);
  est[kEstMuExcited] = laws_.mu_s_excited() ? 2.0 : laws_.mu_excited() ? 1.0 : 0.0;
  est[kEstA1Lo] = pinned ? held_.a1_lo : NAN;
  est[kEstA1Hi] = pinned ? held_.a1_hi : NAN;
  est[kEstA2Lo] = pinned ? held_.a2_lo : NAN;
  est[kEstA2Hi] = pinned ? held_.a2_hi : NAN;
  est[kEstSplit] = split_.enabled() ? static_cast<double>(split_.fit().status) : -1.0;
  est[kEstMuKLo] = friction_.interval().lo;
  est[kEstMuKHi] = friction_.interval().hi;
}

}  // namespace drillcpp
