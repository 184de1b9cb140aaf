"""The CLI streams: memory stays flat whatever the duration, plots are
decimated, a run the disk cannot hold is refused before it starts, and the
in-memory API refuses results it cannot sanely hold."""
import shutil
import tracemalloc

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import cli
from drillcpp._stream import Decimator
from conftest import well_b_case

SAMPLE = 0.01
ROW_BYTES = len(dc.COLUMNS) * 8


@pytest.fixture
def coarse_case(tmp_path):
    case = well_b_case(cells=50)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 40.0]]
    path = tmp_path / "coarse.toml"
    case.save(str(path))
    return str(path)


def peak_numpy_bytes(fn):
    """Peak traced allocation (numpy arrays are traced) while fn runs."""
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        fn()
        return tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()


def test_simulate_memory_is_flat_whatever_the_duration(coarse_case, tmp_path, capsys):
    def run(duration):
        out = tmp_path / f"s{duration}.csv"
        return peak_numpy_bytes(lambda: cli.main(["simulate", coarse_case, "-o", str(out),
                                                  "--duration", str(duration)]))
    short, long = run(60), run(600)
    rows = int(600 / SAMPLE)
    assert len(np.loadtxt(tmp_path / "s600.csv", delimiter=",", skiprows=1)) == rows
    output = rows * ROW_BYTES  # 6.2 MB: what the whole output array would take
    assert long < 0.4 * output, f"peak {long / 1e6:.2f} MB for a {output / 1e6:.1f} MB output"
    assert long - short < 0.1 * output, f"peak grows with the duration: {short / 1e6:.2f} -> {long / 1e6:.2f} MB"


def test_estimate_memory_is_flat_whatever_the_log_length(coarse_case, tmp_path, capsys):
    def run(duration):
        log, est = tmp_path / f"log{duration}.csv", tmp_path / f"e{duration}.csv"
        assert cli.main(["simulate", coarse_case, "-o", str(log), "--duration", str(duration)]) == 0
        return peak_numpy_bytes(lambda: cli.main(["estimate", coarse_case, "--data", str(log), "-o", str(est)]))
    short, long = run(60), run(400)
    rows = int(400 / SAMPLE)
    output = rows * len(dc.EST_COLUMNS) * 8  # 5.1 MB of estimates; the log itself is 4.2 MB as numbers
    assert long < 0.5 * output, f"peak {long / 1e6:.2f} MB for a {output / 1e6:.1f} MB output"
    assert long - short < 0.1 * output, f"peak grows with the log: {short / 1e6:.2f} -> {long / 1e6:.2f} MB"
    e = np.loadtxt(tmp_path / "e400.csv", delimiter=",", skiprows=1)
    assert e.shape == (rows, len(dc.EST_COLUMNS))


def test_streamed_csv_is_the_savetxt_format(coarse_case, tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert cli.main(["simulate", coarse_case, "-o", str(out), "--duration", "150"]) == 0  # > one block
    ref = tmp_path / "ref.csv"
    np.savetxt(ref, dc.simulate(dc.Case.load(coarse_case), 150.0), delimiter=",", header=",".join(dc.COLUMNS),
               comments="", fmt="%.9g")
    assert out.read_bytes() == ref.read_bytes()
    assert not (tmp_path / "s.csv.part").exists()


def test_plot_of_a_long_run_is_decimated(coarse_case, tmp_path, capsys, monkeypatch):
    seen = {}
    monkeypatch.setattr(cli, "plot_simulation", lambda path, data, title: seen.setdefault("n", len(data)))
    assert cli.main(["simulate", coarse_case, "-o", str(tmp_path / "s.csv"), "--duration", "600",
                     "--plot", str(tmp_path / "s.png")]) == 0
    assert 10_000 <= seen["n"] <= 20_000


@pytest.mark.parametrize("n,block", [(5, 3), (100, 7), (45_678, 999), (20_000, 20_000), (20_001, 5), (100_000, 10_000)])
def test_decimator_keeps_every_kth_row_bounded(n, block):
    cap = 10 if n < 1000 else 20_000
    d = Decimator(1, max_rows=cap)
    for i in range(0, n, block):
        d.add(np.arange(i, min(n, i + block), dtype=float)[:, None])
    r = d.rows[:, 0]
    assert len(r) <= cap and r[0] == 0 and np.all(np.diff(r) == d.k) and r[-1] + d.k >= n
    assert len(r) >= min(n, cap // 2)


def test_a_run_the_disk_cannot_hold_fails_early(coarse_case, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(shutil, "disk_usage", lambda p: shutil._ntuple_diskusage(10**9, 10**9 - 10**6, 10**6))
    out = tmp_path / "big.csv"
    assert cli.main(["simulate", coarse_case, "-o", str(out), "--duration", "1000"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("drillcpp: error:") and "free" in err[0] and "MB" in err[0]
    assert not out.exists() and not (tmp_path / "big.csv.part").exists()


def test_absurd_duration_fails_early_on_the_real_disk(coarse_case, tmp_path, capsys):
    case = dc.Case.load(coarse_case)
    case.numerics.sample_s = 1e-3
    case.save(str(tmp_path / "fine.toml"))  # 1e6 s: 1e9 rows, ~200 GB of CSV
    free = shutil.disk_usage(tmp_path).free
    if free > 250e9:
        pytest.skip("this disk could hold the run")
    assert cli.main(["simulate", str(tmp_path / "fine.toml"), "-o", str(tmp_path / "o.csv"), "--duration", "1e6"]) == 2
    assert "free" in capsys.readouterr().err


def test_python_api_refuses_huge_results_with_a_clear_error():
    case = well_b_case(cells=50)
    with pytest.raises(dc.DrillcppError, match="use the CLI"):
        dc.simulate(case, 1e6)  # 1e8 rows: 10 GB
    big = np.broadcast_to(0.0, (30_000_000,))  # a view: no memory
    with pytest.raises(dc.DrillcppError, match="use the CLI"):
        dc.estimate(case, {"t_s": big, "omega_td_rad_s": big, "tau_motor_Nm": big})


def test_simulator_blocks_equal_one_run():
    case = well_b_case(cells=50)
    with dc.Simulator(case) as sim:
        parts = [b.copy() for b in sim.blocks(3.0, block=70)]
        sim.reset()
        whole = sim.run_for(3.0)
    assert [len(p) for p in parts][:1] == [70]
    assert np.array_equal(np.concatenate(parts), whole, equal_nan=True)
