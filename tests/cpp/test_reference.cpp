// The library's core against independent pieces:
//  - bench/c_reference.c, the hand-written C transport loop (both builds: baseline
//    and run-time dispatched), against WaveSolver::source_and_transport on random
//    states that exercise every friction branch (static hold, kinetic slide, stop);
//  - the wave solver's per-node contact weights against the closed form
//    int r_o F_N dx = sum_i r_o,i g A_i rho_i sin(inc) L_i of a uniformly inclined
//    string (trapezoid weights: half at the ends of every section).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <random>
#include <vector>

#include "c_reference.h"
#include "observer.hpp"
#include "simulator.hpp"
#include "wave_solver.hpp"

#include "require.hpp"

using namespace drillcpp;

static CaseSpec inclined_case(double inc_deg, int cells) {
  const double deg = M_PI / 180;
  CaseSpec c;
  // Three sections with different area, density and contact radius.
  c.sections = {SectionSpec{"dp", 1200, 0.127, 0.1086, 79.3e9, 7850, 0.0841, 0, 0},
                SectionSpec{"hwdp", 300, 0.127, 0.0762, 79.3e9, 7850, 0, 0, 0},
                SectionSpec{"dc", 150, 0.1715, 0.0714, 79.3e9, 8100, 0.09, 0, 0}};
  c.survey_md = {0, 3000};
  c.survey_inc = {inc_deg * deg, inc_deg * deg};
  c.survey_azi = {0, 0};
  c.normal_force = NormalForceModel::WeightOnly;
  c.mu_static = 0.4;
  c.mu_kinetic = 0.3;
  c.viscous_damping = 0.05;
  c.grid = GridRequest{cells, 0, 0.01};
  return c;
}

// Closed form of int r_o F_N dx with F_N = g A rho sin(inc) (weight-only, straight hole).
static double contact_closed_form(const CaseSpec& c, double inc_deg) {
  double sum = 0;
  for (const SectionSpec& s : c.sections) {
    const double A = M_PI * (s.od * s.od - s.id * s.id) / 4;
    const double ro = s.contact_radius > 0 ? s.contact_radius : s.od / 2;
    sum += ro * c.gravity * A * s.density * std::sin(inc_deg * M_PI / 180) * s.length;
  }
  return sum;
}

static void contact_weights() {
  for (int cells : {7, 40, 333}) {
    for (double inc : {30.0, 90.0}) {
      const CaseSpec spec = inclined_case(inc, cells);
      Model m = build_model(spec);
      WaveSolver ws(m.sections, m.grid, spec.viscous_damping, spec.omega_c);
      ws.set_normal_force(m.nf.force());
      const double exact = contact_closed_form(spec, inc);
      // At rest every node is held: the whole contact, trapezoid weights.
      const double held = ws.contact_at_rest(spec.omega_c);
      REQUIRE(std::abs(held - exact) <= 1e-12 * exact);
      REQUIRE(std::abs(contact_torque(m.sections, m.nf.force()).torque - exact) <= 1e-12 * exact);
      // Spinning above omega_c everywhere: nothing is held.
      ws.alpha_mut().setConstant(1.0);
      ws.beta_mut().setConstant(1.0);
      REQUIRE(ws.contact_at_rest(spec.omega_c) == 0.0);
      // Some nodes at rest (every third, the last ones, and one exactly at
      // omega_c, which counts as held): the sum over those nodes alone, node
      // by node here against the core's vectorised kernel.
      const int n = ws.nodes();
      double some = 0;
      Eigen::ArrayXd fn = m.nf.force();
      for (int k = 0; k < n; ++k) {
        const bool rest = k % 3 == 0 || k >= n - 2 || k == 1;
        const double w = k == 1 ? spec.omega_c : rest ? -0.5 * spec.omega_c : 3.0 * spec.omega_c;
        const double t = k == 1 ? 0.0 : 0.25 * k;  // tau != 0: the test is on omega = (alpha + beta) / 2 alone
        ws.alpha_mut()[k] = w + t;
        ws.beta_mut()[k] = w - t;
        for (const Section& sec : m.sections)  // trapezoid weight: half at each section end
          if (rest && k >= sec.first_node && k <= sec.last_node())
            some += sec.r_o * fn[k] * (k == sec.first_node || k == sec.last_node() ? 0.5 : 1.0) * sec.dx;
      }
      REQUIRE(std::abs(ws.contact_at_rest(spec.omega_c) - some) <= 1e-12 * exact);
      REQUIRE(ws.contact_at_rest(spec.omega_c) < 0.5 * exact);
    }
  }
}

