"""Python-layer edge cases: survey files read by header name, [survey] file
type, caller `out` arrays, bad measurement arrays, row numbers in errors."""
import numpy as np
import pytest

import drillcpp as dc
from conftest import well_b_case, well_b_survey


def case_with_survey_file(tmp_path, text, name="s.csv", file=None):
    (tmp_path / name).write_text(text)
    d = well_b_case(cells=50).to_dict()
    d["survey"] = {"file": name if file is None else file}
    return dc.Case.from_dict(d, base_dir=str(tmp_path))


@pytest.mark.parametrize("value", [5, 1.5, True, ["s.csv"], ""])
def test_survey_file_must_be_a_string(tmp_path, value):
    with pytest.raises(dc.CaseError, match=r"\[survey\] file must be the path"):
        case_with_survey_file(tmp_path, "", file=value)


def test_survey_header_columns_are_read_by_name(tmp_path):
    ref = well_b_survey()
    rows = "".join(f"{m},{a},{i}\n" for m, i, a in zip(ref.md_m, ref.inclination_deg, ref.azimuth_deg))
    case = case_with_survey_file(tmp_path, "md_m,azimuth_deg,inclination_deg\n" + rows)
    assert case.survey.inclination_deg == ref.inclination_deg and case.survey.azimuth_deg == ref.azimuth_deg
    # other columns, another order, spaces and capitals
    rows = "".join(f"{i}, 7, {m}, {a}\n" for m, i, a in zip(ref.md_m, ref.inclination_deg, ref.azimuth_deg))
    case = case_with_survey_file(tmp_path, "Inclination_deg, tvd_m, MD_m, azimuth_deg\n" + rows)
    assert (case.survey.md_m, case.survey.inclination_deg) == (ref.md_m, ref.inclination_deg)


def test_survey_in_feet_is_converted(tmp_path):
    ref = well_b_survey()
    rows = "".join(f"{m / 0.3048!r},{i},{a}\n" for m, i, a in zip(ref.md_m, ref.inclination_deg, ref.azimuth_deg))
    case = case_with_survey_file(tmp_path, "md_ft,inclination_deg,azimuth_deg\n" + rows)
    assert np.allclose(case.survey.md_m, ref.md_m, rtol=1e-12)


@pytest.mark.parametrize("header,needle", [
    ("md_yd,inclination_deg,azimuth_deg", "'md_yd': a unit this reader does not know"),
    ("md,inc,azi", "md_m or md_ft"),
    ("md_m,md_ft,inclination_deg,azimuth_deg", "both md_m and md_ft"),
    ("md_m,inclination_rad,azimuth_deg", "'inclination_rad': angles must be in degrees"),
    ("md_m,inclination_deg", "azimuth_deg"),
    ("md_m,md_m,inclination_deg,azimuth_deg", "more than once"),
])
def test_survey_header_mistakes(tmp_path, header, needle):
    with pytest.raises(dc.CaseError) as e:
        case_with_survey_file(tmp_path, header + "\n0,0,0,0\n3000,0,0,0\n")
    assert needle in str(e.value) and "[survey] file" in str(e.value)


def test_survey_without_header_is_by_position(tmp_path):
    case = case_with_survey_file(tmp_path, "# md, inc, azi\n0,0,0\n500,0,0\n1600,60,0\n3000,60,10\n")
    assert case.survey.inclination_deg == [0, 0, 60, 60] and case.survey.azimuth_deg == [0, 0, 0, 10]


@pytest.mark.parametrize("text,needle", [
    ("md_m,inclination_deg,azimuth_deg\n0,0,0\n500,x,0\n", "line 3: inclination_deg = 'x' is not a number"),
    ("0,0,0\n500,0\n", "line 2: 2 values"),
    ("md_m,inclination_deg,azimuth_deg\n", "no stations"),
])
def test_survey_bad_rows_name_the_line(tmp_path, text, needle):
    with pytest.raises(dc.CaseError, match=needle):
        case_with_survey_file(tmp_path, text)


def test_survey_file_is_a_directory(tmp_path):
    (tmp_path / "d").mkdir()
    d = well_b_case(cells=50).to_dict()
    d["survey"] = {"file": "d"}
    with pytest.raises(dc.CaseError, match="is a directory"):
        dc.Case.from_dict(d, base_dir=str(tmp_path))


