"""A formation log: rock strength along depth from the observer's on-bottom
estimates of the bit-rock law (docs/MODEL.md §8: a1 = pi a^2 eps,
a2 = mu_gamma a^2 l sigma), next to Teale's mechanical specific energy from the
surface channels.

Per depth bin (bit depth, a width of the user's choosing: 0.5 m, 1 ft, ...):

* ``eps_Pa``: the intrinsic specific energy eps = a1 / (pi a^2) of the rock
  (a = bit radius), its standard deviation and sample count, from the rows where
  the estimate is tuned and trustworthy: health 0 (ok), phase 4 (on-bottom
  tuning) and a1_excited (a1 separable from a2, docs/OBSERVER.md);
* ``contact_N_m``: the contact term a2 / a^2 = mu_gamma l sigma (N/m) of the
  same rows, with its standard deviation;
* ``mse_Pa``: Teale's mechanical specific energy MSE = WOB/A + 2 pi N T/(A ROP)
  (A = pi a^2, N in rev/s so 2 pi N = omega, T the surface torque) over the
  bin's on-bottom rows drilling ahead (ROP above the observer's threshold),
  as the work per volume drilled: mean(WOB)/A + sum(omega T)/(A sum(ROP))
  (equal samples; an instantaneous Teale value swings with the stick-slip),
  with the count of rows. MSE holds the string's side friction and the
  wear-flat work too, so it sits above eps; the bit's share of the work per
  volume is eps + a2 mean(omega_b)/(A ROP), so a step in eps alone is a step
  of about the same size in MSE.

The estimate lags the rock: a change of formation at the bit shows in the
estimates after the observer settles (about 3 of its adaptive time constants,
[observer] adapt_time_bit_s = 15 s, while the health flags the transient),
that is the settling time times the ROP in depth. Bins with no accepted row are
left out.

FormationLog accumulates block by block (memory: one row per bin), so the CLI
builds it while it streams the estimates (``drillcpp estimate ...
--formation-log FLOG.las``); formation_log() does the same on whole arrays."""
from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping

import numpy as np

from ._ffi import DrillcppWarning, InvalidInputError
from ._table import EST_COLUMNS, Table

#: The formation log's columns (SI; io.open_output gives ft, psi, lbf/ft in field units).
COLUMNS = ["depth_m", "eps_Pa", "eps_std_Pa", "contact_N_m", "contact_std_N_m", "samples",
           "mse_Pa", "mse_samples"]
#: The phase code of on-bottom tuning (observer.PHASES).
ON_BOTTOM_TUNING = 4
FT = 0.3048
#: Bit depths [m MD] outside [0, MAX_DEPTH_M] are not a place in a well (a null
#: value, a unit slip): their rows are left out of the log, counted and warned.
MAX_DEPTH_M = 1e5


def parse_bin(text: str | float) -> float:
    """A bin width [m] from a number of metres or a length with its unit: "0.5",
    "0.5m", "1ft", "1 ft", "6in"."""
    if isinstance(text, (int, float)):
        w = float(text)
    else:
        m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(m|ft|in)?\s*", str(text))
        try:
            w = float(m.group(1)) * {"m": 1.0, None: 1.0, "ft": FT, "in": 0.0254}[m.group(2)] if m else math.nan
        except ValueError:
            w = math.nan
    if not (math.isfinite(w) and 1e-3 <= w <= 1e3):
        raise InvalidInputError(f"formation bin must be a length in [1 mm, 1 km] such as 0.5m or 1ft, got {text!r}")
    return w


def bit_radius(case) -> float:
    """The bit radius a [m] of a case's physical bit ([bit] radius_m)."""
    r = case.bit.radius_m
    if r is None or not (r > 0):
        raise InvalidInputError("a formation log needs the bit radius: give [bit] radius_m (the physical bit)")
    return float(r)


class _Stats:
    """Count, mean and M2 per bin key (Chan's parallel update: exact for any block split)."""

    def __init__(self):
        self.n: dict[int, float] = {}
        self.mean: dict[int, float] = {}
        self.m2: dict[int, float] = {}

    def add(self, keys: np.ndarray, x: np.ndarray) -> None:
        if not len(x):
            return
        uk, inv = np.unique(keys, return_inverse=True)
        nb = np.bincount(inv).astype(float)
        mb = np.bincount(inv, weights=x) / nb
        m2b = np.bincount(inv, weights=(x - mb[inv]) ** 2)
        for k, n2, m, q in zip(uk.tolist(), nb, mb, m2b):
            n1 = self.n.get(k, 0.0)
            if n1 == 0:
                self.n[k], self.mean[k], self.m2[k] = n2, m, q
                continue
            d = m - self.mean[k]
            n = n1 + n2
            self.mean[k] += d * n2 / n
            self.m2[k] += q + d * d * n1 * n2 / n
            self.n[k] = n

    def row(self, k: int) -> tuple[float, float, float]:
        n = self.n.get(k, 0.0)
        if n == 0:
            return math.nan, math.nan, 0.0
        return self.mean[k], math.sqrt(self.m2[k] / (n - 1)) if n > 1 else 0.0, n


def _column(log: Mapping[str, np.ndarray], names: tuple[str, ...], n: int) -> np.ndarray | None:
    for k in names:
        if k in log:
            v = np.asarray(log[k], dtype=np.float64)
            if v.shape != (n,):
                raise InvalidInputError(f"formation log: column {k} has shape {v.shape}, the estimates ({n},)")
            return v
    return None


