#!/usr/bin/env python3
"""Mutation testing of the drillcpp core: does the test suite notice single-line mistakes?

Each mutant below replaces one exact piece of text (unique in its file) by a
plausible mistake. For each: apply it, rebuild the library and the C++ tests in
a separate build directory (build/mut, configured with -Dpython=false), run the
C++ tests (meson test --suite cpp) and then pytest -x against that library
(DRILLCPP_LIBRARY / DRILLCPP_HEADER), and restore the file (always: try/finally,
also on Ctrl-C or SIGTERM). A mutant is killed when any test fails, survives
when all pass. A mutant whose anchor text is missing or not unique is an ERROR,
so a refactor of the core shows up here instead of silently shrinking the list.

    .venv/bin/python tests/mutate.py            # all mutants, score table at the end
    .venv/bin/python tests/mutate.py --list
    .venv/bin/python tests/mutate.py --only 3 --only 7
    .venv/bin/python tests/mutate.py --timeout 300 --build-dir build/mut
    .venv/bin/python tests/mutate.py --only 70 --skip-test reference   # a meson test known to fail left out
    .venv/bin/python tests/mutate.py --only 70 --pytest tests/test_guards.py   # does this file kill it?
    .venv/bin/python tests/mutate.py --only 70 --ignore tests/test_guards.py   # does the rest of the suite?

Run it from a checkout nobody else is editing (it rewrites files in cpp/ while
it runs). Exit status: 0 when every mutant is killed, 1 otherwise.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Mutant:
    file: str      # relative to the repository root
    original: str  # exact text, unique in the file
    mutated: str
    what: str
    # Not empty: why the mutant computes what the original does (for every
    # finite input): left out of the default run, run with --only, and its
    # survival is the expected result (reported "equivalent"), not a gap.
    equivalent: str = ""


MUTANTS = [
    # -- the seven the physics tests were written for
    Mutant("cpp/kernels.cpp", "const double d = ws - w - (lo < cap ? lo : cap);",
           "const double d = ws - w - (aw <= wc ? (lo < cap ? lo : cap) : (ws > 0 ? km : -km));",
           "kinetic friction applied in full: can reverse a node"),
    Mutant("cpp/wave_solver.cpp", "weight[s.first_node] = weight[s.last_node()] = 0.5 * s.dx;",
           "weight[s.first_node] = weight[s.last_node()] = s.dx;",
           "section end nodes at full instead of half contact weight"),
    Mutant("cpp/top_drive.cpp", "tau_m_ = p_.inertia * (omega_ - old) / dt_ + tau_0_;", "tau_m_ = tau_0_;",
           "speed mode: motor torque without J_TD domega/dt"),
    Mutant("cpp/geometry.cpp", "s.cells = static_cast<int>(std::max<std::int64_t>(1, upto - prev));",
           "s.cells = static_cast<int>(std::max(1L, std::lround(s.travel_time() / dt)));",
           "make_grid: per-section instead of cumulative cell rounding"),
    Mutant("cpp/obs_laws.hpp", "if (!x.valid) recovering_steps_ = s_.recovery_steps;",
           "if (!x.valid) recovering_steps_ = 0;", "observer: no hold after a dropout"),
    Mutant("cpp/obs_input.hpp",
           "tau0 = torque_f_ - (dtm > 0 && !fresh ? s_.inertia * (omega_d_ - prev) / dtm : 0.0);",
           "tau0 = torque_f_; (void)prev;", "observer, motor-torque input: J_TD domega/dt dropped"),
    # The bit angle integrates omega with the dt given to BitEnd::step (cpp/boundary.hpp):
    # a biased dt at one call site biases that run's bit angle only.
    Mutant("cpp/simulator.cpp", "bit_.step(data_.solver, bp, rop, axial_.on_bottom, dt);",
           "bit_.step(data_.solver, bp, rop, axial_.on_bottom, 1.005 * dt);",
           "simulator: 0.5% bias in the bit angle"),
    Mutant("cpp/obs_stepper.hpp", "bit_.step(bs, bit, rop, on_bottom, dt);",
           "bit_.step(bs, bit, rop, on_bottom, 1.005 * dt);",
           "observer: 0.5% bias in the bit angle"),
    # -- more of the core
    Mutant("cpp/junction.hpp", "return {((1.0 - Z) * alpha_a + 2.0 * Z * beta_b) * inv,",
           "return {((Z - 1.0) * alpha_a + 2.0 * Z * beta_b) * inv,", "junction: reflection sign flipped"),
    Mutant("cpp/wave_solver.cpp", "visc_factor(std::exp(-viscous_damping * grid.dt))",
           "visc_factor(std::exp(-2.0 * viscous_damping * grid.dt))",
           "viscous decay at 2 k_t (the 2019 code's convention)"),
    Mutant("cpp/top_drive.cpp", "integral_ += dt_ * (sp - omega_);", "integral_ -= dt_ * (sp - omega_);",
           "PI: integral sign flipped"),
    Mutant("cpp/top_drive.cpp", "omega_ = (omega_ + h * (tau_m_ + zeta * beta0 + extra)) / (1.0 + h * zeta);",
           "omega_ = omega_ + h * (tau_m_ - zeta * (omega_ - beta0) + extra);",
           "torque mode: explicit instead of implicit top-drive step"),
    Mutant("cpp/bit.cpp", "const double w = (b + std::sqrt(disc)) / (2.0 * zeta);",
           "const double w = (b - std::sqrt(disc)) / (2.0 * zeta);", "bit law: smaller root of the quadratic"),
    Mutant("cpp/bit.cpp", "if (prev_omega > p.omega_c && forward(s)) return s;",
           "if (false && prev_omega > p.omega_c && forward(s)) return s;", "bit law: hysteresis branch removed"),
    Mutant("cpp/obs_laws.hpp", "else mu_k_ -= s_.gain_mu * dt * e;", "else mu_k_ += s_.gain_mu * dt * e;",
           "observer: mu_k adaptation sign flipped"),
    Mutant("cpp/obs_laws.hpp", "const double dlevel = -s_.gain_bit * dt * e;", "const double dlevel = s_.gain_bit * dt * e;",
           "observer: bit-rock level adaptation sign flipped"),
    Mutant("cpp/obs_laws.hpp", "mu_s_ = std::clamp(std::max(mu_s_, mu_k_), 0.0, kMuMax);",
           "mu_s_ = std::clamp(mu_s_, 0.0, kMuMax);", "observer: mu_s >= mu_k no longer enforced"),
    Mutant("cpp/survey.cpp", "const double f = wb_[k] * gperp_(k, c) + T * dt_(k, c);",
           "const double f = wb_[k] * gperp_(k, c) - T * dt_(k, c);", "soft string: tension term sign flipped"),
    Mutant("cpp/survey.cpp", "const double wb = gravity * s.A * (s.spec.density - mud_density);",
           "const double wb = gravity * s.A * s.spec.density;", "normal force: buoyancy dropped"),
    Mutant("cpp/survey.cpp",
           "t0_[k] = t0_[k + 1] + 0.5 * (md_[k + 1] - md_[k]) * (wb_[k] * cos_inc_[k] + wb_[k + 1] * cos_inc_[k + 1]);",
           "t0_[k] = t0_[k + 1] + (md_[k + 1] - md_[k]) * wb_[k + 1] * cos_inc_[k + 1];",
           "soft string: tension by the rectangle rule"),
    Mutant("cpp/survey.cpp", "const double w1 = std::sin((1 - s) * b) / sb, w2 = std::sin(s * b) / sb;",
           "const double w1 = 1 - s, w2 = s;", "survey: linear tangent blend instead of minimum curvature"),
    Mutant("cpp/model.cpp", "twist += s.dx * (torque + 0.5 * dT) / JG;", "twist += s.dx * torque / JG;",
           "static analysis: twist by the rectangle rule"),
    # -- hardening and the observer's robustness
    Mutant("cpp/capi.cpp", "for (std::size_t j = k; j < cols; ++j) dst[j] = NAN;", "(void)cols;",
           "caller columns beyond the library's left unwritten"),
    Mutant("cpp/obs_stepper.hpp", ": have_speed ? hold_top_speed(ws, omega_m)",
           ": have_speed ? hold_top_torque(ws, tau0)", "open loop holds the last torque instead of the speed"),
    Mutant("cpp/observer.cpp", "    if (run == stepper_.open_loop_cap()) {", "    if (false) {",
           "a long gap: the clock does not jump (no re-initialisation)"),
    Mutant("cpp/observer.cpp", "const double tau_bit = on_bottom ? std::max(0.0, sgn * tau0 - below) : 0.0;",
           "const double tau_bit = 0.0;", "warm start: the bit carries nothing on bottom"),
    Mutant("cpp/obs_input.hpp", "constexpr double kRestartShare = 0.5;", "constexpr double kRestartShare = 0.0;",
           "model bit threshold not tied to the measured speed"),
    Mutant("cpp/obs_health.cpp", "if (stuck_s_ > s_.lockup_time_s) f |= kFlagLockup;", "(void)stuck_s_;",
           "lock-up never detected"),
    Mutant("cpp/obs_input.cpp", "torque_neg_s_ = (judge && (w >= 0 ? tau0 : -tau0) < -0.2 * sliding)",
           "torque_neg_s_ = (judge && (w >= 0 ? -tau0 : tau0) < -0.2 * sliding)", "torque sign check inverted"),
    Mutant("cpp/wave_solver.cpp", "    couple_sublattices();", "    (void)0;",
           "sub-lattice coupling never applied"),
    Mutant("cpp/kernels.cpp", "P[k] += g4 * (Q[k - 1] + Q[k + 1] - 2.0 * Q[k]);", "P[k] -= 2.0 * g4 * Q[k];",
           "sub-lattice coupling not in flux form (does not conserve)"),
    Mutant("cpp/obs_health.cpp", "if (resid_s_ > kResidualTime) f |= kFlagResidual;", "(void)resid_s_;",
           "model mismatch (residual) never flagged"),
    # -- the parameter table and the case loader (issue 10)
    Mutant("cpp/params.cpp", "  const double si = v * r.scale;", "  const double si = v;",
           "field-unit keys (od_in, length_ft, ...) not converted to SI"),
    Mutant("cpp/params.cpp", "      if (ref.p) ref.set(ref.p, r.def * r.scale);", "      if (ref.p) ref.set(ref.p, r.def);",
           "defaults in a scaled unit (rpm, m/h) not converted to SI"),
    Mutant("cpp/params.cpp", "  if (v > hi)\n", "  if (false)\n", "upper bounds (the slips' plausibility checks) not enforced"),
    Mutant("cpp/case_loader.cpp", "    if (!fresh)\n", "    if (false)\n",
           "a value and its field-unit spelling both accepted (the last one wins)"),
    Mutant("cpp/survey_csv.cpp", 'scale[0] = names[k] == "md_ft" ? 0.3048 : 1.0;', "scale[0] = 1.0;",
           "survey md_ft read as metres"),
    # -- one owner per rule (issue 20): groups, fields, the bit size alone
    Mutant("cpp/params.cpp", "        if (r.p) r.set(r.p, unset_value(other));", "        (void)r;",
           "a C setter of a group's key leaves the other side set (a1 after the physical bit)"),
    Mutant("cpp/case_loader.cpp", '          fail(n, "[" + table + "] " + g.rule);', "          (void)n;",
           "both sides of a group (cells and cell_size_m) accepted from a file"),
    Mutant("cpp/case_spec.cpp", "  if (!std::isnan(bit.radius) && !bit.physical())", "  if (false)",
           "a simulator built from a bit radius alone (no bit law)"),
    Mutant("cpp/capi.cpp", "    if (err) keep_field(*err, e);", "    (void)0;",
           "the field of a failure not kept (drillcpp_*_errfield empty)"),
    # -- checkpoints (issue 12)
    Mutant("cpp/obs_laws.hpp", "a.io(level_pending_), ", "", "a member of the observer's state left out of its checkpoint"),
    # each piece of the observer lists its own members (issue 20; tests/cpp/test_checkpoint.cpp restores each alone)
    Mutant("cpp/obs_input.hpp", "a.io(w_avg_), ", "", "input conditioning: the 5 s mean speed left out of its checkpoint"),
    Mutant("cpp/obs_input.hpp", "a.io(dead_tmin_), ", "", "input conditioning: the dead-speed check's torque range left out"),
    Mutant("cpp/obs_health.hpp", "a.io(e_lp_), ", "", "health: the residual's low-passed error left out of its checkpoint"),
    Mutant("cpp/obs_supervisor.hpp", ", a.io(on_bottom_since_)", "", "supervisor: the time on bottom began left out"),
    Mutant("cpp/obs_stepper.hpp", "a.io(bit_.omega), ", "", "windowed stepper: the model bit's speed left out"),
    Mutant("cpp/capi.cpp", "    if (h.fingerprint != o->obs.fingerprint())\n", "    if (false)\n",
           "a checkpoint of another case accepted"),
    # -- the coupled axial-torsional bit (MODEL.md §12; tests/test_axial.py)
    Mutant("cpp/depth_of_cut.hpp",
           "const double at_j = j <= std::floor(theta_swept / h_) ? old_[bin(j)] : cur_[bin(j)];",
           "const double at_j = cur_[bin(j)];",
           "cut surface: the blade meets the current blade's trail, not the previous blade's"),
    Mutant("cpp/depth_of_cut.hpp", "cur_[b] = std::fmax(cur_[b], x_a + slope * (k * h_ - theta_a));",
           "cur_[b] = std::fmax(cur_[b], x_b);", "cut surface: no interpolation of the depth over the swept bins"),
    Mutant("cpp/depth_of_cut.hpp", "l.tc_per_d = 0.5 * p.radius * p.radius * p.specific_energy;",
           "l.tc_per_d = p.radius * p.radius * p.specific_energy;", "depth-of-cut law: T_c without the factor 1/2"),
    Mutant("cpp/bit.cpp", "const double den = Za + K * dt;", "const double den = Za;",
           "axial bit: cutting force explicit (from the previous position) instead of implicit in v_b"),
    # -- the stick-slip mitigation controllers (docs/CONTROLLERS.md)
    Mutant("cpp/top_drive.cpp", "        g = 1.0 / z_;", "        g = -1.0 / z_;",
           "impedance: torque fed back with the wrong sign"),
    Mutant("cpp/top_drive.cpp", "slow_ += dt_ * (tau0 / z_ + (filtered_ - omega_) - slow_) / t_slow_;",
           "slow_ += dt_ * ((filtered_ - omega_) - slow_) / t_slow_;",
           "impedance: slow loop without the mean torque over Z"),
    Mutant("cpp/top_drive.cpp", "(mode_omega > 0 ? 2.0 * kTwoPi / mode_omega : 10.0)",
           "(mode_omega > 0 ? kTwoPi / mode_omega : 10.0)", "impedance: slow loop tuned to one mode period"),
    Mutant("cpp/top_drive.cpp", "slow_ = tau_0_ / z_;", "slow_ = 0;",
           "impedance: engaged with a bump (slow loop from zero)"),
    Mutant("cpp/top_drive.cpp", "w_band_ = p.band_hz > 0 ? kTwoPi * p.band_hz : mode_omega;",
           "w_band_ = p.band_hz > 0 ? kTwoPi * p.band_hz : mode_omega / kTwoPi;",
           "softtorque: band-pass centred at the mode's frequency in Hz taken as rad/s"),
    Mutant("cpp/top_drive.cpp", "        s1_ = s2_ - a1_ * y;", "        s1_ = s2_ + a1_ * y;",
           "softtorque: band-pass recursion sign"),
    Mutant("cpp/simulator.cpp", "model_->sections.front().zeta, first_mode_omega", "model_->sections.back().zeta, first_mode_omega",
           "controllers tuned to the bottom section's impedance"),
    Mutant("cpp/geometry.cpp", "    T = T * c - s.zeta * W * sn;", "    T = T * c + s.zeta * W * sn;",
           "first torsional mode: transfer-matrix sign"),
    # -- [bit] formations (MODEL.md §8 "Formations"; tests/test_formation.py)
    Mutant("cpp/bit.cpp", "e.a1 = bit_a1(p.radius, f.specific_energy);", "e.a1 = bit_a1(p.radius, p.specific_energy);",
           "formations: a layer keeps the bit's own specific energy in a1"),
    # -- the in-place transport and the at-rest contact (issue 12, latency)
    Mutant("cpp/wave_solver.cpp", "    oa_ = kDrift;", "    oa_ = kDrift - 1;",
           "alpha recentred one slot off: the wave jumps a node every 64 steps"),
    Mutant("cpp/wave_solver.cpp", "std::memmove(b_.data(), b_.data() + ob_ - 1,", "std::memmove(b_.data(), b_.data() + ob_,",
           "beta recentred without its slot above the top"),
    Mutant("cpp/kernels.cpp", "for (; k < n; ++k) tail +=", "for (; k < n - 1; ++k) tail +=",
           "at-rest contact misses the last node (the kernel's tail)"),
    Mutant("cpp/kernels.cpp", "const double held = std::abs(A[k + j] + B[k + j]) <= w2", "const double held = std::abs(A[k + j] - B[k + j]) <= w2",
           "at-rest contact tested on the torque, not the speed"),
    # -- the deferred update: two windows, the rest replayed by prepare (issue 12, latency)
    Mutant("cpp/obs_stepper.hpp", "left + 3 * (left / kSublatticeStride + 1) + 2 + joints;",
           "left + 3 * (left / kSublatticeStride + 1) + 2;",
           "windows and the source's triangle forget that a junction reaches a node further"),
    Mutant("cpp/obs_stepper.hpp", "left + 3 * (left / kSublatticeStride + 1) + 2 + joints;",
           "left + 2 * (left / kSublatticeStride + 1) + 2 + joints;",
           "windows and the source's triangle count two nodes per coupling, not three"),
    Mutant("cpp/obs_stepper.cpp", "    data_.apply_wob(wob_pending_);", "    (void)wob_pending_;",
           "prepare replays the steps at the old WOB's normal force"),
    Mutant("cpp/obs_stepper.hpp", "    data_.nf.force_range(wob_pending_, lo, win_len_, fn_win_.data());",
           "    data_.nf.force_range(wob_pending_, 0, win_len_, fn_win_.data());",
           "the bit window takes the top's normal force at a new WOB"),
    Mutant("cpp/obs_stepper.cpp", "    ws.set_beta_bit(rec_bn_[s]);", "    (void)0;",
           "prepare replays the steps without the bit's boundary value"),
    Mutant("cpp/obs_stepper.cpp", "ws.source_and_transport(rec_mu_s_[s], rec_mu_k_[s], rec_inj_[s]);",
           "ws.source_and_transport(rec_mu_s_[s], rec_mu_k_[s], 0.0);",
           "prepare replays the steps without the junction injection"),
    Mutant("cpp/obs_stepper.hpp", "return defer && steps > 0 && steps <= window_steps_;",
           "return false && defer && steps > 0 && steps <= window_steps_;",
           "the live update never defers (correct but as slow as before)"),
    Mutant("cpp/obs_stepper.hpp", "    data_.solver.source_and_transport(mu_s, mu_k, injection);\n    held_fresh_ = false;",
           "    data_.solver.source_and_transport(mu_s, mu_k, injection);",
           "the contact at rest is not refreshed after whole-string steps"),
    Mutant("cpp/obs_stepper.hpp", "    wob_pending_ = wob;\n    held_fresh_ = false;", "    wob_pending_ = wob;",
           "a live update keeps the contact at rest of the old WOB's normal force"),
    # -- guards and caps (docs/TESTING.md "Guards and caps and the tests that reach them"; tests/test_guards.py)
    Mutant("cpp/obs_input.hpp", "if (absurd || (jump && spikes_ < kSpikeRun)) {", "if (absurd || jump) {",
           "spike run not capped: a lasting step is held as a spike for ever"),
    Mutant("cpp/obs_input.hpp", "  if (!std::isfinite(w) || !std::isfinite(tq)) return false;", "",
           "a dropout sample enters the spike statistics (NaN: no spike refused after it)"),
    Mutant("cpp/obs_input.hpp", "  spikes_ = 0;\n  const double a", "  const double a",
           "spike run counter never reset: only the first three spikes of a log refused"),
    Mutant("cpp/obs_laws.hpp", "const double held = std::max(x.held, kHeldFloor * s_.contact);", "const double held = x.held;",
           "mu_s gain without the floor of the at-rest share"),
    Mutant("cpp/obs_laws.hpp", "mu_k_ = std::clamp(mu_k_, 0.0, kMuMax);", "mu_k_ = std::min(mu_k_, kMuMax);",
           "mu_k may go negative"),
    Mutant("cpp/obs_laws.hpp", "!frozen_[kGroupSideFriction] && s_.contact > kMinContact) {", "!frozen_[kGroupSideFriction]) {",
           "side friction adapted without contact (vertical well)"),
    Mutant("cpp/obs_laws.cpp", "  if (a2_ == 0) a1_ = std::clamp(tau_bit / phi, 0.0, kA1Max);", "",
           "bit level: a1 does not carry the level when a2 would go negative"),
    Mutant("cpp/observer.cpp", "std::max(0.0, sgn * tau0 - below)", "(sgn * tau0 - below)",
           "warm start: a negative torque on bit when the string load exceeds the measured torque"),
    Mutant("cpp/bit.cpp", "  v = std::max(v, 0.0);", "", "bit law: a negative ROP on bottom lowers the bit torque"),
    # Every branch in contact takes v >= v_s = (s - x) / dt, so gap + v dt >= 0 up to one rounding of
    # (s - x) / dt * dt: the floor only keeps a 1e-22 m negative penetration at a landing from showing.
    Mutant("cpp/bit.cpp", "std::fmax(0.0, gap + v * dt)", "(gap + v * dt)", "axial contact: negative penetration",
           equivalent="v >= v_s in every contact branch: the penetration differs by rounding only "
                      "(tests/test_guards.py::test_depth_of_cut_and_torque_on_bit_are_never_negative)"),
    Mutant("cpp/bit.cpp", "if (disc < 0) return false;", "", "bit law: forward root taken where none exists"),
    Mutant("cpp/simulator.cpp", "if (c.contact) ab_.hole = std::fmax(ab_.hole, x_new);", "if (c.contact) ab_.hole = x_new;",
           "coupled bit: the hole bottom follows the bit back up"),
    # The issue's first mutant. Above omega_c the source is w' = ws - clamp(ws, -ck, ck); with
    # km >= |ws| both ck = |ws| and ck = km give clamp(ws) = ws, so w' = 0 bit for bit: the clamp
    # itself stops the node. The min only turns a NaN km (mu_k or F_N not finite) into a stop.
    Mutant("cpp/kernels.cpp", "const double ck = km < aw ? km : aw;", "const double ck = km;",
           "kinetic friction not capped by the node's own speed",
           equivalent="the clamp ws - clamp(ws, -km, km) already stops a node with |ws| <= km: identical for finite "
                      "inputs (tests/test_guards.py checks the step against the backward-Euler update)"),
    Mutant("cpp/obs_input.hpp", "if (absurd || (jump && spikes_ < kSpikeRun)) {", "if (jump && spikes_ < kSpikeRun) {",
           "an absurd value (1e7 N m, 1e3 rad/s) taken as data after the spike run"),
    Mutant("cpp/wave_solver.cpp", "  for (int k : c_->section_ends) qa_[k + 1] = qb_[k + 1] = 0.0;\n", "",
           "sub-lattice coupling acts at section ends (across a junction)"),
    # -- the controllers' automatic engagement (engage_s = 0, docs/CONTROLLERS.md)
    Mutant("cpp/top_drive.cpp", "return tau_f_ < (1.0 - kDetectDrop) * peak_ ||",
           "return tau_f_ <= (1.0 + kDetectDrop) * peak_ ||",
           "automatic engagement at once, before the string turns (the matched top's slow start)"),
    # -- the operating-point fit (cpp/operating_points.cpp, ABI 1.7)
    Mutant("cpp/operating_points.cpp", "if (!(drift(a.wob, a.nwob, b.wob, b.nwob, wob) <= p_.wob_drift_rel)) return;",
           "(void)drift;", "operating points: a building WOB (the wear-flat transient) taken as steady"),
    Mutant("cpp/operating_points.cpp", "const double var = L > 2 ? lack / (L - 2) : m > L ? within / (m - L) / nh : 0.0;",
           "const double var = L > 2 ? lack / L : m > L ? within / (m - L) / nh : 0.0;",
           "operating points: residual variance without the two fitted parameters' degrees of freedom"),
    Mutant("cpp/operating_points.cpp", "const double tau = st_ / n,", "const double tau = st_ / (n + 1),",
           "operating points: a window's mean torque one sample short"),
    # -- the string at depth, side friction along a log, the fit's trust (issue 19)
    Mutant("cpp/string_at_depth.cpp", "specs.front().length = bit_depth - md_top_ - below_top_;",
           "specs.front().length = bit_depth - md_top_;", "string at depth: the top section as long as the whole string"),
    Mutant("cpp/survey.cpp", "const double f0 = wb_[k - 1] * cos_inc_[k - 1] + mu_axial * force_at_tension(k - 1, pred);",
           "const double f0 = wb_[k - 1] * cos_inc_[k - 1];", "drag: the axial friction half left out of Heun's step"),
    Mutant("cpp/string_at_depth.cpp", "out.drag_per_rad_s += viscous_damping_ * s.spec.density * s.J * s.spec.length;",
           "out.drag_per_rad_s += viscous_damping_ * s.spec.density * s.A * s.spec.length;",
           "string at depth: viscous drag on the area instead of the polar moment"),
    Mutant("cpp/string_at_depth.cpp", "out.hanging = nf.top_tension(0.0, 0.0) - wob;", "out.hanging = nf.top_tension(0.0, 0.0);",
           "string at depth: the hook load not lightened by the WOB"),
    Mutant("cpp/operating_points.cpp", "f.status = f.a1 < 0 || f.a2 < 0 ? OpStatus::Unphysical : OpStatus::Ok;",
           "f.status = OpStatus::Ok;", "operating points: a negative a1 or a2 trusted"),
    Mutant("cpp/obs_split.hpp", "const double tau_bit = valid ? sgn * tau0 - string_torque(wob, mu_k, omega) : NAN;",
           "const double tau_bit = valid ? sgn * tau0 - mu_k * string_torque(wob, 1.0, 0.0) : NAN;",
           "observer split: the viscous drag left in the torque on bit"),
    Mutant("cpp/obs_laws.hpp", "(a1_excited_ && !a1_pinned_) ? std::clamp", "a1_excited_ ? std::clamp",
           "observer split: a pinned a1 still moved by the gradient law"),
    Mutant("cpp/observer.cpp", "est[kEstA2] = pinned ? held_.a2 : laws_.a2();", "est[kEstA2] = laws_.a2();",
           "observer split: the model's working a2 given out as the formation's"),
    Mutant("cpp/operating_points.cpp", "if (!(std::sqrt(var) <= p_.torque_cv_max * std::abs(tau))) {",
           "if (false) {", "operating points: stick-slip windows made points"),
    Mutant("cpp/observer.cpp", "if (split_.enabled() && (gap || !valid)) split_.sample(",
           "if (false) split_.sample(", "observer split: a dropout left inside an operating-point window"),
    Mutant("cpp/obs_friction.cpp", "mu_[static_cast<std::size_t>(count_ % kMaxWindows)] = (m - s_.drag * w) / s_.contact;",
           "mu_[static_cast<std::size_t>(count_ % kMaxWindows)] = m / s_.contact;",
           "mu_k's windows: the viscous drag counted as side friction"),
    # -- formation boundaries in the operating-point fit (ABI 1.10)
    Mutant("cpp/operating_points.cpp", "std::abs(r) > 0.5 * p_.change_rel;", "std::abs(r) > p_.change_rel;",
           "formations: no hysteresis (a run must stay beyond change_rel)"),
    Mutant("cpp/operating_points.cpp",
           "while (pend_ - 1 >= c0 && departs(pend_ - 1)) --pend_;",
           "while (false) --pend_;", "formations: no look-back (the top where the run began)"),
    Mutant("cpp/operating_points.cpp",
           "for (int k = std::max(pend_, first); pend_ >= 0 && k < newest; ++k) at(k).outlier = true;",
           "(void)newest;", "formations: a lone departing window joins the fit"),
    Mutant("cpp/operating_points.cpp", "OperatingFit f = fit_range(top_of(changes_).first,",
           "OperatingFit f = fit_range(0,", "formations: the fit mixes every formation's windows"),
    # -- the observer's string follows the depth (ABI 1.10)
    Mutant("cpp/string_at_depth.cpp", "out.sections.front().length += bit_depth - spec.initial_bit_depth();",
           "out.sections.front().length += 0.0;", "string follows the depth: the bit moved, the string not lengthened"),
    Mutant("cpp/obs_laws.cpp", "mu_s_ = old.mu_s_, mu_k_ = old.mu_k_, a1_ = old.a1_, a2_ = old.a2_;",
           "mu_s_ = old.mu_s_, a1_ = old.a1_, a2_ = old.a2_;", "string follows the depth: mu_k not carried over"),
    Mutant("cpp/observer.cpp", "  copy_run_state(old.split_, split_);\n", "",
           "string follows the depth: the operating points left behind at a connection"),
    Mutant("cpp/observer.cpp", "  supervisor_.move_bit(model_->initial_bit_depth);", "",
           "string follows the depth: the supervisor's own bit tracking left at the old string's"),
    Mutant("cpp/operating_points.cpp", "  if (!std::isfinite(top.top_hi)) top.top_hi = top.top_lo;", "",
           "formations: a first window without depths leaves the top NaN"),
]


class Interrupted(Exception):
    pass


def _sigterm(signum, frame):
    raise Interrupted(f"signal {signum}")


def apply(m: Mutant) -> tuple[str, str]:
    """(original text, mutated text) of m's file; raises ValueError if the anchor is missing or not unique."""
    path = ROOT / m.file
    text = path.read_text(encoding="utf-8")
    n = text.count(m.original)
    if n != 1:
        raise ValueError(f"anchor {'not found' if n == 0 else f'found {n} times'} in {m.file}: {m.original!r}")
    return text, text.replace(m.original, m.mutated)


