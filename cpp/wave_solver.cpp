#include "wave_solver.hpp"

#include <cmath>

#include "errors.hpp"
#include "junction.hpp"

namespace drillcpp {

WaveSolver::WaveSolver(const std::vector<Section>& sections, const Grid& grid, double viscous_damping,
                       double omega_c)
    : n_(grid.nodes), visc_factor_(std::exp(-viscous_damping * grid.dt)), omega_c_(omega_c) {
  a_.setZero(n_ + 1); b_.setZero(n_ + 1); a_next_.setZero(n_ + 1); b_next_.setZero(n_ + 1);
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
  a_.setZero(); b_.setZero(); a_next_.setZero(); b_next_.setZero();
}

void WaveSolver::source_and_transport(double mu_s, double mu_k, double junction_injection) {
  // Coulomb inclusion (MODEL.md §4): below omega_c friction holds the node at
  // rest up to mu_s; above it acts at mu_k but never reverses the motion.
  // One fused loop over the Eigen storage (the compiler vectorizes it; the
  // library is built with -fno-trapping-math, not -ffast-math, so NaN
  // semantics are kept). Node k feeds alpha at k+1 and beta at k-1.
  const double ev = visc_factor_, wc = omega_c_;
  const Eigen::Index n = n_;
  const double* __restrict A = a_.data();
  const double* __restrict B = b_.data() + 1;
  const double* __restrict C = cap_.data();
  double* __restrict A2 = a_next_.data();
  double* __restrict B2 = b_next_.data();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w = 0.5 * (A[k] + B[k]);
    const double ws = ev * w;
    const double aw = std::abs(ws);
    const double cs = mu_s * C[k];
    const double km = mu_k * C[k];
    const double ck = km < aw ? km : aw;
    const double cap = aw <= wc ? cs : ck;
    const double lo = ws > -cap ? ws : -cap;
    const double d = ws - w - (lo < cap ? lo : cap);
    A2[k + 1] = A[k] + d;
    B2[k] = B[k] + d;
  }
  a_.swap(a_next_);  // pointer swaps, no allocation
  b_.swap(b_next_);
  apply_junctions(junction_injection);
}

void WaveSolver::apply_junctions(double beta_injection) {
  for (const Joint& j : joints_) {
    const JunctionOut o = junction(j.Z, a_[j.above], b_[j.below + 1]);
    b_[j.above + 1] = o.beta_a + beta_injection;
    a_[j.below] = o.alpha_b;
  }
}

void WaveSolver::omega_profile(double* out) const {
  Eigen::Map<Eigen::ArrayXd>(out, n_) = 0.5 * (alpha() + beta());
}
void WaveSolver::tau_profile(double* out) const {
  Eigen::Map<Eigen::ArrayXd>(out, n_) = 0.5 * zeta_ * (alpha() - beta());
}

}  // namespace drillcpp