static void c_reference_kernel() {
  const CaseSpec spec = inclined_case(60, 300);
  Model m = build_model(spec);
  const Section& s = m.sections[0];
  // One section alone: no junctions, so every interior node is the kernel's output.
  std::vector<Section> one{s};
  one[0].first_node = 0;
  Grid g = m.grid;
  g.nodes = s.cells + 1;
  const int n = g.nodes;
  WaveSolver ws(one, g, spec.viscous_damping, spec.omega_c);
  const double ev = std::exp(-spec.viscous_damping * g.dt);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> A(n + 1), B(n), C(n), A2(n + 1), B2(n + 1), fnv(n);
  long branches[3] = {0, 0, 0};  // static, kinetic slide, stopped by kinetic friction
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Friction capacity up to 1 rad/s per step and speeds within +-0.6 rad/s
    // around omega_c = 0.1: all branches occur.
    const double scale = u(rng) * 1.0 * (s.zeta / s.c_eff) / (g.dt * s.r_o);
    // One step after reset(): the sub-lattice coupling (every kSublatticeStride
    // steps, not in the C reference) does not act; tests/test_references.py
    // checks it against bench/numpy_ref.py.
    ws.reset();
    Eigen::ArrayXd fn(n);
    for (int k = 0; k < n; ++k) fn[k] = scale * u(rng);
    ws.set_normal_force(fn);
    const double inv_inertia_dt = g.dt / s.inertia_per_length();
    for (int k = 0; k < n; ++k) {
      const double w = 0.6 * (2 * u(rng) - 1), tz = 0.3 * (2 * u(rng) - 1);
      A[k] = w + tz;
      B[k] = w - tz;
      C[k] = s.r_o * fn[k] * inv_inertia_dt;  // the capacity as the solver defines it
      ws.alpha_mut()[k] = A[k];
      ws.beta_mut()[k] = B[k];
      const double ws_k = ev * w, cap_k = spec.mu_kinetic * C[k];
      ++branches[std::abs(ws_k) <= spec.omega_c ? 0 : (std::abs(ws_k) > cap_k ? 1 : 2)];
    }
    const bool dispatched = trial % 2;
    (dispatched ? cref_step_dispatch : cref_step)(n, A.data(), B.data(), C.data(), A2.data(), B2.data(), ev,
                                                  spec.omega_c, spec.mu_static, spec.mu_kinetic);
    ws.source_and_transport(spec.mu_static, spec.mu_kinetic);
    // alpha at node k comes from node k-1 (k >= 1); beta at node j from node j+1
    // (j <= n-2, held in B2[j+1]). The top alpha and the bit beta belong to the boundaries.
    for (int k = 1; k < n; ++k) worst = std::max(worst, std::abs(ws.alpha()[k] - A2[k]));
    for (int j = 0; j + 1 < n; ++j) worst = std::max(worst, std::abs(ws.beta()[j] - B2[j + 1]));
  }
  std::printf("c_reference: max |library - C reference| = %g over 200 random steps; "
              "static holds %ld, kinetic slides %ld, kinetic stops %ld\n",
              worst, branches[0], branches[1], branches[2]);
  REQUIRE(worst <= 1e-15);  // same operations in the same order: round-off at most
  REQUIRE(branches[0] > 1000 && branches[1] > 1000 && branches[2] > 1000);
}

