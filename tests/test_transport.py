"""Lossless transport and junction reflection/transmission (MODEL.md §3, §7, §11)."""
import math

import numpy as np
import pytest

import drillcpp as dc
from conftest import vertical_survey

# Three sections with different impedances (zeta = J sqrt(G rho)) and wave speeds.
SECTIONS = [
    dict(name="dp", length_m=1000.0, od_m=0.127, id_m=0.1086, shear_modulus_Pa=61e9, density_kg_m3=7850.0),
    dict(name="hwdp", length_m=600.0, od_m=0.127, id_m=0.0762, shear_modulus_Pa=70e9, density_kg_m3=7850.0),
    dict(name="dc", length_m=400.0, od_m=0.171, id_m=0.0714, shear_modulus_Pa=61e9, density_kg_m3=8000.0),
]
RAMP, PLATEAU = 0.02, 0.06  # pulse: 0 -> 1 rad/s in RAMP, hold PLATEAU, back to 0 in RAMP
T0 = 0.05


def props(s):
    J = math.pi * (s["od_m"] ** 4 - s["id_m"] ** 4) / 32
    c = math.sqrt(s["shear_modulus_Pa"] / s["density_kg_m3"])
    return J * math.sqrt(s["shear_modulus_Pa"] * s["density_kg_m3"]), c


def pulse_case(cells=4000):
    secs = [dc.Section(**s) for s in SECTIONS]
    L = sum(s.length_m for s in secs)
    travel = sum(s["length_m"] / props(s)[1] for s in SECTIONS)
    pts = [[0.0, 0.0], [T0, 0.0], [T0 + RAMP, 1.0], [T0 + RAMP + PLATEAU, 1.0], [T0 + 2 * RAMP + PLATEAU, 0.0]]
    return dc.Case(
        sections=secs, survey=vertical_survey(L),
        top_drive=dc.TopDrive(mode="speed", setpoint_rpm=[[t, v / dc.RPM] for t, v in pts], setpoint_filter_s=0.0),
        # one internal step per sample, so timing is resolved to the step
        numerics=dc.Numerics(cells=cells, sample_s=travel / cells),
    ), travel


def test_pulse_crosses_in_travel_time_with_amplitude_intact():
    case, travel = pulse_case()
    with dc.Simulator(case) as sim:
        dt = sim.info("dt")
        assert sim.info("steps_per_sample") == 1
        out = sim.run(int((travel + 0.2) / sim.sample_s))
    t, w_bit = out[:, 0], out[:, 4]
    # Arrival: first moment of the pulse at the bit against that of the input.
    centre_in = T0 + RAMP + PLATEAU / 2
    arriving = t < T0 + travel + 0.15  # before the first reflection off the bit returns
    centre_bit = np.sum(t[arriving] * w_bit[arriving]) / np.sum(w_bit[arriving])
    assert abs(centre_bit - centre_in - travel) <= dt
    # Plateau amplitude: free end doubles the velocity; each junction transmits 2/(1+Z).
    (z1, _), (z2, _), (z3, _) = [props(s) for s in SECTIONS]
    expected = 2 * (2 / (1 + z2 / z1)) * (2 / (1 + z3 / z2))
    plateau = w_bit[arriving].max()
    assert plateau == pytest.approx(expected, rel=1e-9)  # exact transport: no numerical diffusion
    # and the plateau is flat (not a smeared peak)
    assert np.sum(np.abs(w_bit - expected) < 1e-9 * expected) * dt > 0.8 * PLATEAU


def test_junction_reflection_and_transmission():
    case, travel = pulse_case()
    (z1, c1), (z2, c2), _ = [props(s) for s in SECTIONS]
    Z = z2 / z1
    with dc.Simulator(case) as sim:
        # Reflected wave back at the top: tau(0) = zeta1 (omega_TD - beta0) with omega_TD = 0.
        t_back = T0 + 2 * RAMP + PLATEAU + 2 * 1000.0 / c1
        out = sim.run(int((t_back + 0.1) / sim.sample_s))
        t, tau_top = out[:, 0], out[:, 3]
        window = (t > t_back - PLATEAU - RAMP) & (t < t_back + 0.05)
        reflected = tau_top[window][np.argmax(np.abs(tau_top[window]))]
        # incident alpha = 2 (velocity 1); reflected beta0 = 2 R, so tau(0) = -2 R zeta1
        assert -reflected / (2 * z1) == pytest.approx((1 - Z) / (1 + Z), rel=0.01)
        # Transmitted wave inside section 2: velocity plateau = T = 2/(1+Z).
        sim.reset()
        t_mid = T0 + RAMP + PLATEAU / 2 + 1000.0 / c1 + 300.0 / c2
        sim.run(int(round(t_mid / sim.sample_s)))
        x, w = sim.profile("x"), sim.profile("omega")
        in_sec2 = (x > 1000.0) & (x < 1600.0)
        assert w[in_sec2].max() == pytest.approx(2 / (1 + Z), rel=0.01)
