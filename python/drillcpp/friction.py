"""Side friction along a rig log (docs/OPERATING_POINTS.md "Side friction
along a log"): the string at each bit depth (the C core's drillcpp_string:
the case's string with its top section lengthened as stands are added), the
torque sensor's zero offset from in-slips periods, the kinetic friction
coefficient of every window of rotation off bottom with its 90 % interval,
and the broomstick's model curves: off-bottom torque and hook load against
depth for mu = 0.1 ... 0.5 (drawn by drillcpp.plotting.broomstick_plot).

    import drillcpp as dc
    from drillcpp.friction import StringAtDepth, off_bottom_friction, torque_tare
    log = dc.read_rig_log("rig.csv", "map.toml")
    states = dc.rig_states(log)
    tare = torque_tare(log, states)
    with StringAtDepth(dc.Case.load("case.toml")) as s:
        windows = off_bottom_friction(log, states, s, tare)   # a Table, one row per window
"""
from __future__ import annotations

import math
from statistics import NormalDist
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._ffi import InvalidInputError, as_double_ptr, check, ffi, lib
from ._handle import StandaloneHandle
from ._table import Table
from .rigstate import SETTINGS as RIG_SETTINGS
from .rigstate import STATES

#: Columns of StringAtDepth.loads (DRILLCPP_STR_*), SI.
STRING_COLUMNS = ["length_m", "torque_per_mu_Nm", "drag_Nm_s_rad", "hanging_N", "pick_up_N", "slack_off_N"]
assert len(STRING_COLUMNS) == lib.DRILLCPP_STR_COLUMNS
#: Columns of off_bottom_friction's windows.
WINDOW_COLUMNS = ["t_start_s", "t_end_s", "bit_depth_m", "omega_rad_s", "torque_Nm", "tare_Nm", "torque_per_mu_Nm",
                  "drag_Nm", "rows", "mu_kinetic", "mu_kinetic_lo", "mu_kinetic_hi", "trusted"]
#: A window's mu_k is trusted when its interval is no wider than this (either side) and it lies in MU_PLAUSIBLE.
MU_HALF_WIDTH_MAX = 0.05
MU_PLAUSIBLE = (0.02, 1.0)
#: Columns of torque_tare's periods.
TARE_COLUMNS = ["t_start_s", "t_end_s", "rows", "tare_Nm", "tare_sd_Nm"]
#: The mu values of the broomstick's model curves.
BROOMSTICK_MU = (0.1, 0.2, 0.3, 0.4, 0.5)

_IN_SLIPS = STATES.index("in_slips")
_OFF_BOTTOM = STATES.index("rotating_off_bottom")