// The sub-lattice coupling (WaveSolver::couple_sublattices, docs/NUMERICS.md)
// on a lossless section (no friction, no damping): a smooth bump is
// transported bit for bit through a coupling step; a zigzag on top of it is
// halved there, and the sums of alpha and beta (momentum, twist) are kept.
static void sublattice_coupling() {
  CaseSpec spec = inclined_case(60, 300);
  spec.viscous_damping = 0;
  Model m = build_model(spec);
  std::vector<Section> one{m.sections[0]};
  one[0].first_node = 0;
  Grid g = m.grid;
  g.nodes = one[0].cells + 1;
  const int n = g.nodes;
  for (double zig : {0.0, 0.1}) {
    WaveSolver ws(one, g, 0.0, spec.omega_c);
    ws.set_normal_force(Eigen::ArrayXd::Zero(n));
    std::vector<double> a0(n, 0.0), b0(n, 0.0), smooth(n, 0.0);
    for (int k = 100; k <= 200; ++k) {  // bump of 100 cells, wave of 25 cells inside
      const double env = std::pow(std::sin(M_PI * (k - 100) / 100.0), 2);
      smooth[k] = env * std::sin(2 * M_PI * k / 25.0);
      const double z = (k >= 120 && k <= 180) ? ((k % 2) ? zig : -zig) : 0.0;
      a0[k] = smooth[k] + z;
      b0[k] = 0.5 * smooth[k] - z;
    }
    for (int k = 0; k < n; ++k) { ws.alpha_mut()[k] = a0[k]; ws.beta_mut()[k] = b0[k]; }
    const double sa = ws.alpha().sum(), sb = ws.beta().sum();
    for (int s = 0; s < kSublatticeStride; ++s) {  // the coupling acts at the start of the last step
      ws.source_and_transport(0.0, 0.0);
      ws.set_alpha_top(0.0);
      ws.set_beta_bit(0.0);
    }
    REQUIRE(std::abs(ws.alpha().sum() - sa) <= 1e-12 && std::abs(ws.beta().sum() - sb) <= 1e-12);
    const int d = kSublatticeStride;  // alpha moved d nodes down, beta d nodes up
    double worst_smooth = 0, zig_lo = 1e9, zig_hi = 0;
    for (int k = 100; k <= 200; ++k) {
      const double ea = ws.alpha()[k + d] - smooth[k], eb = ws.beta()[k - d] - 0.5 * smooth[k];
      if (zig == 0.0) {
        worst_smooth = std::max({worst_smooth, std::abs(ea), std::abs(eb)});
      } else if (k >= 125 && k <= 175) {
        zig_lo = std::min({zig_lo, std::abs(ea), std::abs(eb)});
        zig_hi = std::max({zig_hi, std::abs(ea), std::abs(eb)});
      }
    }
    if (zig == 0.0) {
      REQUIRE(worst_smooth == 0.0);  // exact: the detector finds no zigzag
    } else {
      std::printf("sublattice coupling: zigzag 0.1 -> %.4f .. %.4f after one coupling\n", zig_lo, zig_hi);
      REQUIRE(zig_lo > 0.04 && zig_hi < 0.06);  // halved (kSublatticeCoupling = 0.5)
    }
  }
}

// A window cut from a solver (WaveSolver::window) agrees exactly with the
// whole string, step after step, on the nodes the front from its open end
// has not reached (one node a step, three per sub-lattice coupling), and
// not beyond: the margin the observer's deferred update relies on.
static void window_exactness() {
  CaseSpec spec = inclined_case(60, 900);
  // Short sections at both ends: junctions inside both windows, each lets
  // the front jump one node further once.
  // (in the front's path: 50 and 30 nodes from the ends of 80-node windows)
  spec.sections.insert(spec.sections.begin(), SectionSpec{"sub", 50, 0.16, 0.09, 79.3e9, 7850, 0, 0, 0});
  spec.sections.push_back(SectionSpec{"mwd", 20, 0.18, 0.08, 79.3e9, 7850, 0, 0, 0});
  spec.sections.push_back(SectionSpec{"motor", 30, 0.17, 0.06, 79.3e9, 7850, 0, 0, 0});
  spec.grid = GridRequest{0, 1.0, 0.01};
  Model m = build_model(spec);
  WaveSolver full(m.sections, m.grid, spec.viscous_damping, spec.omega_c);
  full.set_normal_force(m.nf.force());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = full.nodes(), steps = 40, len = 80;
  for (int k = 0; k < n; ++k) {  // moving, some nodes near rest
    full.alpha_mut()[k] = 3.0 + u(rng) + (k % 7 == 0 ? -3.0 : 0.0);
    full.beta_mut()[k] = 3.0 + u(rng) + (k % 7 == 0 ? -3.0 : 0.0);
  }
  for (int pre = 0; pre < 9; ++pre) full.source_and_transport(0.4, 0.3);  // a coupling falls inside the steps
  WaveSolver top = full.window(0, len), bit = full.window(n - len, len);
  int joints = 0;  // inside either window (at most)
  {
    int jt = 0, jb = 0;
    for (const WaveCoefficients::Joint& j : m.wave.joints) jt += j.below < len, jb += j.above >= n - len;
    joints = std::max(jt, jb);
  }
  REQUIRE(joints >= 2);
  int couplings = 0;
  for (int s = 1; s <= steps; ++s) {
    const double mu_s = 0.4 + 0.01 * u(rng), mu_k = 0.3 + 0.01 * u(rng), inj = 0.05 * u(rng);
    if ((s + 9) % kSublatticeStride == 0) ++couplings;
    full.source_and_transport(mu_s, mu_k, inj);
    top.source_and_transport(mu_s, mu_k, inj);
    bit.source_and_transport(mu_s, mu_k, inj);
    const double a0 = 2.0 - full.beta_top(), bn = full.alpha_bit() - 0.1;  // any boundary, the same for both
    full.set_alpha_top(a0), top.set_alpha_top(a0);
    full.set_beta_bit(bn), bit.set_beta_bit(bn);
    const int exact = len - s - 3 * couplings - joints;  // [0, exact) of the top window, the last `exact` of the bit's
    for (int k = 0; k < exact; ++k) {
      REQUIRE(top.alpha()[k] == full.alpha()[k] && top.beta()[k] == full.beta()[k]);
      REQUIRE(bit.alpha()[len - 1 - k] == full.alpha()[n - 1 - k] && bit.beta()[len - 1 - k] == full.beta()[n - 1 - k]);
    }
  }
  REQUIRE(couplings >= 2);
  // Beyond the front the window is stale: the open end does differ.
  REQUIRE(top.beta()[len - 2] != full.beta()[len - 2]);
  REQUIRE(bit.alpha()[1] != full.alpha()[n - len + 1]);
}

