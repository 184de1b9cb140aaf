"""drillcpp: real-time torsional drill-string model (Auriol, Aarsnes & Shor, ACC 2020).

SI throughout (s, m, rad, rad/s, N, N m, kg, Pa); case-file keys and column
names carry their unit (``sample_s``, ``omega_bit_rad_s``, ``tau_bit_Nm``).
Results are Tables: numpy arrays with named columns (``out["omega_bit_rad_s"]``,
``out[:, 4]`` alike). Errors are DrillcppError subclasses; figures are in
drillcpp.plotting (``pip install 'drillcpp[plot]'``).

    import drillcpp as dc
    case = dc.Case.load("cases/paper_1750m.toml")
    out = dc.simulate(case, 60.0)          # Table of dc.COLUMNS
    est = dc.estimate(case, out)           # Table of dc.EST_COLUMNS
    res = dc.sweep(case, {"top_drive.setpoint_rpm": [40, 80, 120]})   # one run per point, in parallel
"""
from ._ffi import (DrillcppError, DrillcppWarning, InternalError, InvalidInputError, MissingDependencyError,
                   NumericError, ResourceError, StateError, ffi, lib)
from ._table import COLUMNS, EST_COLUMNS, INPUTS, MEAS_COLUMNS, PROFILE_COLUMNS, Table
from .case import (AxialSettings, Bit, Case, CaseError, Drilling, Friction, Numerics, ObserverSettings, Section, Survey,
                   TopDrive, bit_coefficients)
from .estimate import estimate, with_estimates
from .observer import FLAGS, HEALTH, PHASES, Observer, flag_names
from .operating_points import OperatingPointFit
from .rigstate import RIG_IN_COLUMNS, RIG_OUT_COLUMNS, RigState, rig_states
from .rigstate import STATES as RIG_STATES
from .simulator import Simulator, simulate
from .sweeps import SweepResult, stick_slip_map, sweep
from .units import DEG, M_H, RPM

#: The loaded C library's version, "major.minor.patch" (the package's: one version source, meson.build).
__version__: str = ffi.string(lib.drillcpp_version_string()).decode()

__all__ = [
    # running
    "Case", "Simulator", "simulate", "Observer", "estimate", "OperatingPointFit",
    # rig state (drillcpp.rigstate, docs/RIGSTATE.md)
    "RigState", "rig_states", "RIG_IN_COLUMNS", "RIG_OUT_COLUMNS", "RIG_STATES",
    # sweeps (drillcpp.sweeps): parallel runs, the stick-slip map of a case tuned by an estimate run
    "sweep", "stick_slip_map", "with_estimates", "SweepResult",
    # results
    "Table", "COLUMNS", "EST_COLUMNS", "MEAS_COLUMNS", "INPUTS", "PROFILE_COLUMNS",
    "FLAGS", "HEALTH", "PHASES", "flag_names",
    # case description
    "AxialSettings", "Bit", "Drilling", "Friction", "Numerics", "ObserverSettings", "Section", "Survey", "TopDrive",
    "bit_coefficients", "RPM", "DEG", "M_H",
    # errors and warnings
    "DrillcppError", "CaseError", "InvalidInputError", "StateError", "NumericError", "ResourceError",
    "InternalError", "MissingDependencyError", "DrillcppWarning",
]
