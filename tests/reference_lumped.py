"""An independent lumped-parameter reference for the torsional model (MODEL.md §2-§6, off bottom).

The string is cut into elements of (nearly) equal length inside each section;
nodes at the element ends carry the inertia rho J of their half elements, the
elements are torsional springs G J / dx. Per node, over the same half elements:
viscous damping k_t (rho J dx) omega and Coulomb side friction F_c = int r_o F_N dx
with the stick threshold omega_c of MODEL.md §4, regularised smoothly:

    F = F_c [mu_k + (mu_s - mu_k) s((|omega| - omega_c) / delta)] tanh(omega / omega_s)

with s falling from 1 to 0 across omega_c (width delta), so a node below omega_c
is held at rest by up to mu_s F_c (creeping at most at about omega_s) and a node
above slides at mu_k. omega_s, delta -> 0 is the law of §4; `converge_*` in the
test checks the answer no longer depends on them.

Top node: the top drive (J_TD) with the PI speed loop of §6 on a first-order
filtered set point. Bit node: free end (off bottom). Integrated with scipy's
Radau (implicit, with the analytic sparse Jacobian). Nothing of drillcpp's
solver is used: only the normal-force profile F_N(x) may come from drillcpp
(`normal_force_from_drillcpp`), as MODEL.md §5 is tested elsewhere.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.integrate import solve_ivp

RPM = 2 * math.pi / 60


@dataclass
class LumpedString:
    x: np.ndarray        # node positions (m), N + 1
    inertia: np.ndarray  # rho J tributary (kg m^2); node 0 includes J_TD
    k: np.ndarray        # element stiffness G J / dx (N m/rad), N
    fc: np.ndarray       # int r_o F_N dx over the node's half elements (N m)
    visc: np.ndarray     # k_t rho J tributary (N m s/rad)
    j_td: float
    kp: float
    ki: float
    filter_s: float
    setpoint: np.ndarray  # (time_s, rad/s) pairs, linear between
    mu_s: float
    mu_k: float
    omega_c: float


def section_props(sec):
    """J, rho, G, r_o of a drillcpp Section dataclass (MODEL.md §2)."""
    J = sec.polar_moment_m4 or math.pi * (sec.od_m ** 4 - sec.id_m ** 4) / 32
    r_o = sec.contact_radius_m or sec.od_m / 2
    return J, sec.density_kg_m3, sec.shear_modulus_Pa, r_o


def normal_force_from_drillcpp(case):
    """(x, F_N) of drillcpp's node profile at the initial state (junction nodes twice)."""
    import drillcpp as dc
    with dc.Simulator(case) as sim:
        return sim.profile("x"), sim.profile("normal_force")


def build(case, n_elements, fn_profile=None, quad=20):
    """Discretises `case` (a drillcpp.Case) into about n_elements elements, split by section length."""
    if fn_profile is None:
        fn_profile = normal_force_from_drillcpp(case)
    xp, fnp = fn_profile
    L = sum(s.length_m for s in case.sections)
    xs, inertia, k, fc, visc = [0.0], [0.0], [], [0.0], [0.0]
    kt = case.friction.viscous_damping_1_s
    x0 = 0.0
    # the profile lists each section's nodes, repeating the junction nodes
    pieces = np.split(np.arange(xp.size), np.flatnonzero(np.diff(xp) <= 0) + 1)
    if len(pieces) != len(case.sections):
        raise ValueError("normal-force profile does not match the sections")
    g, w = np.polynomial.legendre.leggauss(quad)
    for i, sec in enumerate(case.sections):
        J, rho, G, r_o = section_props(sec)
        n = max(1, round(n_elements * sec.length_m / L))
        dx = sec.length_m / n
        xi, fi = xp[pieces[i]], fnp[pieces[i]]  # F_N of this section, linear between its nodes
        for e in range(n):
            a, b = x0 + e * dx, x0 + (e + 1) * dx
            # Gauss-Legendre over each half element
            half = []
            for lo, hi in ((a, 0.5 * (a + b)), (0.5 * (a + b), b)):
                xq = 0.5 * (hi - lo) * g + 0.5 * (hi + lo)
                half.append(0.5 * (hi - lo) * np.dot(w, r_o * np.interp(xq, xi, fi)))
            inertia[-1] += 0.5 * rho * J * dx
            visc[-1] += 0.5 * kt * rho * J * dx
            fc[-1] += half[0]
            xs.append(b)
            inertia.append(0.5 * rho * J * dx)
            visc.append(0.5 * kt * rho * J * dx)
            fc.append(half[1])
            k.append(G * J / dx)
        x0 += sec.length_m
    td = case.top_drive
    inertia[0] += td.inertia_kg_m2
    return LumpedString(np.array(xs), np.array(inertia), np.array(k), np.array(fc), np.array(visc),
                        td.inertia_kg_m2, td.kp_Nm_s_rad, td.ki_Nm_rad, td.setpoint_filter_s,
                        np.array([[t, v * RPM] for t, v in td.setpoint_rpm], dtype=float),
                        case.friction.mu_static, case.friction.mu_kinetic, case.friction.omega_threshold_rad_s)


