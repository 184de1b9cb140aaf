"""Stick-slip mitigation controllers ([top_drive] mode impedance, softtorque;
docs/CONTROLLERS.md) on the real library. The top's reflection coefficient is
checked against the laws in tests/cpp/test_core.cpp; here: Well B."""
import math
import os

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import sweeps

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WELL_B = os.path.join(ROOT, "cases", "well_b.toml")


def well_b(mode, engage_s=10.0, **td):
    c = dc.Case.load(WELL_B)
    c.top_drive.mode = mode
    if mode != "pi":
        c.top_drive.engage_s = engage_s
    for k, v in td.items():
        setattr(c.top_drive, k, v)
    return c


@pytest.fixture(scope="module")
def runs():
    """Well B as shipped (start-up to 40 RPM), 120 s, under each controller (engaged at 10 s)."""
    return {m: dc.simulate(well_b(m), 120.0) for m in ("pi", "impedance", "softtorque")}


def test_well_b_stick_slip_removed_at_40_rpm(runs):
    """PI stick-slips (ssi 1.43 over 100-120 s); impedance removes it (0.00),
    softtorque too (0.26: the bit never stops, a residual vibration outside its band)."""
    ssi = {m: out["ssi"][-1] for m, out in runs.items()}
    print("Well B, 40 RPM, ssi over the last 20 s:", {m: round(v, 3) for m, v in ssi.items()})
    assert ssi["pi"] > 1.3
    assert ssi["impedance"] < 0.05
    assert ssi["softtorque"] < 0.3
    for m in ("impedance", "softtorque"):
        w = runs[m]["omega_bit_rad_s"][runs[m]["t_s"] > 80]
        assert w.min() > 1.0  # the bit never stops
        assert w.mean() == pytest.approx(40 * dc.RPM, rel=0.01)  # the set point is kept on average
        assert runs[m]["omega_td_rad_s"][-3000:].mean() == pytest.approx(40 * dc.RPM, rel=0.01)
    # the surface torque stops swinging
    rng = {m: np.ptp(out["tau_top_Nm"][out["t_s"] > 80]) for m, out in runs.items()}
    assert rng["impedance"] < 0.05 * rng["pi"] and rng["softtorque"] < 0.6 * rng["pi"]


def test_before_engagement_it_is_the_pi(runs):
    pi, imp = runs["pi"], runs["impedance"]
    n = int(round(10.0 / 0.01)) - 1  # rows before 10 s
    assert np.array_equal(pi[:n], imp[:n], equal_nan=True)
    assert not np.array_equal(pi[n + 5], imp[n + 5])
    # engaged bumplessly: no jump of the top-drive speed at 10 s
    w = imp["omega_td_rad_s"]
    assert abs(w[n + 1] - w[n]) < 0.05


def engagement_row(out, pi):
    """The first output row where a run leaves the PI's (its controller engaged in the step before)."""
    a, b = np.asarray(out), np.asarray(pi)
    same = ((a == b) | (np.isnan(a) & np.isnan(b))).all(axis=1)
    return int(np.argmin(same)) if not same.all() else None


@pytest.fixture(scope="module")
def from_rest():
    """Well B from rest to 40 RPM, 150 s: the PI, and each mitigation controller with
    the default engage_s = 0 (it engages by itself once the string turns)."""
    case = dc.Case.load(WELL_B)
    out = {"pi": dc.simulate(case, 150.0)}
    for m in ("impedance", "softtorque"):
        c = case.copy()
        c.top_drive.mode = m
        out[m] = dc.simulate(c, 150.0)
    return out


@pytest.mark.parametrize("mode", ["impedance", "softtorque"])
def test_from_rest_starts_as_the_pi_then_takes_over(from_rest, mode):
    """A driller who switches the mitigation on before rotating gets the PI's start:
    the PI winds the string up (a matched top would give way to it: it holds only
    zeta_1 omega_f = 2.1 kN m against a 19.5 kN m break-off, and took ~80 s), and the
    controller engages once the string turns. Then it keeps the set point on average."""
    pi, out = from_rest["pi"], from_rest[mode]
    t, w = out["t_s"], out["omega_bit_rad_s"] / dc.RPM
    w_pi = pi["omega_bit_rad_s"] / dc.RPM
    start_pi, start = t[np.argmax(w_pi > 1.0)], t[np.argmax(w > 1.0)]
    i = engagement_row(out, pi)
    assert i is not None, "never engaged"
    t_e = t[i]
    print(f"{mode}: bit turns at {start:.2f} s (PI {start_pi:.2f} s), engaged at {t_e:.2f} s")
    # the bit starts turning (> 1 RPM) when it does under the PI, within 0.1 s (10 samples):
    # nothing but the PI acts before the string turns
    assert abs(start - start_pi) <= 0.1
    assert t_e > start_pi
    # it takes over once the string turns: within one first-mode period (8.0 s) of the bit's start
    assert t_e < start_pi + 8.0
    # no overshoot beyond the PI's: the engagement is bumpless, so the first slip, which the
    # PI starts, is all the overshoot there is; margin 5 % of the set point (2 RPM)
    assert w.max() <= w_pi.max() + 2.0
    # from 30 s after engagement the mean bit speed is the set point within 5 %
    late = t >= t_e + 30.0
    assert t[-1] - t_e >= 60.0
    assert np.mean(w[late]) == pytest.approx(40.0, rel=0.05)
    # and the controller does its job: impedance removes the stick-slip (ssi 0.00), softtorque
    # leaves its residual vibration (0.24; the bit never stops), the PI stick-slips (1.4)
    assert from_rest["pi"]["ssi"][-1] > 1.0
    assert out["ssi"][-1] < (0.05 if mode == "impedance" else 0.3)
    assert w[late].min() > 10.0


