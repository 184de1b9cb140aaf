"""The case description: sections, survey, friction, top drive, numerics, bit,
drilling and observer settings; loading and saving TOML case files; building
the C case handle.

Units follow the key names (SI unless the key says otherwise: ``_rpm``,
``_deg``, ``_m_h``, ``_kN``). Values are converted to SI here, at the edge.
"""
from __future__ import annotations

import copy
import csv
import dataclasses
import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from ._lib import DrillcppError, check, ffi, lib

RPM = 2.0 * math.pi / 60.0
DEG = math.pi / 180.0
M_H = 1.0 / 3600.0


class CaseError(DrillcppError):
    """A case description that cannot be used (names the field)."""


def _float(where: str, v) -> float:
    """A TOML number as a float; an integer beyond the float range names the field."""
    try:
        return float(v)
    except OverflowError:
        raise CaseError(f"{where} = {v!r} is beyond the range of a float") from None


def _pairs(name: str, value) -> list[list[float]]:
    """Schedules are (time, value) pairs; a bare number means constant."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return [[0.0, float(value)]]
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise CaseError(f"{name} must be a list of [time_s, value] pairs, got {value!r}") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise CaseError(f"{name} must be a list of [time_s, value] pairs, got {value!r}")
    return arr.tolist()


@dataclass
class Section:
    length_m: float
    od_m: float
    id_m: float
    shear_modulus_Pa: float
    density_kg_m3: float
    name: str = ""
    contact_radius_m: Optional[float] = None
    polar_moment_m4: Optional[float] = None
    area_m2: Optional[float] = None


@dataclass
class Survey:
    md_m: list
    inclination_deg: list
    azimuth_deg: list
    file: Optional[str] = None

    @classmethod
    def from_csv(cls, path: str) -> "Survey":
        """Stations from a CSV file. With a header line the columns are found BY
        NAME (any order, other columns ignored): md_m (or md_ft, converted with
        1 ft = 0.3048 m), inclination_deg and azimuth_deg. Without a header the
        first three columns are md [m], inclination [deg], azimuth [deg]."""
        where = f"[survey] file {path}"
        if os.path.isdir(path):
            raise CaseError(f"{where} is a directory, not a CSV file")
        if os.path.exists(path) and not os.path.isfile(path):
            raise CaseError(f"{where} is not a regular file (a device or pipe would be read forever)")
        if os.path.isfile(path) and os.path.getsize(path) > 64 * 2**20:
            raise CaseError(f"{where} is {os.path.getsize(path) / 2**20:.0f} MiB: not a survey (max 64 MiB)")
        try:
            with open(path, newline="", encoding="utf-8") as f:
                rows = [(n, r) for n, r in enumerate(csv.reader(f), start=1)
                        if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
        except OSError as e:
            raise CaseError(f"[survey] file: cannot read {path}: {e.strerror}") from None
        except (UnicodeDecodeError, csv.Error) as e:
            raise CaseError(f"{where} is not a readable CSV text file: {e}") from None
        cols, scale = [0, 1, 2], 1.0  # md, inclination, azimuth: by position
        if rows and not _is_number(rows[0][1][0]):
            cols, scale = _survey_header(where, rows[0][1])
            rows = rows[1:]
        if not rows:
            raise CaseError(f"{where} has no stations")
        data = np.empty((len(rows), 3))
        names = ["md", "inclination_deg", "azimuth_deg"]
        for k, (line, r) in enumerate(rows):
            if len(r) <= max(cols):
                raise CaseError(f"{where} line {line}: {len(r)} values, needs md, inclination_deg and azimuth_deg")
            for m, c in enumerate(cols):
                try:
                    data[k, m] = float(r[c])
                except ValueError:
                    raise CaseError(f"{where} line {line}: {names[m]} = {r[c].strip()[:40]!r} is not a number") from None
        data[:, 0] *= scale
        return cls(data[:, 0].tolist(), data[:, 1].tolist(), data[:, 2].tolist(), file=path)


SURVEY_UNITS = {"md_m": 1.0, "md_ft": 0.3048}  # measured depth columns a survey file may use


def _survey_header(where: str, header: list) -> tuple[list, float]:
    """Column indices of md, inclination, azimuth in a survey header, and the md scale to metres."""
    names = [h.strip().lower() for h in header]
    dup = sorted({n for n in names if n and names.count(n) > 1})
    if dup:
        raise CaseError(f"{where}: the header names {', '.join(dup)} more than once")
    md = [n for n in names if n in SURVEY_UNITS]
    if len(md) > 1:
        raise CaseError(f"{where}: the header has both {' and '.join(md)}: keep one")
    if not md:
        other = [n for n in names if n.startswith("md")]
        hint = (f" ({other[0]!r}: a unit this reader does not know; use md_m, or md_ft to convert from feet)"
                if other else "")
        raise CaseError(f"{where}: the header needs a measured-depth column md_m or md_ft{hint}, "
                        f"got {', '.join(names)}")
    for need in ("inclination_deg", "azimuth_deg"):
        if need not in names:
            similar = [n for n in names if n.startswith(need.split("_")[0][:3])]
            hint = f" ({similar[0]!r}: angles must be in degrees, named {need})" if similar else ""
            raise CaseError(f"{where}: the header needs a column {need}{hint}, got {', '.join(names)}")
    return [names.index(md[0]), names.index("inclination_deg"), names.index("azimuth_deg")], SURVEY_UNITS[md[0]]


def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


@dataclass
class Friction:
    normal_force: str = "weight-only"  # or "soft-string"
    mud_density_kg_m3: float = 0.0
    mu_static: float = 0.0
    mu_kinetic: float = 0.0
    omega_threshold_rad_s: float = 0.1
    viscous_damping_1_s: float = 0.0


@dataclass
class TopDrive:
    mode: str = "pi"  # "pi", "speed" or "torque"
    inertia_kg_m2: float = 2900.0
    kp_Nm_s_rad: float = 38e3
    ki_Nm_rad: float = 100e3
    setpoint_rpm: Any = field(default_factory=lambda: [[0.0, 60.0]])
    setpoint_filter_s: float = 1.0
    torque_Nm: Any = field(default_factory=lambda: [[0.0, 0.0]])


@dataclass
class Numerics:
    cells: Optional[int] = None
    cell_size_m: Optional[float] = None
    sample_s: float = 0.01
    duration_s: float = 60.0


@dataclass
class Bit:
    a1_N: Optional[float] = None
    a2_Nm: Optional[float] = None
    omega_threshold_rad_s: float = 0.1
    # Physical alternative (MODEL.md §8): a1 = pi a^2 eps, a2 = mu_gamma a^2 l sigma.
    radius_m: Optional[float] = None
    specific_energy_Pa: Optional[float] = None
    mu_gamma: Optional[float] = None
    wear_flat_m: Optional[float] = None
    contact_stress_Pa: Optional[float] = None

    def coefficients(self) -> tuple[float, float]:
        phys = [self.radius_m, self.specific_energy_Pa, self.mu_gamma, self.wear_flat_m, self.contact_stress_Pa]
        if any(v is not None for v in phys):
            if self.a1_N is not None or self.a2_Nm is not None:
                raise CaseError("bit: give either a1_N and a2_Nm or the physical bit parameters, not both")
            if any(v is None for v in phys):
                raise CaseError("bit: the physical parameters need radius_m, specific_energy_Pa, mu_gamma, "
                                "wear_flat_m and contact_stress_Pa")
            return bit_coefficients(*phys)
        return (self.a1_N or 0.0, self.a2_Nm or 0.0)


def bit_coefficients(radius_m, specific_energy_Pa, mu_gamma, wear_flat_m, contact_stress_Pa):
    """(a1 [N], a2 [N m]) from bit and rock data through the C library."""
    a1 = ffi.new("double *")
    a2 = ffi.new("double *")
    st = lib.drillcpp_bit_params(float(radius_m), float(specific_energy_Pa), float(mu_gamma), float(wear_flat_m),
                                 float(contact_stress_Pa), a1, a2)
    if st != lib.DRILLCPP_OK:
        raise CaseError("bit: physical parameters must be finite, radius and specific energy > 0, others >= 0", st)
    return a1[0], a2[0]


@dataclass
class Drilling:
    rop_m_h: Any = field(default_factory=lambda: [[0.0, 0.0]])
    wob_kN: Any = field(default_factory=lambda: [[0.0, 0.0]])
    bit_depth_m: Optional[float] = None
    hole_depth_m: Optional[float] = None
    ssi_window_s: float = 20.0


@dataclass
class ObserverSettings:
    """The [observer] table: initial estimates and the gains (docs/OBSERVER.md)."""
    mu_static: float = 0.3
    mu_kinetic: float = 0.2
    a1_N: float = 1e6
    a2_Nm: float = 2e3
    input: str = "surface-torque"    # or "motor-torque" (differentiates the speed: noise-sensitive)
    cells: Optional[int] = None      # observer grid; default: the case's
    top_reflection: float = 0.2      # kappa: reflection of the error wave at the top
    input_filter_s: float = 0.02     # first-order filter on measured speed and torque
    inertia_filter_s: float = 0.1    # motor-torque mode: filter of tau_m - J_TD d(omega)/dt
    junction_gain: float = 0.0       # P1
    adapt_time_mu_s: float = 3.0     # time constant of the mu_s, mu_k laws
    adapt_time_bit_s: float = 15.0   # time constant of the a1, a2 laws
    rpm_on_threshold: float = 5.0    # rotating above this top-drive speed
    rop_threshold_m_h: float = 0.5   # axial motion above this block speed
    settle_s: float = 5.0            # on bottom this long before tuning a1, a2
    excitation_window_s: float = 20.0
    excitation_threshold: float = 0.05
    start: str = "auto"              # "auto", "rest" or "steady": the initial state (docs/OBSERVER.md)
    lockup_time_s: float = 10.0      # model bit stuck this long under steady rotation: re-initialise
    max_gap_s: float = 3600.0        # a forward time jump beyond this is refused as a bad timestamp
    dropout_gap_s: float = 0.5       # an interval beyond this between samples is a dropout


_TABLES = {
    "friction": Friction,
    "top_drive": TopDrive,
    "numerics": Numerics,
    "bit": Bit,
    "drilling": Drilling,
    "observer": ObserverSettings,
}


def _fill(cls, table: str, d: Any):
    if not isinstance(d, dict):
        raise CaseError(f"[{table}] must be a table, got {d!r}")
    names = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for k, v in d.items():
        if k not in names:
            raise CaseError(f"[{table}] has an unknown key '{k}' (known: {', '.join(names)})")
        f = names[k]
        if f.type in ("float", "Optional[float]"):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise CaseError(f"[{table}] {k} must be a number, got {v!r}")
            v = _float(f"[{table}] {k}", v)
        elif f.type in ("int", "Optional[int]"):
            # inf and nan are floats too: int() of them would raise OverflowError / ValueError
            if (isinstance(v, bool) or not isinstance(v, (int, float))
                    or (isinstance(v, float) and not (math.isfinite(v) and v.is_integer()))):
                raise CaseError(f"[{table}] {k} must be a whole number, got {v!r}")
            v = int(v)
        elif f.type == "str" and not isinstance(v, str):
            raise CaseError(f"[{table}] {k} must be a string, got {v!r}")
        kwargs[k] = v
    missing = [n for n, f in names.items()
               if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING and n not in kwargs]
    if missing:
        raise CaseError(f"[{table}] is missing {', '.join(missing)}")
    return cls(**kwargs)


@dataclass
class Case:
    sections: list
    survey: Survey
    friction: Friction = field(default_factory=Friction)
    top_drive: TopDrive = field(default_factory=TopDrive)
    numerics: Numerics = field(default_factory=Numerics)
    bit: Bit = field(default_factory=Bit)
    drilling: Drilling = field(default_factory=Drilling)
    observer: ObserverSettings = field(default_factory=ObserverSettings)

    # ---- files ----
    @classmethod
    def load(cls, path: str) -> "Case":
        try:
            with open(path, "rb") as f:
                d = tomllib.load(f)
        except OSError as e:
            raise CaseError(f"cannot read case file {path}: {e.strerror}") from None
        except tomllib.TOMLDecodeError as e:
            raise CaseError(f"case file {path} is not valid TOML: {e}") from None
        except UnicodeDecodeError as e:
            raise CaseError(f"case file {path} is not valid UTF-8: {e}") from None
        return cls.from_dict(d, base_dir=os.path.dirname(os.path.abspath(path)))

    @classmethod
    def from_dict(cls, d: dict, base_dir: str = ".") -> "Case":
        known = {"section", "survey", *_TABLES}
        for k in d:
            if k not in known:
                raise CaseError(f"case file has an unknown table or key '{k}' (known: {', '.join(sorted(known))})")
        secs = d.get("section")
        if not secs or not isinstance(secs, list):
            raise CaseError("case file needs at least one [[section]] table")
        sections = [_fill(Section, f"section {i}", s) for i, s in enumerate(secs)]
        sv = d.get("survey")
        if not isinstance(sv, dict):
            raise CaseError("case file needs a [survey] table (md_m, inclination_deg, azimuth_deg or file)")
        if "file" in sv:
            extra = set(sv) - {"file"}
            if extra:
                raise CaseError(f"[survey] with file = ... takes no other keys (got {', '.join(sorted(extra))})")
            if not isinstance(sv["file"], str) or not sv["file"].strip():
                raise CaseError(f"[survey] file must be the path of a CSV file (a string in quotes), "
                                f"got {sv['file']!r}")
            p = sv["file"] if os.path.isabs(sv["file"]) else os.path.join(base_dir, sv["file"])
            survey = Survey.from_csv(p)
            survey.file = sv["file"]
        else:
            for k in sv:
                if k not in ("md_m", "inclination_deg", "azimuth_deg"):
                    raise CaseError(f"[survey] has an unknown key '{k}'")
            for k in ("md_m", "inclination_deg", "azimuth_deg"):
                if k not in sv or not isinstance(sv[k], list):
                    raise CaseError(f"[survey] {k} must be a list of numbers")
                if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in sv[k]):
                    raise CaseError(f"[survey] {k} must be a list of numbers, got {sv[k]!r}")
            survey = Survey(*([_float(f"[survey] {k}", x) for x in sv[k]]
                              for k in ("md_m", "inclination_deg", "azimuth_deg")))
        kw = {name: _fill(c, name, d[name]) for name, c in _TABLES.items() if name in d}
        return cls(sections=sections, survey=survey, **kw)

    def to_dict(self) -> dict:
        def clean(obj):
            return {k: v for k, v in dataclasses.asdict(obj).items() if v is not None}
        d = {"section": [clean(s) for s in self.sections]}
        # stations inline, so a saved or copied case does not depend on where a survey file was
        d["survey"] = {k: [float(x) for x in getattr(self.survey, k)] for k in ("md_m", "inclination_deg", "azimuth_deg")}
        for name in _TABLES:
            d[name] = clean(getattr(self, name))
        return d

    def save(self, path: str) -> None:
        import tomli_w
        with open(path, "wb") as f:
            tomli_w.dump(self.to_dict(), f)

    def copy(self) -> "Case":
        return copy.deepcopy(self)

    # ---- the C handle ----
    def build_handle(self):
        """A drillcpp_case* owning SI values (freed by the garbage collector)."""
        p = ffi.new("drillcpp_case **")
        check(lib.drillcpp_case_create(p), lib.drillcpp_case_errmsg, ffi.NULL)
        h = ffi.gc(p[0], lib.drillcpp_case_destroy)

        def ok(status):
            check(status, lib.drillcpp_case_errmsg, h)

        idx = ffi.new("size_t *")
        for s in self.sections:
            ok(lib.drillcpp_case_add_section(h, str(s.name).encode(), idx))
            for pid, v in [(lib.DRILLCPP_SEC_LENGTH, s.length_m), (lib.DRILLCPP_SEC_OD, s.od_m),
                           (lib.DRILLCPP_SEC_ID, s.id_m), (lib.DRILLCPP_SEC_SHEAR_MODULUS, s.shear_modulus_Pa),
                           (lib.DRILLCPP_SEC_DENSITY, s.density_kg_m3),
                           (lib.DRILLCPP_SEC_CONTACT_RADIUS, s.contact_radius_m or 0.0),
                           (lib.DRILLCPP_SEC_POLAR_MOMENT, s.polar_moment_m4 or 0.0),
                           (lib.DRILLCPP_SEC_AREA, s.area_m2 or 0.0)]:
                ok(lib.drillcpp_case_set_section(h, idx[0], pid, _num(f"[section {idx[0]}]", v)))
        md = np.ascontiguousarray(self.survey.md_m, dtype=float)
        inc = np.ascontiguousarray(self.survey.inclination_deg, dtype=float) * DEG
        azi = np.ascontiguousarray(self.survey.azimuth_deg, dtype=float) * DEG
        if not (len(md) == len(inc) == len(azi)):
            raise CaseError(f"[survey] md_m, inclination_deg and azimuth_deg must have the same length "
                            f"({len(md)}, {len(inc)}, {len(azi)})")
        ok(lib.drillcpp_case_set_survey(h, len(md), _ptr(md), _ptr(inc), _ptr(azi)))
        fr = self.friction
        models = {"weight-only": 0, "soft-string": 1}
        if fr.normal_force not in models:
            raise CaseError(f"[friction] normal_force must be 'weight-only' or 'soft-string', got {fr.normal_force!r}")
        td = self.top_drive
        modes = {"pi": 0, "speed": 1, "torque": 2}
        if td.mode not in modes:
            raise CaseError(f"[top_drive] mode must be 'pi', 'speed' or 'torque', got {td.mode!r}")
        a1, a2 = self.bit.coefficients()
        num = self.numerics
        if num.cells is not None and num.cell_size_m is not None:
            raise CaseError("[numerics] give either cells or cell_size_m, not both")
        P = lib
        params = [
            (P.DRILLCPP_P_NORMAL_FORCE, models[fr.normal_force]),
            (P.DRILLCPP_P_MUD_DENSITY, fr.mud_density_kg_m3), (P.DRILLCPP_P_MU_STATIC, fr.mu_static),
            (P.DRILLCPP_P_MU_KINETIC, fr.mu_kinetic), (P.DRILLCPP_P_OMEGA_C, fr.omega_threshold_rad_s),
            (P.DRILLCPP_P_VISCOUS_DAMPING, fr.viscous_damping_1_s), (P.DRILLCPP_P_TD_MODE, modes[td.mode]),
            (P.DRILLCPP_P_TD_INERTIA, td.inertia_kg_m2), (P.DRILLCPP_P_TD_KP, td.kp_Nm_s_rad),
            (P.DRILLCPP_P_TD_KI, td.ki_Nm_rad), (P.DRILLCPP_P_TD_FILTER, td.setpoint_filter_s),
            (P.DRILLCPP_P_SAMPLE, num.sample_s), (P.DRILLCPP_P_BIT_A1, a1), (P.DRILLCPP_P_BIT_A2, a2),
            (P.DRILLCPP_P_BIT_OMEGA_C, self.bit.omega_threshold_rad_s),
            (P.DRILLCPP_P_SSI_WINDOW, self.drilling.ssi_window_s),
        ]
        if num.cell_size_m is not None:
            params.append((P.DRILLCPP_P_CELL_SIZE, num.cell_size_m))
        else:
            params.append((P.DRILLCPP_P_CELLS, num.cells if num.cells is not None else 1000))
        if self.drilling.bit_depth_m is not None:
            params.append((P.DRILLCPP_P_BIT_DEPTH, self.drilling.bit_depth_m))
        if self.drilling.hole_depth_m is not None:
            params.append((P.DRILLCPP_P_HOLE_DEPTH, self.drilling.hole_depth_m))
        for pid, v in params:
            ok(lib.drillcpp_case_set(h, pid, float(v)))
        ob = self.observer
        inputs = {"motor-torque": 0, "surface-torque": 1}
        if ob.input not in inputs:
            raise CaseError(f"[observer] input must be 'motor-torque' or 'surface-torque', got {ob.input!r}")
        starts = {"auto": 0, "rest": 1, "steady": 2}
        if ob.start not in starts:
            raise CaseError(f"[observer] start must be 'auto', 'rest' or 'steady', got {ob.start!r}")
        for pid, v in [
            (P.DRILLCPP_P_OBS_MU_STATIC, ob.mu_static), (P.DRILLCPP_P_OBS_MU_KINETIC, ob.mu_kinetic),
            (P.DRILLCPP_P_OBS_A1, ob.a1_N), (P.DRILLCPP_P_OBS_A2, ob.a2_Nm), (P.DRILLCPP_P_OBS_INPUT, inputs[ob.input]),
            (P.DRILLCPP_P_OBS_CELLS, ob.cells or 0), (P.DRILLCPP_P_OBS_TOP_REFLECTION, ob.top_reflection),
            (P.DRILLCPP_P_OBS_INPUT_FILTER, ob.input_filter_s), (P.DRILLCPP_P_OBS_JUNCTION_GAIN, ob.junction_gain),
            (P.DRILLCPP_P_OBS_ADAPT_TIME_MU, ob.adapt_time_mu_s), (P.DRILLCPP_P_OBS_ADAPT_TIME_BIT, ob.adapt_time_bit_s),
            (P.DRILLCPP_P_OBS_OMEGA_ON, ob.rpm_on_threshold * RPM), (P.DRILLCPP_P_OBS_ROP_ON, ob.rop_threshold_m_h * M_H),
            (P.DRILLCPP_P_OBS_SETTLE, ob.settle_s), (P.DRILLCPP_P_OBS_EXCITATION_WINDOW, ob.excitation_window_s),
            (P.DRILLCPP_P_OBS_EXCITATION_THRESHOLD, ob.excitation_threshold),
            (P.DRILLCPP_P_OBS_INERTIA_FILTER, ob.inertia_filter_s), (P.DRILLCPP_P_OBS_START, starts[ob.start]),
            (P.DRILLCPP_P_OBS_LOCKUP_TIME, ob.lockup_time_s), (P.DRILLCPP_P_OBS_MAX_GAP, ob.max_gap_s),
            (P.DRILLCPP_P_OBS_DROPOUT_GAP, ob.dropout_gap_s),
        ]:
            ok(lib.drillcpp_case_set(h, pid, float(v)))
        for which, name, pairs, scale in [
            (P.DRILLCPP_S_SETPOINT, "[top_drive] setpoint_rpm", td.setpoint_rpm, RPM),
            (P.DRILLCPP_S_TORQUE, "[top_drive] torque_Nm", td.torque_Nm, 1.0),
            (P.DRILLCPP_S_ROP, "[drilling] rop_m_h", self.drilling.rop_m_h, M_H),
            (P.DRILLCPP_S_WOB, "[drilling] wob_kN", self.drilling.wob_kN, 1e3),
        ]:
            arr = np.asarray(_pairs(name, pairs), dtype=float)
            t = np.ascontiguousarray(arr[:, 0])
            v = np.ascontiguousarray(arr[:, 1] * scale)
            ok(lib.drillcpp_case_set_schedule(h, which, len(t), _ptr(t), _ptr(v)))
        return h


def _num(where: str, v) -> float:
    """A value for the C library, or a CaseError naming where it belongs."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise CaseError(f"{where} values must be numbers, got {v!r}")
    return _float(where, v)


def _ptr(a: np.ndarray):
    return ffi.cast("const double *", ffi.from_buffer(a))
