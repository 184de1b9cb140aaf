#include "wave_solver.hpp"

#include <cmath>
#include <cstring>

#include "errors.hpp"
#include "junction.hpp"
#include "kernels.hpp"

namespace drillcpp {


WaveCoefficients::WaveCoefficients(const std::vector<Section>& sections, const Grid& grid, double viscous_damping,
                                   double omega_c)
    : nodes(grid.nodes), visc_factor(std::exp(-viscous_damping * grid.dt)), omega_c(omega_c) {
  zeta.resize(nodes); inv_inertia_dt.resize(nodes); r_o.resize(nodes); weight.resize(nodes);
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const Section& s = sections[i];
    zeta.segment(s.first_node, s.cells + 1).setConstant(s.zeta);
    inv_inertia_dt.segment(s.first_node, s.cells + 1).setConstant(grid.dt / s.inertia_per_length());
    r_o.segment(s.first_node, s.cells + 1).setConstant(s.r_o);
    weight.segment(s.first_node, s.cells + 1).setConstant(s.dx);  // trapezoid: half at the ends
    weight[s.first_node] = weight[s.last_node()] = 0.5 * s.dx;
    for (int k = s.first_node; k <= s.last_node(); ++k)
      if (k <= s.first_node + 1 || k >= s.last_node() - 1) section_ends.push_back(k);
    if (i + 1 < sections.size())
      joints.push_back({s.last_node(), sections[i + 1].first_node, sections[i + 1].zeta / s.zeta});
  }
}

WaveSolver::WaveSolver(std::shared_ptr<const WaveCoefficients> coefficients)
    : c_(std::move(coefficients)), n_(c_->nodes) {
  a_.setZero(n_ + 1 + kDrift); b_.setZero(n_ + 1 + kDrift);
  qa_.setZero(n_ + 2); qb_.setZero(n_ + 2);
  cap_.setZero(n_); contact_.setZero(n_);
}

WaveSolver::WaveSolver(const std::vector<Section>& sections, const Grid& grid, double viscous_damping, double omega_c)
    : WaveSolver(std::make_shared<const WaveCoefficients>(sections, grid, viscous_damping, omega_c)) {}

WaveSolver WaveSolver::window(Eigen::Index lo, Eigen::Index len) const {
  auto w = std::make_shared<WaveCoefficients>();
  const WaveCoefficients& c = *c_;
  w->nodes = len;
  w->visc_factor = c.visc_factor;
  w->omega_c = c.omega_c;
  w->zeta = c.zeta.segment(lo, len);
  w->inv_inertia_dt = c.inv_inertia_dt.segment(lo, len);
  w->r_o = c.r_o.segment(lo, len);
  w->weight = c.weight.segment(lo, len);
  for (int k : c.section_ends)
    if (k >= lo && k < lo + len) w->section_ends.push_back(static_cast<int>(k - lo));
  for (const WaveCoefficients::Joint& j : c.joints)
    if (j.above >= lo && j.below < lo + len)
      w->joints.push_back({static_cast<int>(j.above - lo), static_cast<int>(j.below - lo), j.Z});
  WaveSolver s(std::move(w));
  s.load_window(*this, lo);
  return s;
}

void WaveSolver::load_window(const WaveSolver& full, Eigen::Index lo) {
  alpha_mut() = full.alpha().segment(lo, n_);
  beta_mut() = full.beta().segment(lo, n_);
  cap_ = full.cap_.segment(lo, n_);
  contact_ = full.contact_.segment(lo, n_);
  coupling_phase_ = full.coupling_phase_;
}

void WaveSolver::set_normal_force(const Eigen::ArrayXd& fn) {
  cap_ = c_->r_o * fn * c_->inv_inertia_dt;
  contact_ = c_->r_o * fn * c_->weight;
}

double WaveSolver::contact_at_rest(double omega_c) const {
  return kernels::rest_contact(n_, A(), B(), contact_.data(), 2.0 * omega_c);
}

double WaveSolver::energy(double dt) const {
  return 0.25 * dt * (c_->weight / c_->inv_inertia_dt * (alpha().square() + beta().square())).sum();
}

void WaveSolver::reset() {
  coupling_phase_ = 0;
  a_.setZero(); b_.setZero();
}


void WaveSolver::source_and_transport(double mu_s, double mu_k, double junction_injection, Eigen::Index lo,
                                      Eigen::Index hi) {
  if (++coupling_phase_ >= kSublatticeStride) {
    coupling_phase_ = 0;
    couple_sublattices();
  }
  if (oa_ == 0 || ob_ + n_ + 1 == b_.size()) recentre();
  if (hi < 0) hi = n_;
  kernels::source(hi - lo, A() + lo, B() + lo, cap_.data() + lo, c_->visc_factor, c_->omega_c, mu_s, mu_k);
  --oa_;  // the transport: alpha one node down, beta one node up
  ++ob_;
  apply_junctions(junction_injection);
}

// Alpha's n + 1 values (its nodes and the slot after the bit) back to the
// end of its buffer, beta's (the slot above the top and its nodes) back to
// the start: the origins have kDrift steps to move again. Values, not
// state, move: outputs do not depend on where the origins are.
void WaveSolver::recentre() {
  if (oa_ == 0) {
    std::memmove(a_.data() + kDrift, a_.data(), static_cast<std::size_t>(n_ + 1) * sizeof(double));
    oa_ = kDrift;
  }
  if (ob_ + n_ + 1 == b_.size()) {
    std::memmove(b_.data(), b_.data() + ob_ - 1, static_cast<std::size_t>(n_ + 1) * sizeof(double));
    ob_ = 1;
  }
}

void WaveSolver::couple_sublattices() {
  kernels::checkerboard(n_, A(), qa_.data() + 1);
  kernels::checkerboard(n_, B(), qb_.data() + 1);
  for (int k : c_->section_ends) qa_[k + 1] = qb_[k + 1] = 0.0;
  kernels::uncheck(n_, A(), qa_.data() + 1, 0.25 * kSublatticeCoupling);
  kernels::uncheck(n_, B(), qb_.data() + 1, 0.25 * kSublatticeCoupling);
}

void WaveSolver::apply_junctions(double beta_injection) {
  for (const WaveCoefficients::Joint& j : c_->joints) {
    double* a = A();
    double* b = B();
    const JunctionOut o = junction(j.Z, a[j.above], b[j.below]);
    b[j.above] = o.beta_a + beta_injection;
    a[j.below] = o.alpha_b;
  }
}

void WaveSolver::omega_profile(double* out) const {
  Eigen::Map<Eigen::ArrayXd>(out, n_) = 0.5 * (alpha() + beta());
}
void WaveSolver::tau_profile(double* out) const {
  Eigen::Map<Eigen::ArrayXd>(out, n_) = 0.5 * c_->zeta * (alpha() - beta());
}

}  // namespace drillcpp