class StringAtDepth(StandaloneHandle):
    """The case's string with its bit at any depth (drillcpp_string_*): the
    top section lengthened or shortened, the BHA unchanged, in the case's
    survey, mud and normal-force model. `loads(depth, wob, mu_axial)` gives
    STRING_COLUMNS for one depth, `table(depths, ...)` for many. Use as a
    context manager or call close()."""

    _kind, _name = "string", "string at depth"

    def __init__(self, case: Any):  # noqa: D107 - a case handle, not drillcpp_string_create(&h)
        self.case = case
        h = case.build_handle()
        p = ffi.new("drillcpp_string **")
        check(lib.drillcpp_string_create(h, p), lib.drillcpp_case_errmsg, h)
        self._h = ffi.gc(p[0], lib.drillcpp_string_destroy)
        v = ffi.new("double *")
        self._call("info", lib.DRILLCPP_STR_INFO_CASE_BIT_DEPTH, v)
        #: The case's own bit depth, m MD.
        self.case_bit_depth = float(v[0])
        self._call("info", lib.DRILLCPP_STR_INFO_MIN_BIT_DEPTH, v)
        #: The shallowest bit depth the string can have (the top section at zero length), m MD.
        self.min_bit_depth = float(v[0])

    def loads(self, bit_depth: float, wob: float = 0.0, mu_axial: float = 0.0) -> dict[str, float]:
        """STRING_COLUMNS with the bit at `bit_depth` m MD, `wob` N on it,
        pick-up and slack-off at axial friction `mu_axial`."""
        out = np.empty(len(STRING_COLUMNS))
        self._call("loads", float(bit_depth), float(wob), float(mu_axial), as_double_ptr(out), out.size)
        return dict(zip(STRING_COLUMNS, out.tolist()))

    def table(self, bit_depths: ArrayLike, wob: float = 0.0, mu_axial: float = 0.0) -> Table:
        """loads() at each depth: a Table of bit_depth_m and STRING_COLUMNS."""
        d = np.atleast_1d(np.asarray(bit_depths, dtype=float))
        out = np.empty((len(d), 1 + len(STRING_COLUMNS)))
        out[:, 0] = d
        for row, depth in zip(out, d):
            self._call("loads", float(depth), float(wob), float(mu_axial), as_double_ptr(row[1:]), len(STRING_COLUMNS))
        return Table(out, ["bit_depth_m", *STRING_COLUMNS])

    def interpolator(self, lo: float, hi: float, step_m: float = 5.0, wob: float = 0.0):
        """A function of bit depth giving torque_per_mu_Nm and drag_Nm_s_rad,
        linear between loads() every `step_m` over [lo, hi] (the loads vary
        smoothly with depth; a whole log then costs a few dozen evaluations)."""
        lo = max(float(lo), self.min_bit_depth + 1e-6)
        hi = max(float(hi), lo)
        grid = np.linspace(lo, hi, max(2, int(math.ceil((hi - lo) / step_m)) + 1))
        tab = self.table(grid, wob)

        def at(depth: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
            x = np.asarray(depth, dtype=float)
            return (np.interp(x, grid, tab["torque_per_mu_Nm"]), np.interp(x, grid, tab["drag_Nm_s_rad"]))
        return at


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) of every run of True in mask."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def _column(log: Mapping[str, Any], name: str, what: str) -> np.ndarray:
    if name not in log:
        raise InvalidInputError(f"{what}: the log has no {name} (known: {', '.join(sorted(log))}); name it in the "
                                f"channel map")
    return np.asarray(log[name], dtype=float)


def torque_tare(log: Mapping[str, Any], states: Mapping[str, Any], min_rows: int = 3,
                rpm_on_rad_s: float = RIG_SETTINGS["rpm_on_rad_s"][2]) -> Table:
    """The torque sensor's zero offset from every in-slips period of the log
    (rig state in_slips: the top drive carries no string torque there), over
    the rows whose speed reads still (below `rpm_on_rad_s`: a 30 s RPM
    average still shows the spin-down after the slips are set, while the
    torque reads the top drive braking): the median of their torque
    (robust to the short make-up and break-out spikes), with a robust spread
    (1.4826 x the median absolute deviation). A Table of TARE_COLUMNS, one
    row per period of at least `min_rows` such samples; empty when the log
    has no such period."""
    tq = _column(log, "tau_top_Nm", "torque tare")
    t = _column(log, "t_s", "torque tare")
    still = np.abs(_column(log, "omega_td_rad_s", "torque tare")) <= rpm_on_rad_s
    rows = []
    for a, b in _runs(np.asarray(states["rig_state"]) == _IN_SLIPS):
        x = tq[a:b][np.isfinite(tq[a:b]) & still[a:b]]
        if len(x) < min_rows:
            continue
        med = float(np.median(x))
        rows.append([t[a], t[b - 1], len(x), med, 1.4826 * float(np.median(np.abs(x - med)))])
    return Table(np.array(rows, dtype=float).reshape(-1, len(TARE_COLUMNS)), TARE_COLUMNS)


def tare_per_row(t: ArrayLike, tare: Mapping[str, Any]) -> np.ndarray:
    """The tare in force at each time: the latest period's that started at or
    before it, the first period's before any; 0 without periods."""
    t = np.asarray(t, dtype=float)
    starts = np.asarray(tare["t_start_s"], dtype=float)
    if not len(starts):
        return np.zeros_like(t)
    i = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
    return np.asarray(tare["tare_Nm"], dtype=float)[i]