def run(cmd, env=None, timeout=None):
    """Runs cmd in its own process group; returns (returncode or None on timeout, output)."""
    p = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout)
        return p.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
        return None, out
    except BaseException:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        raise


def ensure_build(build: Path) -> None:
    if not (build / "build.ninja").exists():
        rc, out = run(["meson", "setup", str(build), "-Dpython=false", "--buildtype=release"])
        if rc != 0:
            sys.exit(f"meson setup failed:\n{out}")


def failures(out: str, kind: str) -> list[str]:
    if kind == "cpp":
        names = re.findall(r"^\s*\d+/\d+\s+\S+\s+-\s+(\S+)\s+(?:FAIL|TIMEOUT|ERROR)", out, re.M)
        return [f"meson test {n}" for n in dict.fromkeys(names)] or ["meson test"]
    return re.findall(r"^(?:FAILED|ERROR) (\S+)", out, re.M) or ["pytest"]


def cpp_tests(build: Path, skip: list[str]) -> list[str]:
    """meson test arguments for the C++ suite: the suite itself, or, with tests to skip, its other tests by name."""
    if not skip:
        return ["--suite", "cpp"]
    rc, out = run(["meson", "introspect", "--tests", str(build)])
    if rc != 0:
        sys.exit(f"meson introspect failed:\n{out}")
    names = [t["name"] for t in json.loads(out)
             if any(x == "cpp" or x.endswith(":cpp") for x in t["suite"]) and t["name"] not in skip]
    unknown = set(skip) - {t["name"] for t in json.loads(out)}
    if unknown:
        sys.exit(f"--skip-test: no such meson test: {', '.join(sorted(unknown))}")
    return names


