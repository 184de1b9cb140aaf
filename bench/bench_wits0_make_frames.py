"""Writes examples/wits0/paper_1750m.wits0: the first 30 s (300 rows) of
examples/data/paper_1750m_si.csv as WITS0 record 01 frames (metric items,
0105/0106 from 2025-03-14T08:00:00Z), the frame file examples/wits0_stdin.c
is tested on (meson test c_example_wits0_stdin, tests/test_wits0_cli.py).

    .venv/bin/python bench/bench_wits0_make_frames.py"""
import datetime as dt
import itertools
import sys
from pathlib import Path

from drillcpp import io
from drillcpp.wits0_out import log_frames

ROOT = Path(__file__).resolve().parents[1]
ORIGIN = dt.datetime(2025, 3, 14, 8, 0, 0, tzinfo=dt.timezone.utc)


def main(out=ROOT / "examples" / "wits0" / "paper_1750m.wits0", rows=300):
    with io.open_log(str(ROOT / "examples" / "data" / "paper_1750m_si.csv"), needs=("time",),
                     channels=io.RIG_CHANNELS) as log:
        data = b"".join(f for _, f in itertools.islice(log_frames(log, "metric", ORIGIN), rows))
    Path(out).write_bytes(data)
    print(f"wrote {rows} frames, {len(data)} bytes, to {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
