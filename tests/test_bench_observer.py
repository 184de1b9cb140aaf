"""bench/bench_observer.cpp (issue 12 item 4) runs, through the installed
library, and reports what `make bench` relies on: one line per cell size
with the grid it measured, ordered percentiles of update (the latency) and
of prepare (the deferred rest of the string), the platform loop beside
them, and no allocation during either. No timing is asserted here
(timings belong to `make bench`); the allocation count is a property of the
code, not of the machine."""
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import drillcpp as dc
from drillcpp._ffi import library_path

ROOT = Path(__file__).resolve().parents[1]
PKG = Path(dc.__file__).parent


def test_bench_observer_lines(tmp_path):
    if "asan" in os.environ.get("LD_PRELOAD", ""):  # make test-sanitize
        pytest.skip("the bench counts allocations by defining malloc, which AddressSanitizer owns in this run")
    cxx = shutil.which("c++") or shutil.which("g++")
    exe = tmp_path / "bench_observer"
    lib = library_path()  # the library the tests load ($DRILLCPP_LIBRARY: the mutation script's)
    subprocess.run([cxx, "-std=c++17", "-O2", f"-I{PKG}", str(ROOT / "bench" / "bench_observer.cpp"), str(lib),
                    f"-Wl,-rpath,{Path(lib).parent}", "-o", str(exe)], check=True)
    out = subprocess.run([str(exe), str(ROOT / "cases" / "paper_1750m.toml"), "--samples", "3000"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    rows = [json.loads(line) for line in out.splitlines() if line.strip()]
    assert [(r["cell_size_m"], r["nodes"]) for r in rows] == [(1, 1764), (2.5, 718)]
    for r in rows:
        assert r["samples"] == 3000 and r["allocations"] == 0
        assert 0 < r["p50_us"] <= r["p99_us"] <= r["p999_us"] <= r["max_us"]
        assert 0 < r["platform_p50_us"] <= r["platform_p99_us"] <= r["platform_p999_us"] <= r["platform_max_us"]
        assert abs(r["excess_p999_us"] - (r["p999_us"] - r["platform_p999_us"])) <= 0.11
        # the realtime factor counts update and prepare, the latency update alone
        assert 0 < r["prepare_p50_us"] <= r["prepare_p999_us"]
        assert r["realtime_factor"] < 1e4 / r["mean_us"]
