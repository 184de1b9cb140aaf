"""A scripted rig log whose true state is known on every row (tests/test_rigstate.py).

No drill-string model: the surface channels of a rig crew's day, phase by
phase: drilling stands (rotary and sliding) with connections (rotation stops,
pick-up, slips, the block up empty, a make-up torque and RPM spike, slips out,
pumps on, rotation on, back to bottom), back-reaming, circulating and rotating
off bottom, then a trip out and back in with a connection per stand. Sensors
carry Gaussian noise. Every row's label is the phase's state under the
definitions of docs/RIGSTATE.md (moving without rotation is tripping, with
rotation and flow reaming, ...).
"""
from __future__ import annotations

import numpy as np

RPM = 2 * np.pi / 60
LPM = 1e-3 / 60  # m^3/s per L/min

BLOCK_WEIGHT = 350e3   # N, empty block and top drive
STRING_N_M = 280.0     # N/m, buoyed string weight
STAND = 28.0           # m
BLOCK_LOW, BLOCK_HIGH = 2.0, 2.0 + STAND


class Rig:
    """Surface state stepping at dt; rows are appended by the phase methods."""

    def __init__(self, dt: float, hole: float = 1500.0, seed: int = 1):
        self.dt, self.t = dt, 0.0
        self.rng = np.random.default_rng(seed)
        self.hole = hole
        self.bit = hole
        self.block = BLOCK_LOW + 0.0
        self.rows: list[list[float]] = []
        self.labels: list[str] = []

    # one row of the channels (time, block, hook load, rpm, torque, flow, spp, bit, hole truth)
    def _row(self, label: str, rpm: float, flow_lpm: float, slips: bool, wob: float = 0.0, drag: float = 0.0,
             torque: float | None = None) -> None:
        r = self.rng
        hl = BLOCK_WEIGHT if slips else BLOCK_WEIGHT + STRING_N_M * self.bit * (1 + drag) - wob
        tq = torque if torque is not None else (2e3 + 6e3 * (wob > 0) if rpm > 0 and not slips else 0.0)
        spp = 2e5 + 15e6 * (flow_lpm / 2500.0) ** 1.8 if flow_lpm > 0 else 2e5
        self.rows.append([
            self.t,
            self.block + r.normal(0, 0.01),
            hl + r.normal(0, 5e3),
            max(rpm * RPM + r.normal(0, 0.1), 0.0),
            tq + r.normal(0, 300.0),
            max(flow_lpm * LPM + r.normal(0, 10 * LPM), 0.0),
            spp + r.normal(0, 1e5),
            self.bit, self.hole,
        ])
        self.labels.append(label)
        self.t += self.dt

    def _steps(self, seconds: float) -> int:
        return max(1, int(round(seconds / self.dt)))

    # ---- phases ----
    def drill(self, metres: float, rop_m_h: float, rpm: float = 120.0, slide: bool = False) -> None:
        n = self._steps(metres / (rop_m_h / 3600))
        step = metres / n
        for _ in range(n):
            self.bit += step
            self.hole = self.bit
            self.block -= step
            self._row("sliding" if slide else "rotating_on_bottom", 0.0 if slide else rpm, 2500.0, False,
                      wob=80e3 if slide else 100e3)

    def move(self, metres_down: float, speed: float, rpm: float, flow: float, label: str) -> None:
        """The hanging string moved by the block (down positive) at speed [m/s]."""
        n = self._steps(abs(metres_down) / speed)
        step = metres_down / n
        for _ in range(n):
            self.bit += step
            self.block -= step
            self._row(label, rpm, flow, False, drag=0.05 if step < 0 else -0.05)

    def still(self, seconds: float, rpm: float, flow: float, label: str) -> None:
        for _ in range(self._steps(seconds)):
            self._row(label, rpm, flow, False)

    def slips(self, block_travel: float, speed: float = 0.8, spike: bool = True) -> None:
        """String in the slips: settle, the empty block travels (up positive), the
        make-up (or break-out) spin and torque spike, settle."""
        for _ in range(self._steps(10)):
            self._row("in_slips", 0.0, 0.0, True)
        n = self._steps(abs(block_travel) / speed)
        for _ in range(n):
            self.block += block_travel / n
            self._row("in_slips", 0.0, 0.0, True)
        if spike:
            for k in range(self._steps(8)):
                self._row("in_slips", 40.0 if k < self._steps(5) else 0.0, 0.0, True, torque=25e3)
        for _ in range(self._steps(10)):
            self._row("in_slips", 0.0, 0.0, True)

    def connection(self) -> None:
        """A drilling connection at the bottom of a drilled stand (block low)."""
        self.move(-10.0, 0.08, 120.0, 2500.0, "reaming")      # back-ream
        self.move(+10.0 - 1.5, 0.08, 120.0, 2500.0, "reaming")  # ream down, stop 1.5 m off bottom
        self.still(40, 0.0, 2500.0, "circulating")
        self.slips(+STAND)                                    # block up empty, make up the new stand
        self.still(40, 0.0, 2500.0, "circulating")
        self.still(40, 120.0, 2500.0, "rotating_off_bottom")
        self.move(+1.5, 0.03 * 1.5, 120.0, 2500.0, "reaming")  # ease onto bottom

    def trip_out(self, stands: int) -> None:
        for _ in range(stands):
            self.move(-STAND, 0.5, 0.0, 0.0, "tripping_out")
            self.slips(-STAND, speed=1.0)                       # break out, block down empty

    def trip_in(self, stands: int) -> None:
        for _ in range(stands):
            self.slips(+STAND, speed=1.0)                       # block up empty, make up
            self.move(+STAND, 0.5, 0.0, 0.0, "tripping_in")

    # ---- output ----
    def log(self) -> dict[str, np.ndarray]:
        a = np.array(self.rows)
        names = ["t_s", "block_position_m", "hook_load_N", "omega_td_rad_s", "tau_top_Nm", "flow_in_m3_s",
                 "standpipe_pressure_Pa", "true_bit_depth_m", "true_hole_depth_m"]
        return {n: a[:, i] for i, n in enumerate(names)}


