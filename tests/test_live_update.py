"""The live feed's update (drillcpp_obs_update, Observer.update) steps only
the string near the top and near the bit, which is all an estimate needs,
and leaves the rest to drillcpp_obs_prepare (Observer.prepare) or the next
update (docs/OBSERVER.md "Latency: two windows"). Whatever the caller does
between samples, the rows, the events and the whole state must be those of
the batch run (drillcpp_obs_run) to the bit: through dropouts, spikes, a gap,
irregular sampling (samples closer than one internal step, and intervals
longer than a window is exact for), junctions inside both windows, a
checkpoint taken with work still deferred, and the profile and set_state
calls that need the whole string."""
import numpy as np
import pytest

import drillcpp as dc
from drillcpp import lib

from test_checkpoint import CASES


def _log(case, seconds):
    truth = dc.simulate(case, seconds)
    c = dc.COLUMNS.index
    meas = np.column_stack([truth[:, c("t_s")], truth[:, c("omega_td_rad_s")], truth[:, c("tau_top_Nm")],
                            truth[:, c("rop_m_s")], truth[:, c("bit_depth_m")], truth[:, c("hole_depth_m")],
                            truth[:, c("wob_N")]])
    n = len(meas)
    meas[n // 5:n // 5 + 15, 1:3] = np.nan       # a dropout
    meas[n // 3, 2] *= 40                         # a spike
    meas = np.delete(meas, range(n // 2, n // 2 + 60), axis=0)   # a gap
    # irregular sampling: a burst faster than the internal step, then slow samples
    k = 2 * n // 3
    burst = meas[k] + np.zeros((4, 7))
    burst[:, 0] = meas[k, 0] + np.array([1e-5, 2e-5, 3e-5, 4e-5])
    slow = meas[k + 1::4][:30]
    meas = np.vstack([meas[:k + 1], burst, slow + 0.0 * slow, meas[k + 1 + 4 * 30:]])
    meas = meas[np.argsort(meas[:, 0], kind="stable")]
    keep = np.r_[True, np.diff(meas[:, 0]) > 0]
    return np.ascontiguousarray(meas[keep])


def _cases():
    paper = dc.Case.load(str(CASES / "paper_1750m.toml"))
    fine = paper.copy()
    fine.numerics.cell_size_m = 1.0
    short_ends = paper.copy()                    # a junction inside each window
    short_ends.numerics.cell_size_m = 1.0
    short_ends.sections[0].length_m = 1705.0
    short_ends.sections[-1].length_m = 25.0      # collars: 25 m above the bit
    short_ends.sections.insert(0, dc.Section(name="top sub", length_m=20.0, od_m=0.15, id_m=0.09))
    short_ends.observer.junction_gain = 0.2      # output injection at the junctions (replayed by prepare)
    coarse = paper.copy()
    coarse.numerics.cell_size_m = 10.0
    coarse.numerics.sample_s = 0.02
    return {"1 m": (fine, 60.0), "short BHA at 1 m": (short_ends, 60.0), "10 m, 50 Hz": (coarse, 70.0),
            "joined while drilling, 1 m": (fine, 60.0)}


@pytest.mark.parametrize("name", list(_cases()))
def test_update_with_or_without_prepare_equals_run(name):
    case, seconds = _cases()[name]
    meas = _log(case, seconds)
    if name.startswith("joined"):
        # joined in progress on bottom (a warm start, the bit level from the
        # first second's mean, which reads the whole string's load mid-sample),
        # with the torque logged in kN m for a while (a unit slip)
        meas = np.ascontiguousarray(meas[len(meas) * 3 // 4:])
        meas[200:260, 2] *= 1e-3
    rng = np.random.default_rng(3)
    with dc.Observer(case) as batch, dc.Observer(case) as live, dc.Observer(case) as lazy:
        whole = np.asarray(batch.run(meas)).copy()
        rows, lazy_rows = [], []
        checked = 0
        for i, r in enumerate(meas):
            rows.append(np.asarray(live.update(*r)).copy())
            if rng.random() < 0.7:
                live.prepare()
            lazy_rows.append(np.asarray(lazy.update(*r)).copy())   # never prepared: the next update does it
            if i in (len(meas) // 4, len(meas) // 2 + 3):          # a checkpoint with work deferred
                state = lazy.save()
                with dc.Observer(case) as other:
                    other.load(state)
                    assert other.save() == state
                    checked += 1
        assert checked == 2
        assert np.array_equal(np.array(rows), whole, equal_nan=True)
        assert np.array_equal(np.array(lazy_rows), whole, equal_nan=True)
        assert live.events() == batch.events() == lazy.events()
        assert live.phase_log() == batch.phase_log()
        assert live.save() == batch.save() == lazy.save()
        on = whole[:, dc.EST_COLUMNS.index("on_bottom")]
        if name.startswith("joined"):
            flags = whole[:, dc.EST_COLUMNS.index("flags")].astype(int)
            assert on.all() and flags[0] & lib.DRILLCPP_FLAG_WARM_START
            # the sudden slip is first refused as spikes (held values), then runs as data
            assert (flags[200:260] & (lib.DRILLCPP_FLAG_SPIKE | lib.DRILLCPP_FLAG_TORQUE_SCALE)).any()
        else:
            assert (on == 1).any() and (on == 0).any()     # both ends of the log were observed


def test_profile_and_set_state_see_the_whole_string():
    case, _ = _cases()["1 m"]
    meas = _log(case, 8.0)
    with dc.Observer(case) as batch, dc.Observer(case) as live:
        batch.run(meas[:300])
        for r in meas[:300]:
            live.update(*r)                      # the last one left work deferred
        for which in ("omega", "tau"):
            assert np.array_equal(live.profile(which), batch.profile(which))
        # set_state after a deferred update replaces the state the deferred work would have reached
        n = live.nodes
        omega, tau = np.full(n, 5.0), np.linspace(9000.0, 0.0, n)
        live.update(*meas[300])
        batch.run(meas[300:301])
        live.set_state(omega, tau)
        batch.set_state(omega, tau)
        a = np.asarray(live.run(meas[301:400])).copy()
        b = np.asarray(batch.run(meas[301:400])).copy()
        assert np.array_equal(a, b, equal_nan=True)
        assert live.save() == batch.save()