def simulate(s: LumpedString, t_end, omega_s=1e-3, delta=1e-2, rtol=1e-6, atol=1e-7, sample_s=0.01,
             method="Radau", max_step=0.05):
    """Integrates from rest. Returns dict of t, omega_top, omega_bit, tau_top, tau_motor (SI).

    State: twists d_e = theta_e - theta_{e+1} (N), node speeds w (N + 1), PI integral, filtered set point."""
    N = s.k.size
    nw = N + 1
    iw, iI, iF = N, N + nw, N + nw + 1
    inv_I = 1.0 / s.inertia
    dmu = s.mu_s - s.mu_k
    tsp, vsp = s.setpoint[:, 0], s.setpoint[:, 1]

    def friction(w):
        th = np.tanh(w / omega_s)
        z = (np.abs(w) - s.omega_c) / delta
        sw = 0.5 * (1 - np.tanh(z))
        mu = s.mu_k + dmu * sw
        f = s.fc * mu * th
        # d f / d w
        dth = (1 - th * th) / omega_s
        dsw = -0.5 * (1 - np.tanh(z) ** 2) / delta * np.sign(w)
        df = s.fc * (dmu * dsw * th + mu * dth)
        return f, df

    def parts(t, y):
        d, w = y[:N], y[iw:iw + nw]
        I, wf = y[iI], y[iF]
        tau = s.k * d
        f, df = friction(w)
        acc = -f - s.visc * w
        acc[:-1] -= tau
        acc[1:] += tau
        e = wf - w[0]
        tau_m = s.kp * e + s.ki * I
        acc[0] += tau_m
        return tau, f, df, e, tau_m, acc * inv_I

    def rhs(t, y):
        w = y[iw:iw + nw]
        _, _, _, e, _, wdot = parts(t, y)
        dy = np.empty_like(y)
        dy[:N] = w[:-1] - w[1:]
        dy[iw:iw + nw] = wdot
        dy[iI] = e
        dy[iF] = (np.interp(t, tsp, vsp) - y[iF]) / s.filter_s
        return dy

    n = N + nw + 2
    # constant part of the Jacobian
    rows, cols, vals = [], [], []
    e_idx = np.arange(N)
    rows += [e_idx, e_idx]; cols += [iw + e_idx, iw + e_idx + 1]; vals += [np.ones(N), -np.ones(N)]
    # w_k' = (tau_{k-1} - tau_k ...)/I_k
    rows += [iw + e_idx, iw + e_idx + 1]; cols += [e_idx, e_idx]; vals += [-s.k * inv_I[:-1], s.k * inv_I[1:]]
    # PI and filter: w_0' by I and w_f, I' = w_f - w_0, w_f' = (sp - w_f)/T_f
    rows += [np.array([iw, iw, iI, iI, iF])]
    cols += [np.array([iI, iF, iF, iw, iF])]
    vals += [np.array([s.ki * inv_I[0], s.kp * inv_I[0], 1.0, -1.0, -1.0 / s.filter_s])]
    J0 = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    diag_idx = iw + np.arange(nw)

    def jac(t, y):
        w = y[iw:iw + nw]
        _, df = friction(w)
        dd = -(df + s.visc) * inv_I
        dd[0] -= s.kp * inv_I[0]
        return J0 + sp.csc_matrix((dd, (diag_idx, diag_idx)), shape=(n, n))

    t_eval = np.arange(1, int(round(t_end / sample_s)) + 1) * sample_s
    y0 = np.zeros(n)
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, method=method, t_eval=t_eval, jac=jac, rtol=rtol, atol=atol,
                    max_step=max_step)
    if not sol.success:
        raise RuntimeError(sol.message)
    Y = sol.y
    w = Y[iw:iw + nw]
    tau_m = s.kp * (Y[iF] - w[0]) + s.ki * Y[iI]
    acc0 = np.array([parts(t, Y[:, i])[5][0] for i, t in enumerate(sol.t)])
    tau_top = tau_m - s.j_td * acc0  # torque the top drive passes into the string at x = 0
    return {"t": sol.t, "omega_top": w[0], "omega_bit": w[-1], "tau_top": tau_top, "tau_motor": tau_m,
            "tau_elem0": s.k[0] * Y[0], "nfev": sol.nfev}