def bad_outs(n, cols):
    ro = np.empty((n, cols))
    ro.flags.writeable = False
    return {
        "wrong shape": np.empty((n, 1)),
        "too few rows": np.empty((n - 1, cols)),
        "wrong dtype": np.empty((n, cols), dtype=np.float32),
        "non-contiguous": np.empty((n, 2 * cols))[:, ::2],
        "fortran order": np.asfortranarray(np.empty((n, cols))),
        "read-only": ro,
        "a list": [[0.0] * cols] * n,
    }


@pytest.mark.parametrize("kind", list(bad_outs(4, 3)))
def test_simulator_run_refuses_bad_out(kind):
    with dc.Simulator(well_b_case(cells=50)) as sim:
        out = bad_outs(4, len(dc.COLUMNS))[kind]
        with pytest.raises(dc.DrillcppError, match="out must be a writeable C-contiguous float64 array"):
            sim.run(4, out=out)
        assert sim.info("time") == 0.0  # nothing ran


@pytest.mark.parametrize("kind", list(bad_outs(4, 3)))
def test_observer_run_refuses_bad_out(kind):
    meas = np.column_stack([np.arange(1, 5) * 0.01, np.ones(4), np.full(4, 1e3)])
    with dc.Observer(well_b_case(cells=50)) as obs:
        with pytest.raises(dc.DrillcppError, match="out must be a writeable C-contiguous float64 array"):
            obs.run(meas, out=bad_outs(4, len(dc.EST_COLUMNS))[kind])
        assert obs.run(meas).shape == (4, len(dc.EST_COLUMNS))  # still usable


@pytest.mark.parametrize("meas,needle", [
    (np.zeros((3, 2)), "shape"),
    (np.zeros((3, 9)), "shape"),
    (np.zeros(8), "shape"),
    (np.zeros((2, 3, 3)), "shape"),
    ([["a", "b", "c"]], "must be numbers"),
    ([[0.01, {}, 1.0]], "must be numbers"),
])
def test_observer_run_refuses_bad_measurements(meas, needle):
    with dc.Observer(well_b_case(cells=50)) as obs:
        with pytest.raises(dc.DrillcppError, match=needle):
            obs.run(meas)


@pytest.mark.parametrize("inputs", [[["a", "b", "c"]] * 3, [[{}, 1.0, 1.0]] * 3])
def test_simulator_run_refuses_non_numeric_inputs(inputs):
    with dc.Simulator(well_b_case(cells=50)) as sim:
        with pytest.raises(dc.DrillcppError, match="inputs must be numbers"):
            sim.run(3, inputs)


def test_estimate_names_the_right_row_past_the_first_chunk():
    t = np.arange(1, 5001) * 0.01
    t[4321] = 1.0  # backwards, beyond the first 2000-row chunk
    data = {"t_s": t, "omega_td_rad_s": np.ones_like(t), "tau_motor_Nm": np.full_like(t, 1e3)}
    with pytest.raises(dc.DrillcppError, match=r"row 4321: t_s = 1 goes backwards"):
        dc.estimate(well_b_case(cells=50), data)


def test_estimate_refuses_far_future_row_naming_it():
    t = np.arange(1, 101) * 0.01
    t[50] += 1e4
    data = {"t_s": t, "omega_td_rad_s": np.ones_like(t), "tau_motor_Nm": np.full_like(t, 1e3)}
    with pytest.raises(dc.DrillcppError, match=r"row 50: t_s = 10000.51 jumps"):
        dc.estimate(well_b_case(cells=50), data)


def test_estimate_with_clock_below_zero():
    t = np.arange(-300, 300) * 0.01
    data = {"t_s": t, "omega_td_rad_s": np.ones_like(t), "tau_motor_Nm": np.full_like(t, 1e3)}
    e = dc.estimate(well_b_case(cells=50), data)
    assert e.shape == (600, len(dc.EST_COLUMNS)) and np.all(np.isfinite(e[:, 2]))


@pytest.mark.parametrize("data,needle", [
    ({"t_s": ["a"], "omega_td_rad_s": [1.0], "tau_motor_Nm": [1.0]}, "must be numbers"),
    ({"t_s": [0.01, 0.02], "omega_td_rad_s": [1.0], "tau_motor_Nm": [1.0, 1.0]}, "omega_td_rad_s has shape"),
    (np.zeros((3, 3)), "dict of columns"),
])
def test_estimate_refuses_bad_data(data, needle):
    with pytest.raises(dc.DrillcppError, match=needle):
        dc.estimate(well_b_case(cells=50), data)