// The observer's deferred update (Observer::update(..., defer = true)):
// identical rows and state to the whole-string update, on a grid with a
// junction inside each window; it really defers (deferred_pending) on a
// nominal sample, not after a gap longer than the windows are exact for,
// and not on a grid too short for two windows.
static void deferred_observer() {
  CaseSpec spec = inclined_case(60, 400);
  // Short sections at both ends, as a real top sub and BHA have: several
  // junctions inside each window (each lets a value jump one node further
  // in a step, which the windows' margins must count).
  spec.sections = {SectionSpec{"saver sub", 6, 0.16, 0.09, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"top", 9, 0.14, 0.1086, 79.3e9, 7850, 0.0841, 0, 0},
                   SectionSpec{"dp", 1400, 0.127, 0.1086, 79.3e9, 7850, 0.0841, 0, 0},
                   SectionSpec{"hwdp", 9, 0.127, 0.0762, 79.3e9, 7850, 0.0841, 0, 0},
                   SectionSpec{"jar", 7, 0.165, 0.07, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"dc", 9, 0.1715, 0.0714, 79.3e9, 8100, 0.09, 0, 0},
                   SectionSpec{"mwd", 8, 0.18, 0.08, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"stab", 3, 0.2, 0.07, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"sub", 4, 0.16, 0.07, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"stab2", 3, 0.21, 0.07, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"sub2", 4, 0.15, 0.06, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"x1", 2, 0.19, 0.07, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"x2", 2, 0.14, 0.07, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"x3", 2, 0.2, 0.06, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"x4", 2, 0.15, 0.07, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"x5", 2, 0.21, 0.06, 79.3e9, 7850, 0, 0, 0},
                   SectionSpec{"motor", 10, 0.17, 0.06, 79.3e9, 7850, 0, 0, 0}};
  spec.grid = GridRequest{0, 1.0, 0.01};
  ObserverParams p;
  p.junction_gain = 0.2;  // the output injection at the junctions (0 by default), which prepare replays too
  Observer whole(spec, p), deferred(spec, p);
  double m[kMeasColumns], ew[kEstColumns], ed[kEstColumns];
  double t = 0;
  int pending = 0;
  for (int i = 0; i < 1500; ++i) {
    t += i == 700 ? 0.2 : 0.01;  // a gap: more steps than a window is exact for
    const double w = 6.0 + 0.8 * std::sin(2.1 * t) + (i > 1000 ? 2.0 * std::sin(9.0 * t) : 0.0);
    const double tau = 9000 + 1500 * std::sin(1.3 * t);
    const double row[kMeasColumns] = {t, i % 97 == 5 ? NAN : w, tau, NAN, NAN, NAN, NAN, NAN};
    std::copy(row, row + kMeasColumns, m);
    whole.update(m, ew, false);
    std::copy(row, row + kMeasColumns, m);
    deferred.update(m, ed, true);
    if (deferred.deferred_pending()) ++pending;
    REQUIRE(!(i == 700 && deferred.deferred_pending()));
    for (int k = 0; k < kEstColumns; ++k) REQUIRE(std::memcmp(&ew[k], &ed[k], sizeof(double)) == 0);
    if (i % 3 == 0) deferred.prepare();
    if (i % 3 == 0) REQUIRE(!deferred.deferred_pending());
  }
  std::printf("deferred observer: %d of 1500 updates deferred, rows identical\n", pending);
  REQUIRE(pending >= 1400);
  // Soft-string contact and a WOB that changes it: on bottom at slow speed
  // (the bit sticks), then off bottom at once, where the static-friction law
  // runs with the contact at rest of the new normal force.
  CaseSpec soft = inclined_case(60, 400);
  soft.grid = GridRequest{0, 1.0, 0.01};
  soft.normal_force = NormalForceModel::SoftString;
  soft.mud_density = 1200;
  Observer ws(soft, p), ds(soft, p);
  int mu_s_moves = 0;
  double last_mu_s = NAN;
  t = 0;
  for (int i = 0; i < 2400; ++i) {
    t += 0.01;
    const bool on = (i / 400) % 2 == 1;  // off, on, off, on, off, on
    const double w = 1.2 + 1.1 * std::sin(1.7 * t);
    const double row[kMeasColumns] = {t, w, 6000 + 2500 * std::sin(1.1 * t), on ? 0.004 : 0.0, NAN, NAN,
                                      on ? 30e3 + 15e3 * std::sin(0.9 * t) : 0.0, on ? 1.0 : 0.0};
    std::copy(row, row + kMeasColumns, m);
    ws.update(m, ew, false);
    std::copy(row, row + kMeasColumns, m);
    ds.update(m, ed, true);
    if (i % 2) ds.prepare();
    for (int k = 0; k < kEstColumns; ++k) REQUIRE(std::memcmp(&ew[k], &ed[k], sizeof(double)) == 0);
    if (ew[kEstMuExcited] == 2.0 && ew[kEstMuS] != last_mu_s) ++mu_s_moves;
    last_mu_s = ew[kEstMuS];
  }
  std::printf("deferred observer, soft string: mu_s adapted on %d rows, rows identical\n", mu_s_moves);
  REQUIRE(mu_s_moves > 50);
  // Lifted off bottom from rest in a curved hole: the normal force changes
  // with the WOB in the very sample whose static-friction law needs the
  // contact at rest (the whole string): it must be the new force's, also
  // when the previous sample's prepare computed it with the old one.
  CaseSpec bend = soft;
  bend.survey_md = {0, 800, 3000};
  bend.survey_inc = {0, 0, 70 * M_PI / 180};
  bend.survey_azi = {0, 0, 0};
  ObserverParams rest = p;
  rest.start = ObsStart::Rest;
  Observer wb(bend, rest), db(bend, rest);
  for (int i = 0; i <= 36; ++i) {  // on bottom, the top turning up, lifted off before the wave reaches the bit
    const double ramp = std::min(1.0, i / 30.0);
    const bool on = i < 36;
    const double row[kMeasColumns] = {0.01 * i, 0.9 * ramp, 1500 * ramp, 0.0, NAN, NAN, on ? 80e3 : 0.0, on ? 1.0 : 0.0};
    std::copy(row, row + kMeasColumns, m);
    wb.update(m, ew, false);
    std::copy(row, row + kMeasColumns, m);
    db.update(m, ed, true);
    db.prepare();
    for (int k = 0; k < kEstColumns; ++k) REQUIRE(std::memcmp(&ew[k], &ed[k], sizeof(double)) == 0);
  }
  std::printf("lift-off: phase %g mu_excited %g mu_s %.12g flags %g\n", ew[kEstPhase], ew[kEstMuExcited], ew[kEstMuS], ew[kEstFlags]);
  REQUIRE(ew[kEstMuExcited] == 2.0 && ew[kEstMuS] != p.mu_static);  // the static law ran on the last row
  deferred.prepare();
  for (int k = 0; k < whole.solver().nodes(); ++k)
    REQUIRE(whole.solver().alpha()[k] == deferred.solver().alpha()[k] &&
            whole.solver().beta()[k] == deferred.solver().beta()[k]);
  // A grid too short for two windows: every update does the whole string.
  CaseSpec small = inclined_case(60, 60);
  small.grid = GridRequest{60, 0, 0.5};  // 2 windows of a sample of steps would cover it
  Observer o(small, p);
  const double row[kMeasColumns] = {0.5, 6.0, 9000, NAN, NAN, NAN, NAN, NAN};
  std::copy(row, row + kMeasColumns, m);
  o.update(m, ed, true);
  REQUIRE(!o.deferred_pending());
}

int main() {
  window_exactness();
  deferred_observer();
  sublattice_coupling();
  contact_weights();
  c_reference_kernel();
  std::printf("reference checks passed\n");
  return 0;
}
