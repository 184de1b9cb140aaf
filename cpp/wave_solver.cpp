#include "wave_solver.hpp"

#include <cmath>

#include "errors.hpp"
#include "junction.hpp"

namespace drillcpp {

WaveSolver::WaveSolver(const std::vector<Section>& sections, const Grid& grid, double viscous_damping,
                       double omega_c)
    : n_(grid.nodes), visc_factor_(std::exp(-viscous_damping * grid.dt)), omega_c_(omega_c) {
  a_.setZero(n_); b_.setZero(n_); a_next_.setZero(n_); b_next_.setZero(n_); d_.setZero(n_);
  cap_.setZero(n_); zeta_.resize(n_); inv_inertia_dt_.resize(n_); r_o_.resize(n_);
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const Section& s = sections[i];
    zeta_.segment(s.first_node, s.cells + 1).setConstant(s.zeta);
    inv_inertia_dt_.segment(s.first_node, s.cells + 1).setConstant(grid.dt / s.inertia_per_length());
    r_o_.segment(s.first_node, s.cells + 1).setConstant(s.r_o);
    if (i + 1 < sections.size())
      joints_.push_back({s.last_node(), sections[i + 1].first_node, sections[i + 1].zeta / s.zeta});
  }
}

void WaveSolver::set_normal_force(const Eigen::ArrayXd& fn) { cap_ = r_o_ * fn * inv_inertia_dt_; }

void WaveSolver::reset() {
  a_.setZero(); b_.setZero(); a_next_.setZero(); b_next_.setZero(); d_.setZero();
}

void WaveSolver::source_and_transport(double mu_s, double mu_k, double junction_injection) {
  const double ev = visc_factor_, wc = omega_c_;
  // Coulomb inclusion (MODEL.md §4): below omega_c friction holds the node at
  // rest up to mu_s; above it acts at mu_k but never reverses the motion.
  {
    const auto w = 0.5 * (a_ + b_);
    const auto ws = ev * w;
    const auto cap = (ws.abs() <= wc).select(mu_s * cap_, (mu_k * cap_).min(ws.abs()));
    d_ = ws - w - ws.max(-cap).min(cap);
  }
  const Eigen::Index m = n_ - 1;
  a_next_.tail(m) = a_.head(m) + d_.head(m);
  b_next_.head(m) = b_.tail(m) + d_.tail(m);
  a_.swap(a_next_);  // pointer swaps, no allocation
  b_.swap(b_next_);
  apply_junctions(junction_injection);
}

void WaveSolver::apply_junctions(double beta_injection) {
  for (const Joint& j : joints_) {
    const JunctionOut o = junction(j.Z, a_[j.above], b_[j.below]);
    b_[j.above] = o.beta_a + beta_injection;
    a_[j.below] = o.alpha_b;
  }
}

void WaveSolver::omega_profile(double* out) const {
  Eigen::Map<Eigen::ArrayXd>(out, n_) = 0.5 * (a_ + b_);
}
void WaveSolver::tau_profile(double* out) const {
  Eigen::Map<Eigen::ArrayXd>(out, n_) = 0.5 * zeta_ * (a_ - b_);
}

}  // namespace drillcpp