def day(dt: float, seed: int = 1) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Two drilled stands with connections (one part slid), back to bottom,
    circulating and rotating off bottom, a trip of 4 stands out and in, drilling on."""
    rig = Rig(dt, seed=seed)
    rig.block = BLOCK_HIGH
    rig.drill(STAND, 60.0)
    rig.connection()
    rig.drill(8.0, 60.0)
    rig.drill(6.0, 20.0, slide=True)
    rig.drill(STAND - 14.0, 60.0)
    rig.connection()
    rig.drill(10.0, 60.0)
    rig.move(-3.0, 0.1, 0.0, 2500.0, "tripping_out")      # off bottom with pumps
    rig.still(600, 0.0, 2500.0, "circulating")
    rig.still(300, 80.0, 2500.0, "rotating_off_bottom")
    rig.still(60, 0.0, 0.0, "stationary")
    depth_before = rig.bit
    rig.trip_out(4)
    rig.trip_in(4)
    assert abs(rig.bit - depth_before) < 1e-9
    rig.still(60, 0.0, 2500.0, "circulating")
    rig.move(+3.0, 0.1, 100.0, 2500.0, "reaming")         # wash and ream to bottom
    rig.drill(8.0, 60.0)
    return rig.log(), np.array(rig.labels)


def trip(dt: float, stands: int = 10, seed: int = 2) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """A trip out and back in, a connection per stand."""
    rig = Rig(dt, hole=2400.0, seed=seed)
    rig.block = BLOCK_LOW
    rig.still(60, 0.0, 0.0, "stationary")
    rig.trip_out(stands)
    rig.trip_in(stands)
    rig.still(60, 0.0, 0.0, "stationary")
    return rig.log(), np.array(rig.labels)
