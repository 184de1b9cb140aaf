"""Command line: drillcpp simulate | estimate | demo."""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from ._lib import DrillcppError
from .case import RPM, Case


class Progress:
    """A one-line progress bar on a terminal; silent otherwise."""

    def __init__(self, label: str, stream=sys.stderr):
        self.label, self.stream = label, stream
        self.enabled = stream.isatty()

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total <= 0:
            return
        frac = done / total
        bar = "#" * int(30 * frac)
        self.stream.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}%")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def write_csv(path: str, columns: list[str], data: np.ndarray) -> None:
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    np.savetxt(path, data, delimiter=",", header=",".join(columns), comments="", fmt="%.9g")


def plot_simulation(path: str, data: np.ndarray, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = data[:, 0]
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(t, data[:, 1] / RPM, label="top drive")
    ax[0].plot(t, data[:, 4] / RPM, label="bit")
    ax[0].set_ylabel("RPM")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, data[:, 2] / 1e3, label="motor")
    ax[1].plot(t, data[:, 3] / 1e3, label="top of string")
    ax[1].plot(t, data[:, 5] / 1e3, label="on bit")
    ax[1].set_ylabel("torque [kN m]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(loc="upper right")
    ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def cmd_simulate(args) -> int:
    from .simulator import COLUMNS, simulate
    case = Case.load(args.case)
    duration = case.numerics.duration_s if args.duration is None else args.duration
    if not (duration > 0) or duration > 1e6:
        raise DrillcppError(f"--duration must be in (0, 1e6] s, got {duration}")
    data = simulate(case, duration, progress=Progress("simulating"))
    write_csv(args.output, COLUMNS, data)
    if args.plot:
        plot_simulation(args.plot, data, os.path.basename(args.case))
    print(f"wrote {len(data)} samples to {args.output}" + (f" and {args.plot}" if args.plot else ""))
    return 0


def cmd_estimate(args) -> int:
    from .estimate import estimate_file
    estimate_file(args.case, args.data, args.output, args.plot, progress=Progress("estimating"))
    return 0


def cmd_demo(args) -> int:
    from .demo import run_demo
    run_demo(out_dir=args.out, duration_s=args.duration)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="drillcpp", description="Real-time torsional drill-string model")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="simulate a case file, write CSV (and a plot)")
    s.add_argument("case")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--duration", type=float)
    s.add_argument("--plot")
    s.set_defaults(func=cmd_simulate)
    e = sub.add_parser("estimate", help="run the self-tuning observer over a measured log")
    e.add_argument("case")
    e.add_argument("--data", required=True)
    e.add_argument("-o", "--output", required=True)
    e.add_argument("--plot")
    e.set_defaults(func=cmd_estimate)
    d = sub.add_parser("demo", help="the paper's self-tuning run end to end")
    d.add_argument("--out", default="out")
    d.add_argument("--duration", type=float, default=150.0)
    d.set_defaults(func=cmd_demo)
    args = p.parse_args(argv)
    import warnings
    warnings.showwarning = lambda message, *a, **k: print(f"drillcpp: warning: {message}", file=sys.stderr)
    try:
        return args.func(args)
    except (DrillcppError, OSError, ValueError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"drillcpp: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drillcpp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
