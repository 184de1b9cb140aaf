"""Whole-log estimation: drillcpp.estimate(case, data) and the CLI's
`drillcpp estimate CASE.toml --data LOG.csv -o EST.csv [--plot EST.png]`."""
from __future__ import annotations

import dataclasses

import numpy as np

from ._lib import DrillcppError
from .case import RPM, Case
from .observer import EST_COLUMNS, PHASES, Observer

OPTIONAL = ["rop_m_s", "bit_depth_m", "hole_depth_m", "wob_N", "on_bottom"]


def read_log(path: str) -> dict[str, np.ndarray]:
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip()
    except OSError as e:
        raise DrillcppError(f"cannot read log {path}: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise DrillcppError(f"log {path}: the header is not valid UTF-8: {e}") from None
    names = [h.strip() for h in header.split(",")]
    if "t_s" not in names:
        raise DrillcppError(f"log {path}: the first line must be a header naming the columns (t_s, ...)")
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as e:
        raise DrillcppError(f"log {path}: {e}") from None
    if data.shape[1] != len(names):
        raise DrillcppError(f"log {path}: {data.shape[1]} values per row but {len(names)} column names")
    return {n: data[:, i] for i, n in enumerate(names)}


def measurement_matrix(case: Case, data) -> tuple[np.ndarray, Case]:
    """The (n, 8) measurement rows and the case with the matching input mode."""
    if not isinstance(data, dict):
        names = data.dtype.names
        if not names:
            raise DrillcppError("estimate: data must be a dict of columns or a structured array")
        data = {n: data[n] for n in names}
    for k in ("t_s", "omega_td_rad_s"):
        if k not in data:
            raise DrillcppError(f"estimate: the data need a column {k}")
    wants = "tau_motor_Nm" if case.observer.input == "motor-torque" else "tau_top_Nm"
    other = "tau_top_Nm" if wants == "tau_motor_Nm" else "tau_motor_Nm"
    if wants not in data:
        if other not in data:
            raise DrillcppError("estimate: the data need a torque column, tau_motor_Nm or tau_top_Nm")
        case = dataclasses.replace(case, observer=dataclasses.replace(
            case.observer, input="surface-torque" if other == "tau_top_Nm" else "motor-torque"))
        wants = other
    n = len(data["t_s"])
    m = np.full((n, 8), np.nan)
    m[:, 0], m[:, 1], m[:, 2] = data["t_s"], data["omega_td_rad_s"], data[wants]
    for j, k in enumerate(OPTIONAL, start=3):
        if k in data:
            m[:, j] = data[k]
    return m, case


def estimate(case: Case, data, progress=None) -> np.ndarray:
    """Runs the observer over a whole log; returns (n, len(EST_COLUMNS)) estimates."""
    meas, case = measurement_matrix(case, data)
    out = np.empty((meas.shape[0], len(EST_COLUMNS)))
    with Observer(case) as obs:
        chunk = 2000
        for i in range(0, meas.shape[0], chunk):
            obs.run(meas[i:i + chunk], out=out[i:i + chunk])
            if progress:
                progress(min(i + chunk, meas.shape[0]), meas.shape[0])
    return out


def plot_estimates(path: str, est: np.ndarray, log: dict | None = None) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = est[:, 0]
    fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    if log is not None and "omega_bit_rad_s" in log:
        ax[0].plot(log["t_s"], log["omega_bit_rad_s"] / RPM, color="0.6", label="bit (log)")
    ax[0].plot(t, est[:, 2] / RPM, label="bit (estimate)")
    ax[0].plot(t, est[:, 1] / RPM, label="top drive (estimate)")
    ax[0].set_ylabel("RPM")
    ax[0].legend(loc="upper right")
    if log is not None and "tau_bit_Nm" in log:
        ax[1].plot(log["t_s"], log["tau_bit_Nm"] / 1e3, color="0.6", label="on bit (log)")
    ax[1].plot(t, est[:, 3] / 1e3, label="on bit (estimate)")
    ax[1].set_ylabel("torque [kN m]")
    ax[1].legend(loc="upper right")
    ax[2].plot(t, est[:, 5], label="mu static")
    ax[2].plot(t, est[:, 6], label="mu kinetic")
    ax[2].set_ylabel("side friction")
    ax[2].legend(loc="upper right")
    ax[3].plot(t, est[:, 7] / 1e6, label="a1 [MN]")
    ax[3].plot(t, est[:, 8] / 1e3, label="a2 [kN m]")
    ax[3].set_ylabel("bit-rock")
    ax[3].set_xlabel("time [s]")
    ax[3].legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def estimate_file(case_path, data_path, out_path, plot_path=None, progress=None) -> None:
    from .cli import write_csv
    case = Case.load(case_path)
    log = read_log(data_path)
    est = estimate(case, log, progress)
    write_csv(out_path, EST_COLUMNS, est)
    if plot_path:
        plot_estimates(plot_path, est, log)
    last = est[-1]
    print(f"wrote {len(est)} estimates to {out_path}; final mu_s {last[5]:.3f}, mu_k {last[6]:.3f}, "
          f"a1 {last[7]:.4g} N, a2 {last[8]:.4g} N m, phase {PHASES[int(last[9])]}")