def _mean_interval(x: np.ndarray, confidence: float) -> tuple[float, float]:
    """The mean of a window's samples and the half-width of its two-sided
    `confidence` interval: the standard error with the samples' lag-1
    autocorrelation r taken into account (n_eff = n (1 - r)/(1 + r): a 30 s
    RPM average logged every 4 s is far from independent), Student's t at
    n_eff - 1 degrees of freedom."""
    n = len(x)
    mean = float(np.mean(x))
    d = x - mean
    var = float(np.mean(d * d))
    r = float(np.sum(d[1:] * d[:-1]) / (n * var)) if var > 0 and n > 2 else 0.0
    r = min(max(r, 0.0), 0.99)
    n_eff = max(2.0, n * (1 - r) / (1 + r))
    se = math.sqrt(var * n / (n - 1) / n_eff) if n > 1 else math.inf
    return mean, t_quantile(0.5 + confidence / 2, int(n_eff) - 1) * se


def off_bottom_friction(log: Mapping[str, Any], states: Mapping[str, Any], string: StringAtDepth,
                        tare: Mapping[str, Any] | None = None, min_window_s: float = 60.0, settle_s: float = 60.0,
                        steady_rel: float = 0.05, confidence: float = 0.9) -> Table:
    """mu_k of every window of rotation off bottom (rig state
    rotating_off_bottom) lasting at least `min_window_s` after its first
    `settle_s` (the string settles after a pick-up, and a 30 s RPM average
    takes its own time to follow) and with a steady speed
    (the speed's standard deviation within `steady_rel` of its mean):
    mu_k = (torque - tare - drag) / int r_o F_N ds, the string's sliding
    torque per unit mu at the window's mean bit depth (StringAtDepth, off
    bottom) and its viscous drag at the window's mean speed. The interval
    (`confidence`, two-sided) comes from the scatter of the window's torque
    (_mean_interval) and the tare's own spread, added in quadrature; it does
    not contain errors of the string, survey or hole the case assumes.
    `trusted` is 1 when the interval's half-width is within
    MU_HALF_WIDTH_MAX and mu_k within MU_PLAUSIBLE, else 0 (a window too
    short or too unsteady to say much, or a torque the string alone cannot
    explain: say, a 30 s RPM average still reading rotation after the string
    stopped). A Table of WINDOW_COLUMNS, one row per window, in order of
    time."""
    if not 0 < confidence < 1:
        raise InvalidInputError(f"off-bottom friction: confidence = {confidence} must be in (0, 1), e.g. 0.9")
    t = _column(log, "t_s", "off-bottom friction")
    tq = _column(log, "tau_top_Nm", "off-bottom friction")
    w = np.abs(_column(log, "omega_td_rad_s", "off-bottom friction"))
    depth = np.asarray(states["bit_depth_m"], dtype=float)
    tare = tare if tare is not None else torque_tare(log, states)
    tare_row = tare_per_row(t, tare)
    tare_sd = (float(np.median(np.asarray(tare["tare_sd_Nm"]) / np.sqrt(np.asarray(tare["rows"]))))
               if len(tare["rows"]) else 0.0)
    picked = []
    for a, b in _runs(np.asarray(states["rig_state"]) == _OFF_BOTTOM):
        a = int(np.searchsorted(t[a:b], t[a] + settle_s)) + a
        ok = np.arange(a, b)[np.isfinite(tq[a:b]) & np.isfinite(w[a:b]) & np.isfinite(depth[a:b])]
        if len(ok) < 3 or t[ok[-1]] - t[ok[0]] < min_window_s:
            continue
        if np.std(w[ok]) > steady_rel * np.mean(w[ok]) or np.mean(w[ok]) <= 0:
            continue
        picked.append(ok)
    if not picked:
        return Table(np.empty((0, len(WINDOW_COLUMNS))), WINDOW_COLUMNS)
    d_all = np.concatenate([depth[ok] for ok in picked])
    per_mu_at = string.interpolator(float(d_all.min()), float(d_all.max()))
    rows = []
    for ok in picked:
        per_mu, drag = (float(v) for v in per_mu_at(float(np.mean(depth[ok]))))
        tau, half = _mean_interval(tq[ok] - tare_row[ok], confidence)
        half = math.hypot(half, _z(confidence) * tare_sd)
        wm = float(np.mean(w[ok]))
        mu, dmu = (tau - drag * wm) / per_mu, half / per_mu
        trusted = dmu <= MU_HALF_WIDTH_MAX and MU_PLAUSIBLE[0] <= mu <= MU_PLAUSIBLE[1]
        rows.append([t[ok[0]], t[ok[-1]], float(np.mean(depth[ok])), wm, tau, float(np.mean(tare_row[ok])), per_mu,
                     drag * wm, len(ok), mu, mu - dmu, mu + dmu, float(trusted)])
    return Table(np.array(rows), WINDOW_COLUMNS)


