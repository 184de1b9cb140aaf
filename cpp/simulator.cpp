#include "simulator.hpp"

#include <cmath>

namespace drillcpp {

Simulator::Simulator(const CaseSpec& spec) : model_(std::make_shared<const Model>(build_model(spec))), data_(model_) {
  const Model& m = *model_;
  td_ = TopDrive(m.top_drive, m.grid.dt, model_->sections.front().zeta, first_mode_omega(m.sections));
  doc_ = DepthOfCutLaw::from(m.bit);
  layers_ = FormationLaws(m.bit, m.formations);
  ad_.kp = m.axial_params.ad_kp;
  ad_.ki = m.axial_params.ad_ki;
  ad_.v_max = m.axial_params.ad_max_rop;
  ad_.dt = m.grid.dt;
  const double sample = m.grid.dt * static_cast<double>(m.grid.steps_per_sample);
  ssi_ = SlidingWindow(static_cast<int>(std::lround(m.ssi_window_s / sample)));
  reset();
}

void Simulator::reset() {
  data_.reset();
  td_.reset();
  ssi_.reset();
  step_count_ = 0;
  cur_cmd_ = cur_rop_ = cur_wob_ = 0;
  bit_ = BitEnd{};
  layers_.reset();
  axial_ = Axial::at(model_->initial_bit_depth, model_->hole_depth);
  ab_ = AxialBit{};
  ab_.x = axial_.bit_depth;
  ab_.hole = axial_.hole_depth;
  ab_.contact = axial_.on_bottom;
  surface_.reset(model_->bit.blades, ab_.hole);
  ad_.integral = 0;
  cur_wsp_ = 0;
}

void Simulator::step(const double* in, double* out) {
  if (model_->axial) return step_axial(in, out);
  const double dt = model_->grid.dt;
  const double wob = wob_at(in, time());
  data_.apply_wob(axial_.on_bottom ? wob : 0.0);
  double rop = 0;
  for (std::int64_t s = 0; s < model_->grid.steps_per_sample; ++s) {
    ++step_count_;
    const double t = time();
    const double cmd = command_at(in, t);
    rop = rop_at(in, t);
    axial_.advance(rop, dt);
    data_.solver.source_and_transport(model_->mu_static, model_->mu_kinetic);
    couple_top_drive(td_, data_.solver, cmd);
    // The bit cuts the hole bottom: the law of the layer the hole depth is in.
    const BitParams& bp = layers_.empty() ? model_->bit : layers_.bit(layers_.at(axial_.hole_depth));
    bit_.step(data_.solver, bp, rop, axial_.on_bottom, dt);
  }
  write_sample(out, rop, axial_.bit_depth, axial_.on_bottom, axial_.hole_depth, axial_.on_bottom ? wob : 0.0);
  out[kColVBit] = rop;  // uniform axial motion
  out[kColDepthOfCut] = NAN;
  out[kColHookLoad] = model_->static_hook_load - out[kColWob];
  out[kColBitContact] = out[kColOnBottom];
}

// The columns both models share (and the stick-slip index of this sample).
void Simulator::write_sample(double* out, double rop, double bit_depth, bool on_bottom, double hole, double wob) {
  ssi_.push(bit_.omega);
  const double mean = ssi_.mean();
  out[kColTime] = time();
  out[kColOmegaTD] = td_.omega();
  out[kColTauMotor] = td_.motor_torque();
  out[kColTauTop] = td_.string_torque();
  out[kColOmegaBit] = bit_.omega;
  out[kColTauBit] = bit_.tau;
  out[kColRop] = rop;
  out[kColBitDepth] = bit_depth;
  out[kColOnBottom] = on_bottom ? 1.0 : 0.0;
  out[kColBitAngle] = bit_.angle;
  out[kColSSI] = mean > 1e-2 ? (ssi_.max() - ssi_.min()) / (2.0 * mean) : NAN;
  out[kColHoleDepth] = std::isinf(hole) ? NAN : hole;
  out[kColWob] = wob;
}

// One sample of the coupled model: per internal step the torsional and the
// axial waves are transported, the top drive and the block (prescribed
// velocity or autodriller) close the top, and the bit couples both at the
// bottom (coupled_bit).
void Simulator::step_axial(const double* in, double* out) {
  const double dt = model_->grid.dt;
  // The rate law's WOB on contact (the depth-of-cut law computes its own).
  const double wob = wob_at(in, time());
  data_.apply_wob(ab_.contact ? ab_.W : 0.0);  // soft string: the last sample's dynamic WOB
  WaveSolver& ax = data_.axial;
  const bool autodriller = model_->axial_params.top == AxialTop::Autodriller;
  double rop = 0;
  for (std::int64_t s = 0; s < model_->grid.steps_per_sample; ++s) {
    ++step_count_;
    const double t = time();
    const double cmd = command_at(in, t);
    data_.solver.source_and_transport(model_->mu_static, model_->mu_kinetic);
    ax.source_and_transport(0.0, 0.0);
    couple_top_drive(td_, data_.solver, cmd);
    rop = autodriller ? ad_.step(model_->axial_params.wob_setpoint.at(t, cur_wsp_), ax.zeta_top(), ax.beta_top())
                      : rop_at(in, t);
    ab_.F0 = hold_top_speed(ax, rop).torque(ax.zeta_top());  // F(0) = Z_a (V - beta_a(0))
    coupled_bit(wob, dt);
  }
  write_sample(out, rop, ab_.x, ab_.contact, ab_.hole, ab_.W);
  out[kColVBit] = ab_.v;
  out[kColDepthOfCut] = model_->bit.model == BitModel::DepthOfCut ? ab_.d : NAN;
  out[kColHookLoad] = model_->static_hook_load - ab_.F0;
  out[kColBitContact] = out[kColOnBottom];
}

// The bit boundary of both waves in one internal step (MODEL.md §12,
// docs/NUMERICS.md "Axial waves"): the rock surface the blade meets (the cut
// surface at the bit's predicted angle, or the hole bottom for the rate law),
// the axial contact solved implicitly in v_b, then the torsional side with
// the law's torque, both outgoing invariants, and the cut surface swept.
void Simulator::coupled_bit(double wob, double dt) {
  WaveSolver& ws = data_.solver;
  WaveSolver& ax = data_.axial;
  const double aa = ax.alpha_bit(), Za = ax.zeta_bit(), a = ws.alpha_bit(), z = ws.zeta_bit();
  const bool doc = model_->bit.model == BitModel::DepthOfCut;
  const double theta = bit_.angle;
  const double s = doc ? surface_.met(theta, theta + std::fmax(bit_.omega, 0.0) * dt) : ab_.hole;
  // The rock at the hole bottom (MODEL.md §8 "Formations").
  const std::size_t k = layers_.empty() ? 0 : layers_.at(ab_.hole);
  const DepthOfCutLaw& law = layers_.empty() ? doc_ : layers_.doc(k);
  const AxialContact c = solve_axial_contact(aa, Za, ab_.x, s, dt, doc ? law.K : 0.0, doc ? law.Wf : wob);
  BitState bs;
  if (doc) {
    ab_.d = law.blades * c.penetration;
    bs = torsional_depth_of_cut(a, z, law.tc_per_d * ab_.d + law.mu_gamma_a * law.Wf * c.g);
  } else {
    bs = solve_bit(layers_.empty() ? model_->bit : layers_.bit(k), a, z, c.v, c.contact, bit_.omega);
  }
  ws.set_beta_bit(a - 2.0 * bs.tau / z);
  ax.set_beta_bit(aa - 2.0 * c.W / Za);
  const double x_new = ab_.x + c.v * dt;
  if (doc) surface_.sweep(theta, ab_.x, theta + bs.omega * dt, x_new);
  if (c.contact) ab_.hole = std::fmax(ab_.hole, x_new);
  bit_.advance(bs, dt);
  ab_.x = x_new;
  ab_.v = c.v;
  ab_.W = c.W;
  ab_.contact = c.contact;
}

StaticAnalysis Simulator::static_analysis() const {
  const ContactTorque c = contact_torque(model_->sections, data_.nf.force());
  return {model_->mu_static * c.torque, model_->mu_kinetic * c.torque, model_->mu_static * c.twist};
}

}  // namespace drillcpp
