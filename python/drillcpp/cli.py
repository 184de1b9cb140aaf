"""Command line: drillcpp simulate | estimate | demo."""
from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np

from ._lib import DrillcppError
from ._stream import BLOCK_ROWS, CsvWriter, Decimator, check_disk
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
    """Writes a whole array as CSV (header of column names, "%.9g")."""
    with CsvWriter(path, columns) as w:
        for i in range(0, len(data), BLOCK_ROWS):
            w.write(data[i:i + BLOCK_ROWS])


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


def check_plot_path(path: str | None) -> None:
    """A plot file matplotlib can write, checked before a long run."""
    if not path:
        return
    if os.path.isdir(path):
        raise DrillcppError(f"--plot {path} is a directory: give a file name (e.g. out.png)")
    ext = os.path.splitext(path)[1].lstrip(".").lower()
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.backend_bases import FigureCanvasBase
    kinds = FigureCanvasBase.get_supported_filetypes()
    if ext not in kinds:
        raise DrillcppError(f"--plot {path}: unknown image type {ext!r} (use one of {', '.join(sorted(kinds))})")


def cmd_simulate(args) -> int:
    from .simulator import COLUMNS, Simulator
    case = Case.load(args.case)
    src = "[numerics] duration_s" if args.duration is None else "--duration"
    duration = case.numerics.duration_s if args.duration is None else args.duration
    if not (math.isfinite(duration) and 0 < duration <= 1e6):
        raise DrillcppError(f"{src} must be a number of seconds in (0, 1e6], got {duration}")
    check_plot_path(args.plot)
    with Simulator(case) as sim:  # its model warnings reach stderr through warnings.showwarning
        n = sim.samples_for(duration)
        if n == 0:
            raise DrillcppError(f"{src} = {duration} s is shorter than one sample ({sim.sample_s:g} s)")
        check_disk(args.output, n, len(COLUMNS))
        dec = Decimator(len(COLUMNS)) if args.plot else None
        with CsvWriter(args.output, COLUMNS) as w:
            for block in sim.blocks(duration, progress=Progress("simulating")):
                w.write(block)
                if dec is not None:
                    dec.add(block)
    if args.plot:
        plot_simulation(args.plot, dec.rows, os.path.basename(args.case))
    print(f"wrote {n} samples to {args.output}" + (f" and {args.plot}" if args.plot else ""))
    return 0


def cmd_estimate(args) -> int:
    from .estimate import estimate_file
    check_plot_path(args.plot)
    estimate_file(args.case, args.data, args.output, args.plot, progress=Progress("estimating"))
    return 0


def cmd_demo(args) -> int:
    from .demo import run_demo
    run_demo(out_dir=args.out, duration_s=args.duration)
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage mistakes as one line, like every other error."""

    def error(self, message):
        print(f"drillcpp: error: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def _one_line(e: BaseException) -> str:
    if isinstance(e, OSError) and e.strerror:
        return f"{e.strerror}: {e.filename}" if e.filename else e.strerror
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__


EPILOG_ESTIMATE = """A row whose time is more than the observer's max gap (3600 s) ahead of
the row before is skipped with a warning (a bad timestamp); more than three
such rows in a row are a gap in the log (split it there): an error. A time that
is not finite or goes backwards is an error naming the line. At the end the
share of degraded/lost rows (health column) is printed; over 10 % is warned."""


def main(argv=None) -> int:
    p = _Parser(prog="drillcpp", description="Real-time torsional drill-string model",
                epilog="Errors: one line on stderr starting 'drillcpp: error:', exit code 2.")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="simulate a case file, write CSV (and a plot)",
                       description="Simulates a case, streaming the CSV block by block (bounded memory); "
                                   "a run the disk cannot hold is refused before it starts.")
    s.add_argument("case")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--duration", type=float)
    s.add_argument("--plot")
    s.set_defaults(func=cmd_simulate)
    e = sub.add_parser("estimate", help="run the self-tuning observer over a measured log",
                       description="Runs the observer over a CSV log block by block (bounded memory).",
                       epilog=EPILOG_ESTIMATE)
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
        print(f"drillcpp: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drillcpp: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # a bug: one line, not a traceback
        print(f"drillcpp: internal error: {type(e).__name__}: {_one_line(e)} (please report)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