class FormationLog:
    """Bins of rock strength along bit depth, filled block by block: add(est, log)
    with the estimate rows (EST_COLUMNS) and the log's columns of the same rows
    ({SI name: values}: bit_depth_m or hole_depth_m; for MSE omega_td_rad_s,
    tau_top_Nm (else tau_motor_Nm), rop_m_s, wob_N), then table().

    radius_m: the bit radius a; bin_m: the bin width [m] along bit depth;
    rop_min_m_s: MSE only while drilling ahead faster than this (default the
    observer's 0.5 m/h)."""

    def __init__(self, radius_m: float, bin_m: float = 0.5, rop_min_m_s: float = 0.5 / 3600):
        if not (radius_m > 0 and math.isfinite(radius_m)):
            raise InvalidInputError(f"formation log: the bit radius must be > 0, got {radius_m}")
        self.radius, self.bin, self.rop_min = float(radius_m), parse_bin(bin_m), float(rop_min_m_s)
        self.area = math.pi * self.radius ** 2
        self._eps, self._contact = _Stats(), _Stats()
        self._mse: dict[int, np.ndarray] = {}  # bin: [rows, sum WOB, sum omega T, sum ROP]
        self.dropped = 0          # rows with a bit depth outside [0, MAX_DEPTH_M]
        self.dropped_example = math.nan

    def add(self, est: np.ndarray, log: Mapping[str, np.ndarray]) -> None:
        """Adds the rows of one block."""
        est = est if isinstance(est, Table) else Table(np.asarray(est), EST_COLUMNS)
        n = len(est)
        depth = _column(log, ("bit_depth_m", "hole_depth_m"), n)
        if depth is None:
            raise InvalidInputError("a formation log needs the bit depth: the log has no bit_depth_m or "
                                    "hole_depth_m column")
        finite = np.isfinite(depth)
        ok = finite & (depth >= 0) & (depth <= MAX_DEPTH_M)
        bad = finite & ~ok
        if bad.any():
            if not self.dropped:
                self.dropped_example = float(depth[bad][0])
            self.dropped += int(bad.sum())
        key = np.floor(np.where(ok, depth, 0.0) / self.bin)
        a1, a2 = np.asarray(est["a1_N"]), np.asarray(est["a2_Nm"])
        tuned = (ok & (np.asarray(est["health"]) == 0) & (np.asarray(est["phase"]) == ON_BOTTOM_TUNING)
                 & (np.asarray(est["a1_excited"]) == 1) & np.isfinite(a1) & np.isfinite(a2))
        k = key[tuned].astype(np.int64)
        self._eps.add(k, a1[tuned] / self.area)
        self._contact.add(k, a2[tuned] / self.radius ** 2)
        w = _column(log, ("omega_td_rad_s",), n)
        tq = _column(log, ("tau_top_Nm", "tau_motor_Nm"), n)
        rop = _column(log, ("rop_m_s",), n)
        wob = _column(log, ("wob_N",), n)
        if w is None or tq is None or rop is None or wob is None:
            return  # no MSE without speed, torque, ROP and WOB
        power = w * tq
        drill = (ok & (np.asarray(est["on_bottom"]) == 1) & (rop > self.rop_min) & np.isfinite(power)
                 & np.isfinite(wob))
        uk, inv = np.unique(key[drill].astype(np.int64), return_inverse=True)
        sums = np.column_stack([np.bincount(inv, minlength=len(uk)).astype(float)]
                               + [np.bincount(inv, weights=x[drill], minlength=len(uk)) for x in (wob, power, rop)])
        for k, s in zip(uk.tolist(), sums):
            self._mse[k] = self._mse[k] + s if k in self._mse else s

    def report(self, warn, where: str = "formation log") -> None:
        """warn(message) of the rows left out (a non-physical depth) and of a log with no bin."""
        if self.dropped:
            warn(f"{where}: {self.dropped} row(s) with a bit depth outside [0, {MAX_DEPTH_M:g}] m (such as "
                 f"{self.dropped_example:.6g} m: a null value or a unit slip?) left out")
        if not (self._eps.n or self._mse):
            warn(f"{where}: no bin: no row was drilling ahead (on bottom, ROP above the threshold) nor tuned on "
                 f"bottom with health ok; the formation log has only its header")

    def table(self) -> Table:
        """One row per bin with any accepted sample, by depth (COLUMNS; depth_m is the bin's centre)."""
        keys = sorted(set(self._eps.n) | set(self._mse))
        rows = []
        for k in keys:
            e, c = self._eps.row(k), self._contact.row(k)
            n, wob, work, rop = self._mse.get(k, np.zeros(4))
            mse = (wob / n + work / rop) / self.area if n else math.nan
            rows.append([(k + 0.5) * self.bin, e[0], e[1], c[0], c[1], e[2], mse, n])
        return Table(np.array(rows, dtype=np.float64).reshape(-1, len(COLUMNS)), COLUMNS)


def formation_log(est: np.ndarray, log: Mapping[str, np.ndarray], radius_m: float, bin_m: float | str = 0.5,
                  rop_min_m_s: float = 0.5 / 3600) -> Table:
    """The formation log (COLUMNS) of whole arrays: est the estimates
    (drillcpp.estimate's Table), log the log's columns of the same rows."""
    f = FormationLog(radius_m, parse_bin(bin_m), rop_min_m_s)
    f.add(est, log)
    f.report(lambda m: warnings.warn(m, DrillcppWarning, stacklevel=3))
    return f.table()