def test_stage(build: Path, deadline: float, keep_going: bool = False, skip: list[str] | None = None,
               pytest_paths: list[str] | None = None, ignore: list[str] | None = None) -> tuple[str, str]:
    """Builds and runs the tests on the current sources: ('killed'|'survived'|'timeout'|'build-error', detail).
    keep_going: run every test (no -x, pytest after a C++ failure too) and name all the failures.
    skip: meson tests not run (one known to fail on the unmutated sources would kill every mutant).
    pytest_paths: run only these pytest files (default: the targeted files first, then all of tests/);
    ignore: pytest files left out (e.g. to see whether the rest of the suite kills a mutant on its own)."""
    skip = skip or []
    rc, out = run(["meson", "compile", "-C", str(build)], timeout=max(1.0, deadline - time.time()))
    if rc is None:
        return "timeout", "build"
    if rc != 0:
        return "build-error", out.strip().splitlines()[-1] if out.strip() else ""
    rc, out = run(["meson", "test", "-C", str(build), "--no-rebuild", "--print-errorlogs", *cpp_tests(build, skip)],
                  timeout=max(1.0, deadline - time.time()))
    if rc is None:
        return "timeout", "meson test"
    killers = failures(out, "cpp") if rc != 0 else []
    if killers and not keep_going:
        return "killed", killers[0]
    env = dict(os.environ, DRILLCPP_LIBRARY=str(build / "libdrillcpp.so"),
               DRILLCPP_HEADER=str(ROOT / "include" / "drillcpp.h"),
               DRILLCPP_VERSION_HEADER=str(build / "include" / "drillcpp_version.h"))
    # The targeted tests first, so a killed mutant stops early; pytest drops the duplicates.
    ignore = ignore or []
    paths = pytest_paths or [f for f in ("tests/test_physics_mutants.py", "tests/test_guards.py", "tests/test_references.py")
                             if f not in ignore] + ["tests"]
    rc, out = run([sys.executable, "-m", "pytest", *([] if keep_going else ["-x"]), "-q", "-p", "no:cacheprovider",
                   *[f"--ignore={f}" for f in ignore], *paths], env=env,
                  timeout=max(1.0, deadline - time.time()))
    if rc is None:
        return "timeout", "pytest"
    if rc == 1:
        killers += failures(out, "py")
    elif rc != 0:
        return "error", f"pytest exit {rc}: " + " | ".join(out.strip().splitlines()[-3:])
    return ("killed", ", ".join(killers)) if killers else ("survived", "")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--only", type=int, action="append", help="run mutant N (1-based; repeatable)")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per mutant (build + tests)")
    ap.add_argument("--build-dir", default="build/mut")
    ap.add_argument("--baseline", action="store_true", help="first check that the unmutated sources pass")
    ap.add_argument("--keep-going", action="store_true", help="run all tests per mutant and name every failure")
    ap.add_argument("--skip-test", action="append", default=[], metavar="NAME",
                    help="leave out meson test NAME (repeatable), e.g. one that fails on the unmutated sources")
    ap.add_argument("--pytest", action="append", metavar="PATH",
                    help="run only this pytest file (repeatable) instead of the whole suite: which tests kill a mutant")
    ap.add_argument("--ignore", action="append", default=[], metavar="PATH",
                    help="leave this pytest file out (repeatable): does the rest of the suite kill a mutant?")
    a = ap.parse_args(argv)
    if a.list:
        for i, m in enumerate(MUTANTS, 1):
            print(f"{i:2d}  {m.file:22s} {m.what}{'  [equivalent: not in the default run]' if m.equivalent else ''}")
        return 0
    chosen = a.only or [i for i, m in enumerate(MUTANTS, 1) if not m.equivalent]
    for i in chosen:
        if not 1 <= i <= len(MUTANTS):
            sys.exit(f"--only {i}: there are {len(MUTANTS)} mutants")
    signal.signal(signal.SIGTERM, _sigterm)
    build = (ROOT / a.build_dir).resolve()
    ensure_build(build)
    if a.baseline:
        status, detail = test_stage(build, time.time() + a.timeout, skip=a.skip_test)
        print(f"baseline: {status} {detail}", flush=True)
        if status != "survived":
            print("the unmutated sources do not pass: fix that first")
            return 1
    results = []
    try:
        for i in chosen:
            m = MUTANTS[i - 1]
            t0 = time.time()
            try:
                original, mutated = apply(m)
            except ValueError as e:
                results.append((i, m, "ERROR", str(e), 0.0))
                print(f"[{i:2d}] ERROR    {e}", flush=True)
                continue
            path = ROOT / m.file
            try:
                path.write_text(mutated, encoding="utf-8")
                status, detail = test_stage(build, t0 + a.timeout, a.keep_going, a.skip_test, a.pytest, a.ignore)
            finally:
                path.write_text(original, encoding="utf-8")
            if m.equivalent and status == "survived":
                status, detail = "equivalent", m.equivalent
            results.append((i, m, status, detail, time.time() - t0))
            print(f"[{i:2d}] {status:9s} {m.what}  ({detail}, {time.time() - t0:.0f} s)", flush=True)
    except (KeyboardInterrupt, Interrupted) as e:
        print(f"interrupted ({e or 'Ctrl-C'}); sources restored", flush=True)
    report(results)
    return 0 if results and all(r[2] in ("killed", "timeout", "equivalent") for r in results) and len(results) == len(chosen) else 1


def report(results) -> None:
    print()
    print("| # | file | mutant | result | killed by |")
    print("|---|------|--------|--------|-----------|")
    for i, m, status, detail, _ in results:
        print(f"| {i} | {m.file} | {m.what} | {status} | {detail if status in ('killed', 'timeout') else ''} |")
    valid = [r for r in results if r[2] in ("killed", "survived", "timeout")]
    equivalent = [r for r in results if r[2] == "equivalent"]
    killed = sum(r[2] in ("killed", "timeout") for r in valid)
    errors = len(results) - len(valid)
    score = f"{100.0 * killed / len(valid):.0f}%" if valid else "n/a"
    errors -= len(equivalent)
    print(f"\nmutation score: {killed}/{len(valid)} killed ({score}); {len(equivalent)} equivalent; {errors} error(s)")
    for i, m, status, detail, _ in results:
        if status not in ("killed", "survived", "timeout", "equivalent"):
            print(f"  [{i}] {status}: {detail}")


if __name__ == "__main__":
    sys.exit(main())