def log_friction(windows: Mapping[str, Any]) -> dict[str, float]:
    """One mu_k for a log from its windows: the median of the trusted
    windows' mu_k weighted by their rows, and the range (lo, hi) the trusted
    windows span (friction changes along a hole: this is a spread, not an
    interval of the median). NaN, with `windows` 0, when no window is
    trusted."""
    ok = np.asarray(windows["trusted"]) == 1
    if not ok.any():
        return {"mu_kinetic": math.nan, "mu_kinetic_lo": math.nan, "mu_kinetic_hi": math.nan, "windows": 0}
    mu = np.asarray(windows["mu_kinetic"])[ok]
    rows = np.asarray(windows["rows"])[ok]
    order = np.argsort(mu)
    cum = np.cumsum(rows[order])
    med = float(mu[order][np.searchsorted(cum, 0.5 * cum[-1])])
    return {"mu_kinetic": med, "mu_kinetic_lo": float(mu.min()), "mu_kinetic_hi": float(mu.max()),
            "windows": int(ok.sum())}


def _z(confidence: float) -> float:
    return NormalDist().inv_cdf(0.5 + confidence / 2)


def t_quantile(p: float, dof: int) -> float:
    """Student's t quantile at probability p (0.5 < p < 1) for `dof` >= 1
    degrees of freedom: exact for 1 and 2, the Cornish-Fisher expansion in
    1/dof about the normal quantile beyond (for p up to 0.995 within 0.8 %
    of the exact value at 3 degrees of freedom, 0.1 % from 5, 3e-5 from 10;
    tests/test_friction.py).
    The standard library's normal quantile, so that no statistics package
    is needed at run time."""
    dof = max(1, int(dof))
    if dof == 1:
        return math.tan(math.pi * (p - 0.5))
    if dof == 2:
        return (2 * p - 1) / math.sqrt(2 * p * (1 - p))
    z = NormalDist().inv_cdf(p)
    g1 = (z ** 3 + z) / 4
    g2 = (5 * z ** 5 + 16 * z ** 3 + 3 * z) / 96
    g3 = (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / 384
    g4 = (79 * z ** 9 + 776 * z ** 7 + 1482 * z ** 5 - 1920 * z ** 3 - 945 * z) / 92160
    return z + g1 / dof + g2 / dof ** 2 + g3 / dof ** 3 + g4 / dof ** 4


def broomstick_curves(string: StringAtDepth, depths: ArrayLike, block_weight_N: float = 0.0,
                      mu: Sequence[float] = BROOMSTICK_MU, omega_rad_s: float = 0.0) -> dict[str, np.ndarray]:
    """The model's curves of a broomstick plot at each depth: the off-bottom
    rotating torque mu int r_o F_N ds + drag omega, and the hook load
    (block weight + effective tension at the top) rotating, picking up and
    slacking off, one curve per mu: {"depth_m", "torque_Nm_mu0.2",
    "pick_up_N_mu0.2", "slack_off_N_mu0.2", ..., "rotating_N"}."""
    d = np.asarray(depths, dtype=float)
    base = string.table(d)
    out = {"depth_m": d, "rotating_N": block_weight_N + base["hanging_N"]}
    for m in mu:
        tab = string.table(d, 0.0, m)
        out[f"torque_Nm_mu{m:g}"] = m * base["torque_per_mu_Nm"] + base["drag_Nm_s_rad"] * omega_rad_s
        out[f"pick_up_N_mu{m:g}"] = block_weight_N + tab["pick_up_N"]
        out[f"slack_off_N_mu{m:g}"] = block_weight_N + tab["slack_off_N"]
    return out
