"""Shared case builders. Every test runs the real library through cffi."""

import signal

import pytest

import drillcpp as dc

PIPE = dict(od_m=0.146529, id_m=0.123024, shear_modulus_Pa=61e9, density_kg_m3=7850.0)


def well_b_survey():
    """MODEL.md §11: inclination linear in MD from 0 at 500 m to 60 deg at 1600 m, then 60."""
    return dc.Survey([0.0, 500.0, 1600.0, 3000.0], [0.0, 0.0, 60.0, 60.0], [0.0] * 4)


def well_b_case(cells=1000, **friction):
    """The static-check case of MODEL.md §11 (2018 paper's Well B parameters)."""
    f = dict(normal_force="weight-only", mu_static=0.3, mu_kinetic=0.195, omega_threshold_rad_s=1.0,
             viscous_damping_1_s=0.0)
    f.update(friction)
    return dc.Case(
        sections=[
            dc.Section(name="drill pipe", length_m=2270.0, **PIPE, contact_radius_m=0.0732645, area_m2=4.9762e-3),
            dc.Section(name="collars", length_m=230.0, od_m=0.2, id_m=0.07, shear_modulus_Pa=61e9,
                       density_kg_m3=7850.0, contact_radius_m=0.0971289, polar_moment_m4=4.7067e-4,
                       area_m2=0.0228662),
        ],
        survey=well_b_survey(),
        friction=dc.Friction(**f),
        numerics=dc.Numerics(cells=cells, sample_s=0.01),
    )


def vertical_survey(length):
    return dc.Survey([0.0, length + 100.0], [0.0, 0.0], [0.0, 0.0])


@pytest.fixture
def wellb():
    return well_b_case()


# The physics tests (analytic answers, independent implementations, conservation,
# published numbers): `make test` also runs these against a library built
# without clones for -march=x86-64-v3 (`pytest -m physics`, docs/TESTING.md
# "Every instruction set"), so the AVX2 code is exercised on any test machine.
PHYSICS_MODULES = {
    "test_transport", "test_convergence", "test_references", "test_lumped_reference", "test_survey",
    "test_bit", "test_axial", "test_modes_static", "test_controllers", "test_observer", "test_live_update",
    "test_paper_scenario", "test_physics_mutants", "test_checkpoint", "test_observer_drift", "test_observer_split",
    "test_formation_changes", "test_observer_depth",
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.module is not None and item.module.__name__.rsplit(".", 1)[-1] in PHYSICS_MODULES:
            item.add_marker(pytest.mark.physics)


def pytest_configure(config):
    """The Ctrl-C tests send SIGINT to child processes. A suite started in the
    background by a shell without job control inherits SIGINT ignored, the
    children inherit that, and Python then never raises KeyboardInterrupt in
    them (they hung until the tests' timeouts). A handler, unlike an ignore,
    is reset to the default at exec, so every child gets Python's own."""
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
