// The distributed torsional wave model in Riemann invariants on the
// characteristic grid (dx_i = c_eff,i dt): each step applies the source
// (viscous damping and Coulomb side friction) at every node, then moves alpha
// one node down and beta one node up, exactly, and fills the junctions; every
// kSublatticeStride steps, before the source, it damps the two-cell zigzag
// that would let the two interleaved sub-lattices drift apart.
// The top and bit boundaries belong to the caller (cpp/boundary.hpp), so the
// simulator and the observer share this code. No allocation after construction.
//
// Model and data: WaveCoefficients are the string's per-node constants on its
// grid (impedance, inertia, contact radius, node weight, junctions), built
// once and immutable (part of the Model, cpp/model.hpp); a WaveSolver is one
// run's state on them (alpha, beta, the friction capacity for the current
// normal force) and shares them, read-only, with every other solver on the
// same model.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "geometry.hpp"

namespace drillcpp {

// Sub-lattice coupling (couple_sublattices, docs/NUMERICS.md): every
// kSublatticeStride steps the two-cell (checkerboard) component of alpha and
// beta is damped by the factor 1 - kSublatticeCoupling.
inline constexpr double kSublatticeCoupling = 0.5;
inline constexpr int kSublatticeStride = 16;

// Per-node constants of the scheme. Immutable after construction.
struct WaveCoefficients {
  WaveCoefficients() = default;
  WaveCoefficients(const std::vector<Section>& sections, const Grid& grid, double viscous_damping, double omega_c);
  Eigen::Index nodes = 0;
  double visc_factor = 1.0, omega_c = 0.0;  // exp(-k_t dt) per step; the stick threshold
  // Per node: impedance zeta, dt / (inertia per length), contact radius r_o,
  // and the trapezoid weight (dx, half at each section end).
  Eigen::ArrayXd zeta, inv_inertia_dt, r_o, weight;
  // The nodes where the checkerboard component is held at 0: the two at each
  // end of every section (couple_sublattices).
  std::vector<int> section_ends;
  struct Joint { int above, below; double Z; };
  std::vector<Joint> joints;
};

class WaveSolver {
 public:
  WaveSolver() = default;
  // A solver on shared coefficients (a Model's).
  explicit WaveSolver(std::shared_ptr<const WaveCoefficients> coefficients);
  // A solver with coefficients of its own.
  WaveSolver(const std::vector<Section>& sections, const Grid& grid, double viscous_damping, double omega_c);

  // A solver on nodes [lo, lo + len) of this one's grid, with its own copy of
  // those coefficients (the joints and section ends inside the range), for
  // the observer's windows (docs/OBSERVER.md "Latency: two windows"). Its
  // first and last nodes are open: what arrives there from outside is
  // stale, so only nodes far enough from an open end are exact after a
  // number of steps (one node per step, three per sub-lattice coupling).
  // Allocates; build once.
  WaveSolver window(Eigen::Index lo, Eigen::Index len) const;
  // This window's state from `full`, the solver it was cut from at `lo`:
  // alpha, beta, friction capacity and the coupling's phase. No allocation.
  void load_window(const WaveSolver& full, Eigen::Index lo);

  // Static friction capacity per node from the normal force F_N (N/m):
  // the velocity change mu * cap_k that friction mu r_o F_N can cause in one step.
  void set_normal_force(const Eigen::ArrayXd& fn);
  void reset();  // rest: omega = tau = 0
  // int r_o F_N dx over the nodes turning slower than omega_c (N m per unit mu).
  double contact_at_rest(double omega_c) const;
  // The wave energy on the grid, sum of weight * (inertia / 4) (alpha^2 + beta^2)
  // with the grid's inertia per length zeta / c_eff (for the axial waves
  // rho A v^2 / 2 + F^2 / (2 E A) per metre); dt is the grid's step.
  double energy(double dt) const;