def schmitt_ups(t, w, level, hysteresis):
    """Times of upward crossings of `level` with a Schmitt trigger: a crossing counts only once w
    has fallen below level - hysteresis since the last one and rises above level + hysteresis."""
    ups, armed = [], False
    for ti, wi in zip(t, w):
        if wi < level - hysteresis:
            armed = True
        elif armed and wi > level + hysteresis:
            ups.append(ti)
            armed = False
    return ups


def cycle_period(t, w, t0, hysteresis):
    """Mean spacing of upward crossings of the mean of w after t0, with a Schmitt trigger of +-hysteresis
    (a crossing counts only after w fell below mean - hysteresis): robust to chatter. Also returns the
    individual periods."""
    m = t > t0
    t, w = t[m], w[m]
    p = np.diff(schmitt_ups(t, w, w.mean(), hysteresis))
    return (float(p.mean()) if p.size else float("nan")), p


def off_bottom_case(case):
    """The case kept off bottom for ever (no block motion, no WOB)."""
    c = case.copy()
    c.drilling.rop_m_h = [[0.0, 0.0]]
    c.drilling.wob_kN = [[0.0, 0.0]]
    return c


def simulate_stepper(s: LumpedString, t_end, dt=None, courant=0.5, sample_s=0.01):
    """The same lumped model with a fixed-step scheme and the exact (set-valued) friction law, an
    independent check of the regularised `simulate` that is fast enough for fine N.

    Per step: symplectic Euler for springs, inertia, viscous damping and the PI top drive (explicit,
    dt below the spring stability limit by `courant`); then friction implicitly per node (backward
    Euler with the Coulomb law of MODEL.md §4: at rest it holds up to mu_s F_c, 0 < |w| <= omega_c it
    brakes at mu_s F_c, above omega_c at mu_k F_c; the kinetic branch is taken when it is consistent).
    First order in dt; converges as dt -> 0 (the branch ambiguity is O(dt))."""
    N = s.k.size
    if dt is None:
        wmax = 2.0 * np.sqrt(np.max(np.concatenate([s.k / s.inertia[:-1], s.k / s.inertia[1:]])))
        dt = courant * 2.0 / wmax
    spn = max(1, int(math.ceil(sample_s / dt - 1e-9)))
    dt = sample_s / spn
    h = dt / s.inertia
    hs, hk = h * s.mu_s * s.fc, h * s.mu_k * s.fc
    decay = np.exp(-s.visc / s.inertia * dt)
    d = np.zeros(N)
    w = np.zeros(N + 1)
    I = wf = 0.0
    fgain = 1.0 - math.exp(-dt / s.filter_s)
    tsp, vsp = s.setpoint[:, 0], s.setpoint[:, 1]
    n_out = int(round(t_end / sample_s))
    out = np.empty((n_out, 5))
    t = 0.0
    for i in range(n_out):
        for _ in range(spn):
            wf += fgain * (np.interp(t, tsp, vsp) - wf)
            e = wf - w[0]
            tau_m = s.kp * e + s.ki * I
            I += dt * e
            tau = s.k * d
            acc = np.zeros(N + 1)
            acc[:-1] -= tau
            acc[1:] += tau
            acc[0] += tau_m
            ws = (w + h * acc) * decay
            a = np.abs(ws)
            sg = np.sign(ws)
            kin = a - hk
            sta = a - hs
            wn = np.where(kin > s.omega_c, kin, np.where(sta > 0, sta, 0.0)) * sg
            w = wn
            d += dt * (w[:-1] - w[1:])
            t += dt
        out[i] = (t, w[0], w[-1], s.k[0] * d[0], tau_m)
    return {"t": out[:, 0], "omega_top": out[:, 1], "omega_bit": out[:, 2], "tau_elem0": out[:, 3],
            "tau_motor": out[:, 4], "dt": dt}
