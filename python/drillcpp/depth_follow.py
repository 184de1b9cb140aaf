"""The observer's string follows the log's bit depth (docs/OBSERVER.md "The
string follows the depth"): where drillcpp.estimate rebuilds it
(Observer.set_bit_depth). A rig adds a stand at each connection; the string
is moved while the top drive is at rest (below REST_RAD_S, about 1 RPM: a
connection, in slips) once the log's bit depth is FOLLOW_DEPTH_M from the
string's, and before the first row (the string at the log's depth from the
start, turning or not)."""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ._ffi import InvalidInputError
from ._table import MEAS_COLUMNS

FOLLOW_DEPTH_M = 1.0
REST_RAD_S = 0.1
_DEPTH, _OMEGA = MEAS_COLUMNS.index("bit_depth_m"), MEAS_COLUMNS.index("omega_td_rad_s")


class DepthFollower:
    """For an Observer `obs` (its bit_depth, last_time, set_bit_depth): the rows
    of a measurement block before which its string is moved (cuts), and the
    move (a depth it cannot reach is warned once and no longer followed)."""

    def __init__(self, obs: Any, warn: Callable[[str], Any], enabled: bool = True):
        self.obs, self.warn, self.enabled = obs, warn, enabled
        self.moves = 0

    def cuts(self, meas: np.ndarray) -> list[int] | None:
        """The rows of `meas` (MEAS_COLUMNS) before which the string is moved to
        the row's bit depth, each FOLLOW_DEPTH_M from the depth after the moves
        before it, at rest; the first row of the log is moved here at once.
        None when there is none."""
        if not len(meas) or not self.enabled:
            return None
        depth = meas[:, _DEPTH]
        rest = np.abs(meas[:, _OMEGA]) < REST_RAD_S
        if np.isnan(self.obs.last_time):  # not started: the first row may move it, turning or not
            rest[0] = True
        at, here = [], self.obs.bit_depth
        for r in np.flatnonzero(rest & np.isfinite(depth)):  # against the depth after the moves before
            if abs(depth[r] - here) >= FOLLOW_DEPTH_M:
                at.append(int(r))
                here = depth[r]
        if at and at[0] == 0:
            self.move(float(depth[0]), "the block's first row")
            at = at[1:]
        return at or None

    def move(self, depth: float, where: str) -> None:
        """obs.set_bit_depth(depth), counted in `moves`; refused: warned naming `where`, not followed again."""
        if not self.enabled:
            return
        try:
            self.obs.set_bit_depth(depth)
            self.moves += 1
        except InvalidInputError as e:
            self.warn(f"{where}: the observer's string does not follow the bit depth: {e}")
            self.enabled = False
