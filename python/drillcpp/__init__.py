"""drillcpp: real-time torsional drill-string model (Auriol, Aarsnes & Shor, ACC 2020)."""
from ._lib import DrillcppError, DrillcppWarning, ffi, lib
from .case import (Bit, Case, CaseError, Drilling, Friction, Numerics, ObserverSettings, Section, Survey,
                   TopDrive, bit_coefficients, RPM, DEG, M_H)
from .estimate import estimate
from .observer import EST_COLUMNS, FLAGS, HEALTH, MEAS_COLUMNS, PHASES, Observer, flag_names
from .simulator import COLUMNS, Simulator, simulate

__version__ = ffi.string(lib.drillcpp_version_string()).decode()

__all__ = ["DrillcppWarning", "EST_COLUMNS", "FLAGS", "HEALTH", "flag_names", "MEAS_COLUMNS", "PHASES", "Observer", "estimate", "Bit", "Case", "CaseError", "COLUMNS", "DrillcppError", "Drilling", "Friction", "Numerics",
           "ObserverSettings", "Section", "Simulator", "Survey", "TopDrive", "bit_coefficients", "simulate",
           "RPM", "DEG", "M_H"]
