"""The library against the independent implementations kept in bench/:
bench/numpy_ref.py (the whole scheme in NumPy: source, transport, junction,
PI top drive, free bit). bench/c_reference.c, the hand-written C transport
loop, is compared with the library's kernel by the C++ test
tests/cpp/test_reference.cpp (meson test)."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc

sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))
import numpy_ref as ref  # noqa: E402

G_ACC = 9.81  # the library's default gravity (CaseSpec::gravity)


def reference_case(cells):
    """The numpy_ref scheme as a library case. numpy_ref gives every node the same
    friction capacity CAP (velocity change per step per unit mu); the library
    computes it as r_o F_N dt / (rho J), so a horizontal weight-only well with
    F_N = g A rho and r_o = CAP J / (g A dt) reproduces it."""
    dt, per, _ = ref.grid(cells)
    assert sum(per) == cells
    secs = []
    for L, od, idd in ref.SECTIONS:
        J = math.pi * (od ** 4 - idd ** 4) / 32
        A = math.pi * (od ** 2 - idd ** 2) / 4
        secs.append(dc.Section(length_m=L, od_m=od, id_m=idd, shear_modulus_Pa=ref.G, density_kg_m3=ref.RHO,
                               contact_radius_m=ref.CAP * J / (G_ACC * A * dt)))
    return dc.Case(
        sections=secs,
        survey=dc.Survey([0.0, 2000.0], [90.0, 90.0], [0.0, 0.0]),
        friction=dc.Friction(normal_force="weight-only", mu_static=ref.MU_S, mu_kinetic=ref.MU_K,
                             omega_threshold_rad_s=ref.OMEGA_C, viscous_damping_1_s=ref.K_T),
        top_drive=dc.TopDrive(mode="pi", inertia_kg_m2=ref.J_TD, kp_Nm_s_rad=ref.KP, ki_Nm_rad=ref.KI,
                              setpoint_rpm=[[0.0, 0.0], [5.0, ref.SETPOINT / dc.RPM]], setpoint_filter_s=ref.FILTER_S),
        numerics=dc.Numerics(cells=cells, sample_s=dt),  # one internal step per sample
    ), dt


def test_library_matches_numpy_reference():
    """Same scheme, same grid (350 cells: 310 + 40, exact): top-drive speed at every
    step and the final omega profile agree to 1e-9 rad/s (round-off only; the speeds
    are O(7 rad/s), friction keeps the string sliding, so nothing amplifies it)."""
    cells, duration = 350, 8.0
    steps, w_ref, alpha, beta = ref.simulate(cells, duration, record=True)
    case, dt = reference_case(cells)
    with dc.Simulator(case) as sim:
        assert sim.info("steps_per_sample") == 1 and sim.info("dt") == pytest.approx(dt, rel=1e-12)
        out = sim.run(steps)
        w_lib = sim.profile("omega")
    w_prof = np.concatenate([0.5 * (a + b) for a, b in zip(alpha, beta)])
    assert out[-1, 0] == pytest.approx(steps * dt, rel=1e-12)
    assert w_ref.max() > 6.0  # the string was spun up to ~65 RPM
    np.testing.assert_allclose(out[:, 1], w_ref, rtol=0, atol=1e-9)
    assert w_lib.shape == w_prof.shape
    np.testing.assert_allclose(w_lib, w_prof, rtol=0, atol=1e-9)
