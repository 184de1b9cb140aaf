"""Soft-string normal force on a 3-D survey against an independent calculation.

Independent pieces: wellpathpy's minimum-curvature station positions validate
a Rodrigues-rotation interpolation of the tangent written here (not the
library's slerp); tension and the Johancsik normal force are then computed in
numpy by finite differences and compared with the library's profile."""
import math

import numpy as np
import pytest
import wellpathpy

import drillcpp as dc

MD = np.array([0.0, 400.0, 900.0, 1300.0, 1700.0, 2100.0])
INC = np.array([0.0, 0.0, 30.0, 55.0, 70.0, 70.0])
AZI = np.array([0.0, 0.0, 40.0, 95.0, 150.0, 150.0])
G, RHO, MUD = 9.81, 7850.0, 1300.0
SECS = [dict(name="dp", length_m=1800.0, od_m=0.127, id_m=0.1086), dict(name="dc", length_m=200.0, od_m=0.171, id_m=0.0714)]


def tangent(inc_deg, azi_deg):
    i, a = np.radians(inc_deg), np.radians(azi_deg)
    return np.array([np.sin(i) * np.cos(a), np.sin(i) * np.sin(a), np.cos(i)])


def interp_tangent(md):
    """Minimum curvature: rotate t1 about t1 x t2 by the fraction of the dogleg."""
    k = int(np.clip(np.searchsorted(MD, md, side="right") - 1, 0, len(MD) - 2))
    t1, t2 = tangent(INC[k], AZI[k]), tangent(INC[k + 1], AZI[k + 1])
    beta = math.acos(np.clip(t1 @ t2, -1, 1))
    s = (md - MD[k]) / (MD[k + 1] - MD[k])
    if beta < 1e-12:
        return t1
    axis = np.cross(t1, t2) / math.sin(beta)
    th = s * beta
    return t1 * math.cos(th) + np.cross(axis, t1) * math.sin(th) + axis * (axis @ t1) * (1 - math.cos(th))


def test_interpolation_matches_wellpathpy_positions():
    tvd, north, east, _ = wellpathpy.mincurve.minimum_curvature(MD, INC, AZI)
    x = np.linspace(0, MD[-1], 84001)
    t = np.array([interp_tangent(m) for m in x])
    pos = np.concatenate([np.zeros((1, 3)), np.cumsum(0.5 * (t[1:] + t[:-1]) * np.diff(x)[:, None], axis=0)])
    idx = [np.argmin(np.abs(x - m)) for m in MD]
    assert np.allclose(pos[idx, 0], north, atol=1e-3)
    assert np.allclose(pos[idx, 1], east, atol=1e-3)
    assert np.allclose(pos[idx, 2], tvd, atol=1e-3)


def independent_normal_force(x, wob):
    """F_N = |w_b (z - (z.t) t) + T dt/ds|, T(x) = int_x^L w_b cos(inc) - WOB."""
    # the junction node appears twice: the first copy belongs to the pipe
    in_pipe = np.arange(x.size) <= np.argmax(x >= 1800.0)
    area = np.where(in_pipe, math.pi / 4 * (0.127 ** 2 - 0.1086 ** 2), math.pi / 4 * (0.171 ** 2 - 0.0714 ** 2))
    wb = G * area * (RHO - MUD)
    h = 1e-3
    t = np.array([interp_tangent(m) for m in x])
    dt = np.array([(interp_tangent(m + h) - interp_tangent(m - h)) / (2 * h) for m in x])
    f = wb * t[:, 2]
    T = np.concatenate([np.cumsum((0.5 * (f[1:] + f[:-1]) * np.diff(x))[::-1])[::-1], [0.0]]) - wob
    z = np.array([0.0, 0.0, 1.0])
    grav = wb[:, None] * (z[None, :] - t[:, 2:3] * t)
    return np.linalg.norm(grav + T[:, None] * dt, axis=1), T


@pytest.mark.parametrize("wob", [0.0, 120e3])
def test_soft_string_normal_force_3d(wob):
    case = dc.Case(
        sections=[dc.Section(shear_modulus_Pa=61e9, density_kg_m3=RHO, **s) for s in SECS],
        survey=dc.Survey(MD.tolist(), INC.tolist(), AZI.tolist()),
        friction=dc.Friction(normal_force="soft-string", mud_density_kg_m3=MUD, mu_static=0.3, mu_kinetic=0.2),
        numerics=dc.Numerics(cells=2000, sample_s=0.01),
        drilling=dc.Drilling(bit_depth_m=2000.0, hole_depth_m=2000.0, wob_kN=wob / 1e3),
    )
    with dc.Simulator(case) as sim:
        sim.step()  # on bottom from the start: WOB applies
        x, fn, T = sim.profile("x"), sim.profile("normal_force"), sim.profile("tension")
    fn_ref, T_ref = independent_normal_force(x, wob)
    # the same trapezoid from the bit up on the same tangents: equal to rounding
    # (measured 6e-11 N on 4e5 N; the rectangle rule is off by tens of N)
    assert np.allclose(T, T_ref, rtol=1e-9, atol=1e-6)
    # away from stations (where the curvature jumps) the two agree closely
    away = np.min(np.abs(x[:, None] - MD[None, :]), axis=1) > 2.0
    assert np.allclose(fn[away], fn_ref[away], rtol=2e-3, atol=0.5)
    assert away.mean() > 0.99
    # the tension term matters here: soft-string is far from weight-only in the curved part
    sin_inc = np.linalg.norm(np.array([interp_tangent(m) for m in x])[:, :2], axis=1)
    wb = G * (RHO - MUD) * math.pi / 4 * (0.127 ** 2 - 0.1086 ** 2)
    build = (x > 450) & (x < 1600)
    assert np.max(np.abs(fn[build] - wb * sin_inc[build]) / (wb * sin_inc[build] + 1.0)) > 0.5