def test_rpm_floor_of_each_controller():
    """Where a controller cannot remove stick-slip: below the side friction's stick
    threshold (Well B: omega_c = 1.5 rad/s = 14.3 RPM) every element is held at any
    speed, so none can (10 RPM); at 30 RPM both controllers do, the PI only above 110 RPM."""
    maps = dc.stick_slip_map(dc.Case.load(WELL_B), [10.0, 30.0, 120.0], rop_m_h=[0.0],
                             top_drive=["pi", "impedance", "softtorque"], workers=2)
    ssi = {m: r["ssi"] for m, r in maps.items()}
    print("Well B map ssi at 10, 30, 120 RPM:", {m: np.round(v, 2).tolist() for m, v in ssi.items()})
    assert ssi["pi"][0] > 1 and ssi["pi"][1] > 1 and ssi["pi"][2] < 0.3
    for m in ("impedance", "softtorque"):
        assert ssi[m][0] > 1 and ssi[m][1] < 0.3 and ssi[m][2] < 0.3
    assert sweeps.boundary_rpm(maps["impedance"]) == {0.0: 30.0}
    assert sweeps.boundary_rpm(maps["pi"]) == {0.0: 120.0}


def test_observer_unaffected(runs):
    """The observer sees the top drive only through measured speed and torque: under
    the impedance controller it tracks the bit and tunes mu_k as under the PI. mu_s
    stays where the one start-up left it: without stick-slip it is not excited
    (mu_excited = 1, kinetic only), which the observer reports and holds."""
    truth = runs["impedance"]
    c = well_b("impedance")
    c.observer.mu_static, c.observer.mu_kinetic = 0.25, 0.15
    est = dc.estimate(c, truth)
    late = truth["t_s"] > 60
    err = np.sqrt(np.mean((est["omega_bit_rad_s"][late] - truth["omega_bit_rad_s"][late]) ** 2))
    assert err < 0.05
    assert est["mu_kinetic"][-1] == pytest.approx(0.195, rel=0.02)
    assert est["mu_excited"][-1] == 1
    assert np.mean(est["health"][late] == 0) > 0.8


def test_mode_choices_keep_their_ids_and_keys():
    info = {k.key: k for k in dc.case.KEYS if k.table == "top_drive"}
    assert info["mode"].choices == ("pi", "speed", "torque", "impedance", "softtorque")
    assert lib_id("TD_MODE") == 6 and lib_id("TD_IMPEDANCE") == 57 and lib_id("TD_ENGAGE") == 61
    for key, unit in (("impedance_Nm_s_rad", "N m s/rad"), ("speed_loop_s", "s"), ("band_hz", "Hz"),
                      ("band_q", ""), ("engage_s", "s")):
        assert info[key].unit == unit and info[key].doc
    assert info["band_q"].default == 0.3 and math.isnan(dc.case.KEYS[0].default)


def lib_id(name):
    return getattr(dc.lib, f"DRILLCPP_P_{name}")


def test_tuning_from_the_string():
    """Defaults: Z = the top section's impedance zeta = J sqrt(G rho); the first mode from
    the sections (Well B: 0.786 rad/s, tan(w t1) tan(w t2) = z1/z2); a given Z is used."""
    case = well_b("impedance")
    with dc.Simulator(case) as sim:
        J = math.pi * (0.146529 ** 4 - 0.123024 ** 4) / 32
        assert sim.info("td_impedance") == pytest.approx(J * math.sqrt(61e9 * 7850), rel=1e-12)
        w = sim.info("first_mode")
        c = math.sqrt(61e9 / 7850)
        zc = 4.7067e-4 * math.sqrt(61e9 * 7850)
        assert math.tan(w * 2270 / c) * math.tan(w * 230 / c) == pytest.approx(J * math.sqrt(61e9 * 7850) / zc,
                                                                                rel=1e-6)
        assert w == pytest.approx(0.786, abs=1e-3)
    case.top_drive.impedance_Nm_s_rad = 2000.0
    with dc.Simulator(case) as sim:
        assert sim.info("td_impedance") == 2000.0


def test_bad_controller_values():
    for key, value in (("band_q", 0.0), ("impedance_Nm_s_rad", -1.0), ("engage_s", -1.0), ("band_hz", 1e3)):
        c = well_b("softtorque")
        setattr(c.top_drive, key, value)
        with pytest.raises(dc.CaseError, match=key):
            dc.Simulator(c)