  // Source step, exact transport, junction conditions. After it, alpha at the
  // top node and beta at the bit node are stale until the caller's boundary
  // conditions set them. `junction_injection` is added to every outgoing beta
  // above a junction (observer gain P1 e); the simulator passes 0.
  // The source acts on nodes [lo, hi) only (hi < 0: to the last node): a
  // window skips the nodes its open end has already made stale.
  void source_and_transport(double mu_s, double mu_k, double junction_injection = 0.0, Eigen::Index lo = 0,
                            Eigen::Index hi = -1);

  double beta_top() const { return B()[0]; }
  void set_alpha_top(double a) { A()[0] = a; }
  double alpha_bit() const { return A()[n_ - 1]; }
  void set_beta_bit(double b) { B()[n_ - 1] = b; }

  int nodes() const { return static_cast<int>(n_); }
  double zeta_top() const { return c_->zeta[0]; }
  double zeta_bit() const { return c_->zeta[n_ - 1]; }
  const Eigen::ArrayXd& zeta_profile() const { return c_->zeta; }
  using ConstView = Eigen::Map<const Eigen::ArrayXd>;
  using View = Eigen::Map<Eigen::ArrayXd>;
  ConstView alpha() const { return ConstView(A(), n_); }
  ConstView beta() const { return ConstView(B(), n_); }
  // Writes omega or tau at every node into caller memory of nodes() doubles.
  void omega_profile(double* out) const;
  void tau_profile(double* out) const;
  // Direct state access (tests).
  View alpha_mut() { return View(A(), n_); }
  View beta_mut() { return View(B(), n_); }
  // Every node's speed omega and torque tau (each a scalar or nodes() values,
  // an Eigen array or expression): alpha = omega + tau/zeta, beta = omega -
  // tau/zeta. No temporaries, no allocation.
  template <class W, class T>
  void set_state(const W& omega, const T& tau) {
    alpha_mut() = omega + tau / zeta_profile();
    beta_mut() = omega - tau / zeta_profile();
  }
  // The run state for a checkpoint (cpp/checkpoint.hpp): alpha, beta and the
  // coupling's phase; the friction capacity follows from the normal force.
  // Each invariant is written as n + 1 values, its nodes and the slot the
  // transport wrote last beyond them (alpha after the bit, beta above the
  // top), the layout of format 1; where in its buffer it sits is not state.
  template <class Ar>
  void serialize(Ar& a) {
    a.io(View(A(), n_ + 1));
    a.io(View(B() - 1, n_ + 1));
    a.io_in(coupling_phase_, 0, kSublatticeStride - 1, "coupling_phase_");
  }

 private:
  void apply_junctions(double beta_injection);
  void couple_sublattices();  // the checkerboard components qa_, qb_
  std::shared_ptr<const WaveCoefficients> c_;
  Eigen::Index n_ = 0;
  // Transport in place (docs/NUMERICS.md "Memory layout"): node k of alpha
  // is a_[oa_ + k] and of beta b_[ob_ + k]. A step adds the source to both
  // where they are and then moves the origins, alpha's down one slot and
  // beta's up one, which is the exact shift of the characteristic grid
  // without copying. Each buffer has kDrift spare slots the origin moves
  // through; when they are used up, recentre() moves the n + 1 values back
  // (one copy every kDrift steps). Two arrays in the step instead of four
  // keep the step's working set in L1 on long grids.
  static constexpr Eigen::Index kDrift = 64;
  double* A() { return a_.data() + oa_; }
  const double* A() const { return a_.data() + oa_; }
  double* B() { return b_.data() + ob_; }
  const double* B() const { return b_.data() + ob_; }
  void recentre();
  Eigen::ArrayXd a_, b_;
  Eigen::Index oa_ = kDrift, ob_ = 1;
  // Checkerboard component of alpha and beta (n+2 values: node k is q[k + 1],
  // the pads are always 0).
  Eigen::ArrayXd qa_, qb_;
  int coupling_phase_ = 0;  // steps since the last coupling
  // Per node, from the normal force (set_normal_force): the friction
  // capacity r_o F_N dt / inertia and the contact r_o F_N times the node weight.
  Eigen::ArrayXd cap_, contact_;
};

}  // namespace drillcpp
