"""The Python API a researcher scripts with (issue 10 items 4 and 5): named
outputs whose names come from the C header, docstrings and type hints on every
public name, matplotlib and pandas optional, an error hierarchy over the C
status codes, the platform's library name, and a CLI that is a leaf. Every
test runs the real library through cffi."""
import ast
import importlib.metadata
import inspect
import pickle
import re
import subprocess
import sys
import tomllib
import warnings
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import _ffi, _table, cli, plotting
from conftest import well_b_case

ROOT = Path(__file__).parents[1]
PKG = ROOT / "python" / "drillcpp"
lib, ffi = dc.lib, dc.ffi


@pytest.fixture(scope="module")
def case():
    return well_b_case(cells=50)


@pytest.fixture(scope="module")
def out(case):
    return dc.simulate(case, 2.0)


# ---- 1. named outputs ----

HEADER = (ROOT / "include" / "drillcpp.h").read_text()


def header_macros(prefix):
    """{macro suffix: value} of DRILLCPP_<prefix>_* in the source tree's header, read as text."""
    return {m.group(1): int(m.group(2)) for m in re.finditer(rf"#define DRILLCPP_{prefix}_(\w+) (\d+)", HEADER)}


KINDS = [("COL", "SIM_COLUMNS", dc.COLUMNS), ("EST", "EST_COLUMNS", dc.EST_COLUMNS),
         ("MEAS", "MEAS_COLUMNS", dc.MEAS_COLUMNS), ("IN", "SIM_INPUTS", dc.INPUTS),
         ("PROF", None, dc.PROFILE_COLUMNS)]
DIMENSIONLESS = {"on_bottom", "ssi", "mu_static", "mu_kinetic", "phase", "valid", "a1_excited", "health", "flags",
                 "mu_excited", "command", "bit_contact", "split"}
UNIT = re.compile(r"_(s|m|rad|rad_s|m_s|N|Nm|N_m)(_lo|_hi)?$")  # an interval's ends carry its column's unit


@pytest.mark.parametrize("prefix,count,names", KINDS, ids=[k[0] for k in KINDS])
def test_column_names_follow_the_header(prefix, count, names):
    macros = {k: v for k, v in header_macros(prefix).items() if f"{prefix}_{k}" != count}
    if count:
        assert len(names) == int(re.search(rf"#define DRILLCPP_{count} (\d+)", HEADER).group(1))
    order = sorted(macros, key=macros.get)
    assert [macros[m] for m in order] == list(range(len(order)))
    # every macro has a name and every name a macro: none falls back to the bare macro name
    assert set(_table.NAMES[prefix]) == set(macros)
    assert list(names) == [_table.NAMES[prefix][m] for m in order]
    for m, name in zip(order, names):
        stem = "t" if m == "TIME" else m.lower().split("_")[0]
        assert name.startswith(stem), (m, name)


@pytest.mark.parametrize("name", sorted({n for _, _, names in KINDS for n in names}))
def test_every_column_names_its_unit(name):
    assert UNIT.search(name) or name in DIMENSIONLESS, name


def test_outputs_are_tables_with_names(case, out):
    assert isinstance(out, dc.Table) and out.columns == tuple(dc.COLUMNS)
    w = out["omega_bit_rad_s"]
    assert type(w) is np.ndarray and np.shares_memory(w, out)
    np.testing.assert_array_equal(w, out[:, dc.COLUMNS.index("omega_bit_rad_s")])  # old indexing still works
    est = dc.estimate(case, out)  # a Table is a valid log: the columns are found by name
    assert isinstance(est, dc.Table) and est.columns == tuple(dc.EST_COLUMNS) and len(est) == len(out)
    with dc.Observer(case) as obs:
        row = obs.update(t=0.01, omega_td=0.0, torque=0.0)
        assert row.columns == tuple(dc.EST_COLUMNS) and isinstance(row["t_s"], float) and row["t_s"] == 0.01
        run = obs.run(np.column_stack([out["t_s"][1:5], out["omega_td_rad_s"][1:5], out["tau_top_Nm"][1:5]]))
        assert run.columns == tuple(dc.EST_COLUMNS)
    with dc.Simulator(case) as sim:
        assert sim.step().columns == tuple(dc.COLUMNS)
        assert all(b.columns == tuple(dc.COLUMNS) for b in sim.blocks(0.5, block=20))
        named = sim.run(3, out=dc.Table(np.empty((3, len(dc.COLUMNS))), dc.COLUMNS))
        assert named.columns == tuple(dc.COLUMNS)
        prof = sim.profiles()
        assert prof.columns == tuple(dc.PROFILE_COLUMNS) and len(prof) == sim.nodes
        for short, named_ in zip(["x", "omega", "tau", "normal_force", "tension", "inclination", "md"],
                                 dc.PROFILE_COLUMNS):
            np.testing.assert_array_equal(prof[named_], sim.profile(short))
            np.testing.assert_array_equal(sim.profile(named_), sim.profile(short))


def test_table_indexing_keeps_names_only_where_they_still_hold(out):
    assert out[10:20].columns == out.columns and out[out["t_s"] > 1.0].columns == out.columns
    assert out[5].columns == out.columns and out[5]["wob_N"] == out[5, dc.COLUMNS.index("wob_N")]
    assert out[:, [0, 4]].columns == ("t_s", "omega_bit_rad_s")
    sub = out[["t_s", "tau_bit_Nm"]]
    assert sub.columns == ("t_s", "tau_bit_Nm") and sub.shape == (len(out), 2)
    assert all(r.columns == out.columns for r in out[:3])
    for plain in (out[:, 4], out[[0, 1], [2, 3]], out.T, out.reshape(-1), out.mean(axis=0), out.sum(axis=1)):
        assert not isinstance(plain, dc.Table) or plain.columns is None
    assert (out * 2).columns == out.columns and isinstance(out.max(), float)
    with pytest.raises(dc.InvalidInputError, match="no column 'omega_bit'.*omega_bit_rad_s"):
        out["omega_bit"]
    with pytest.raises(dc.InvalidInputError, match="no column names"):
        out.T["t_s"]
    c = out.copy()
    c["wob_N"] = 7.0
    c[3]["tau_bit_Nm"] = -1.0
    assert np.all(c[:, 12] == 7.0) and c[3, 5] == -1.0 and not np.all(out[:, 12] == 7.0)
    back = pickle.loads(pickle.dumps(out))
    assert back.columns == out.columns and np.array_equal(back, out, equal_nan=True)
    assert "columns=['t_s'" in repr(out[:2])
    with pytest.raises(dc.InvalidInputError, match="2 column names"):
        dc.Table(np.zeros((3, 4)), ["a_m", "b_m"])


def test_to_pandas_names_the_columns(out):
    pd = pytest.importorskip("pandas")
    df = out.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == dc.COLUMNS
    np.testing.assert_array_equal(df["omega_bit_rad_s"].to_numpy(), out["omega_bit_rad_s"])
    s = out[3].to_pandas()
    assert isinstance(s, pd.Series) and s["t_s"] == out[3]["t_s"]


def test_to_pandas_without_pandas_names_the_install(out, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` now fails as if not installed
    with pytest.raises(dc.MissingDependencyError, match="pip install pandas") as e:
        out.to_pandas()
    assert isinstance(e.value, dc.DrillcppError) and isinstance(e.value, ImportError)


# ---- 2, 3. docstrings, type hints, py.typed ----

def public_names():
    """(qualified name, object) of every public name of drillcpp.__all__, their public
    methods and properties defined in drillcpp, and of drillcpp.plotting."""
    seen = []
    roots = [(f"drillcpp.{n}", getattr(dc, n)) for n in dc.__all__]
    roots += [(f"drillcpp.plotting.{n}", f) for n, f in vars(plotting).items()
              if inspect.isfunction(f) and f.__module__ == plotting.__name__ and not n.startswith("_")]
    for qual, obj in roots:
        if not callable(obj):
            continue
        seen.append((qual, obj))
        if inspect.isclass(obj):
            for name in dir(obj):
                owner = next((k for k in obj.__mro__ if name in vars(k)), None)
                if name.startswith("_") or owner is None or not owner.__module__.startswith("drillcpp"):
                    continue
                attr = vars(owner)[name]
                if isinstance(attr, property):
                    seen.append((f"{qual}.{name}", attr.fget))
                elif isinstance(attr, (classmethod, staticmethod)) or inspect.isfunction(attr):
                    seen.append((f"{qual}.{name}", getattr(attr, "__func__", attr)))
    return seen


def has_doc(qual, obj):
    doc = inspect.getdoc(obj) or ""
    # a dataclass without a docstring gets its signature as one: not documentation
    return bool(doc.strip()) and not (inspect.isclass(obj) and doc.startswith(obj.__name__ + "("))


def missing(where):
    return [q for q, o in public_names() if where(o) and not has_doc(q, o)]


def from_case(obj):
    return getattr(obj, "__module__", "") == "drillcpp.case"


def test_every_public_name_has_a_docstring():
    assert missing(lambda o: not from_case(o)) == []


def test_every_public_name_of_case_has_a_docstring():
    assert missing(from_case) == []


@pytest.mark.parametrize("module", sorted(str(p.relative_to(PKG).with_suffix("")) for p in PKG.rglob("*.py")))
def test_every_module_has_a_docstring(module):
    tree = ast.parse((PKG / f"{module}.py").read_text())
    assert ast.get_docstring(tree), module


def test_public_functions_have_type_hints():
    bare = []
    for qual, obj in public_names():
        if from_case(obj) or not (inspect.isfunction(obj) or inspect.ismethod(obj)):
            continue
        sig = inspect.signature(obj)
        params = [p for p in sig.parameters.values() if p.name not in ("self", "cls")
                  and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        if sig.return_annotation is sig.empty or any(p.annotation is p.empty for p in params):
            bare.append(qual)
    assert bare == []


def test_py_typed_and_every_module_are_installed():
    assert resources.files("drillcpp").joinpath("py.typed").is_file()
    build = (ROOT / "meson.build").read_text()
    listed = set(re.findall(r"'python/drillcpp/([^']+)'", build))
    shipped = {str(p.relative_to(PKG)) for p in PKG.rglob("*") if p.is_file() and "__pycache__" not in p.parts
               and (p.suffix == ".py" or p.name == "py.typed")}
    assert listed == shipped
    for name in shipped:
        assert resources.files("drillcpp").joinpath(name).is_file(), name


# ---- 4. matplotlib optional, one plotting module ----

def test_matplotlib_and_pandas_are_optional_dependencies():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert not any(d.startswith(("matplotlib", "pandas")) for d in project["dependencies"])
    assert any(d.startswith("matplotlib") for d in project["optional-dependencies"]["plot"])
    assert any(d.startswith("pandas") for d in project["optional-dependencies"]["pandas"])


def test_importing_the_library_imports_neither_matplotlib_nor_pandas():
    code = ("import sys, drillcpp, drillcpp.plotting, drillcpp.cli, drillcpp.demo, drillcpp.estimate\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'pandas'))\n"
            "assert not bad, bad\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_figures_are_drawn_only_in_the_plotting_module():
    for path in PKG.rglob("*.py"):
        if path.name != "plotting.py":
            assert not [m for m in imports_of(path) if "matplotlib" in m], path.name


def block_matplotlib(monkeypatch):
    """Makes `import matplotlib...` fail in this process as if it were not installed."""
    for m in [m for m in sys.modules if m.split(".")[0] == "matplotlib"] + ["matplotlib", "matplotlib.figure"]:
        monkeypatch.setitem(sys.modules, m, None)


def test_plotting_without_matplotlib_names_the_extra(out, monkeypatch, tmp_path):
    block_matplotlib(monkeypatch)
    for call in (lambda: plotting.plot_simulation(out), lambda: plotting.check_plot_path(str(tmp_path / "a.png"))):
        with pytest.raises(dc.MissingDependencyError, match=re.escape("pip install 'drillcpp[plot]'")) as e:
            call()
        assert isinstance(e.value, dc.DrillcppError)


def test_cli_plot_without_matplotlib_fails_before_the_run(monkeypatch, tmp_path, capsys, case):
    path = tmp_path / "c.toml"
    case.save(str(path))
    block_matplotlib(monkeypatch)
    rc = cli.main(["simulate", str(path), "-o", str(tmp_path / "o.csv"), "--duration", "1", "--plot",
                   str(tmp_path / "o.png")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "drillcpp[plot]" in err[0] and not (tmp_path / "o.csv").exists()


def test_figures_from_tables_and_plain_arrays(case, out, tmp_path):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure
    est = dc.estimate(case, out)
    figs = [plotting.plot_simulation(out, str(tmp_path / "s.png"), title="well B"),
            plotting.plot_simulation(np.asarray(out)),  # a plain (n, 13) array: the columns of COLUMNS
            plotting.plot_estimates(est, str(tmp_path / "e.svg"), log=out),
            plotting.plot_demo(out, est, {"a1_N": {"truth": 1e6}, "a2_Nm": {"truth": 2e3},
                                          "mu_static": {"truth": 0.3}, "mu_kinetic": {"truth": 0.2},
                                          "phases": [{"t_s": 0.0, "phase": "idle"}]}, str(tmp_path / "d.pdf"))]
    assert all(isinstance(f, Figure) for f in figs)
    assert (tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"
    assert b"<svg" in (tmp_path / "e.svg").read_bytes()[:500]
    assert (tmp_path / "d.pdf").read_bytes()[:4] == b"%PDF"
    with pytest.raises(dc.InvalidInputError, match="unknown image type 'xyz'"):
        plotting.check_plot_path(str(tmp_path / "a.xyz"))


# ---- 5. errors ----

def test_error_hierarchy():
    kinds = [dc.InvalidInputError, dc.StateError, dc.NumericError, dc.ResourceError, dc.InternalError,
             dc.MissingDependencyError, dc.CaseError]
    assert all(issubclass(k, dc.DrillcppError) for k in kinds)
    assert issubclass(dc.InvalidInputError, ValueError) and issubclass(dc.NumericError, ArithmeticError)
    assert issubclass(dc.MissingDependencyError, ImportError)
    # The field is the raiser's (the library's drillcpp_*_errfield), never parsed from the message.
    e = pickle.loads(pickle.dumps(dc.InvalidInputError("friction.mu_static must be >= 0", 1, "friction.mu_static")))
    assert (type(e), e.status, e.field) == (dc.InvalidInputError, 1, "friction.mu_static")
    assert dc.InvalidInputError("friction.mu_static must be >= 0", 1).field is None


STATUSES = [("INVALID", dc.InvalidInputError), ("NULL", dc.InternalError), ("STATE", dc.StateError),
            ("NOMEM", dc.ResourceError), ("INTERNAL", dc.InternalError), ("NUMERIC", dc.NumericError)]


@pytest.mark.parametrize("name,kind", STATUSES, ids=[s[0] for s in STATUSES])
def test_check_maps_every_status_code(name, kind):
    status = getattr(lib, f"DRILLCPP_ERR_{name}")
    assert status in _ffi.ERRORS
    with pytest.raises(kind) as e:
        _ffi.check(status, lib.drillcpp_case_errmsg, ffi.NULL)
    assert e.value.status == status and str(e.value) == ffi.string(lib.drillcpp_status_string(status)).decode()
    assert set(_ffi.ERRORS) == {getattr(lib, f"DRILLCPP_ERR_{n}") for n, _ in STATUSES}


@pytest.mark.parametrize("mutate,field", [
    (lambda c: setattr(c.friction, "mu_static", -1.0), "friction.mu_static"),
    (lambda c: setattr(c.sections[0], "od_m", -1.0), "section[0].od_m"),
    (lambda c: setattr(c.numerics, "sample_s", 0.0), "numerics.sample_s"),
    (lambda c: setattr(c.drilling, "wob_kN", [[0.0, -1.0]]), "drilling.wob_kN"),
])
def test_the_c_library_errors_name_the_field(case, mutate, field):
    c = case.copy()
    mutate(c)
    with pytest.raises(dc.InvalidInputError) as e:
        dc.Simulator(c)
    assert e.value.status == lib.DRILLCPP_ERR_INVALID and e.value.field == field


def test_a_bad_time_names_the_row_value(case, out):
    with dc.Observer(case) as obs:
        with pytest.raises(dc.InvalidInputError, match="backwards") as e:
            obs.run(np.array([[1.0, 0.0, 0.0], [0.5, 0.0, 0.0]]))
    assert e.value.field == "measurements[1].t_s"
    log = {k: out[k].copy() for k in ("t_s", "omega_td_rad_s", "tau_top_Nm")}
    log["t_s"][7] = np.nan
    with pytest.raises(dc.InvalidInputError, match="row 7: t_s") as e:
        dc.estimate(case, log)
    assert e.value.field == "t_s"


def test_numeric_failure_then_state_error_until_reset(case):
    with dc.Observer(case) as obs:
        huge = np.full(obs.nodes, 1e308)
        obs.set_state(huge, huge)
        m = np.column_stack([np.arange(1, 11) * 0.01, np.zeros(10), np.zeros(10)])  # at rest: no warm start
        with pytest.raises(dc.NumericError) as e:
            obs.run(m)
        assert e.value.status == lib.DRILLCPP_ERR_NUMERIC
        with pytest.raises(dc.StateError, match="reset"):
            obs.run(m)
        obs.reset()
        obs.run(m)
    with pytest.raises(dc.StateError, match="observer is closed"):
        obs.run(m)


@pytest.mark.parametrize("call,accepted", [
    (lambda s: s.profile("omegas"), "omega, tau"),
    (lambda s: s.info("breakoff"), "breakoff_torque"),
])
def test_a_bad_name_lists_the_accepted_names(case, call, accepted):
    with dc.Simulator(case) as sim:
        with pytest.raises(dc.InvalidInputError, match=re.escape(accepted)) as e:
            call(sim)
    assert not isinstance(e.value, KeyError)


def test_a_bad_freeze_group_lists_the_groups(case):
    with dc.Observer(case) as obs:
        with pytest.raises(dc.InvalidInputError, match="side-friction, bit"):
            obs.freeze("friction")


def test_a_non_numeric_value_in_a_case_file_names_the_field(case, tmp_path):
    path = tmp_path / "c.toml"
    case.save(str(path))
    path.write_text(re.sub(r"od_m = [0-9.e+-]+", 'od_m = "5in"', path.read_text(), count=1))
    with pytest.raises(dc.CaseError, match="od_m") as e:
        dc.Case.load(str(path))
    assert e.value.field == "section[0].od_m"


def test_a_non_numeric_value_set_in_python_names_the_field(case):
    c = case.copy()
    c.sections[0].od_m = "5in"
    with pytest.raises(dc.CaseError, match="od_m") as e:
        dc.Simulator(c)
    assert e.value.field == "section[0].od_m"


# ---- 6. the platform's library name ----

def test_library_names_per_platform():
    assert _ffi.library_names("linux") == ["libdrillcpp.so"]
    assert _ffi.library_names("darwin") == ["libdrillcpp.dylib"]
    assert _ffi.library_names("win32")[0] == "drillcpp.dll"
    assert "cygdrillcpp.dll" in _ffi.library_names("cygwin")


def test_the_library_is_found_by_its_platform_name(monkeypatch):
    monkeypatch.delenv("DRILLCPP_LIBRARY", raising=False)
    path = Path(_ffi.library_path())
    assert path.is_file() and path.name in _ffi.library_names()
    monkeypatch.setenv("DRILLCPP_LIBRARY", "/elsewhere/libdrillcpp.so")
    assert _ffi.library_path() == "/elsewhere/libdrillcpp.so"


def test_a_missing_library_is_an_import_error_naming_the_file(monkeypatch):
    monkeypatch.delenv("DRILLCPP_LIBRARY", raising=False)
    monkeypatch.setattr(sys, "platform", "darwin")  # no .dylib in this package
    with pytest.raises(ImportError, match=r"libdrillcpp\.dylib.*DRILLCPP_LIBRARY"):
        _ffi.library_path()


# ---- 7. CLI: version, units, a leaf; no print in the library ----

def test_version_names_package_and_library(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    text = capsys.readouterr().out
    assert e.value.code == 0
    assert importlib.metadata.version("drillcpp") in text and f"library {dc.__version__}" in text
    assert f"ABI {lib.DRILLCPP_ABI_MAJOR}.{lib.DRILLCPP_ABI_MINOR}" in text
    r = subprocess.run([sys.executable, "-m", "drillcpp", "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout == text


def all_actions(p):
    for a in p._actions:
        if a.dest == "help":
            continue
        if hasattr(a, "choices") and isinstance(a.choices, dict):
            for sub in a.choices.values():
                yield from all_actions(sub)
        else:
            yield a


def test_every_cli_option_help_names_its_unit():
    actions = list(all_actions(cli.parser()))
    assert len(actions) > 8
    for a in actions:
        assert a.help and re.search(r"\[[^\]]+\]", a.help), (a.dest, a.help)
        if a.type is float:
            assert "[s]" in a.help, (a.dest, a.help)


def imports_of(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            yield ("." * node.level) + (node.module or "")
            for alias in node.names:
                yield ("." * node.level) + (node.module + "." if node.module else "") + alias.name
        elif isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)


def test_cli_is_a_leaf():
    for path in PKG.rglob("*.py"):
        if path.name in ("cli.py", "__main__.py"):
            continue
        bad = [m for m in imports_of(path) if m in (".cli", "drillcpp.cli") or m.endswith(".cli")]
        assert bad == [], path.name


def test_library_code_does_not_print():
    for path in PKG.rglob("*.py"):
        if path.name in ("cli.py", "reference.py"):  # the command-line entry points (python -m)
            continue
        tree = ast.parse(path.read_text())
        prints = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "print"]
        streams = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr in ("stdout", "stderr")]
        assert prints == [] and streams == [], path.name


def test_estimate_file_returns_its_summary_and_warns(case, tmp_path, capsys):
    t = np.arange(1, 401) * 0.01
    omega = np.ones_like(t)
    omega[100:250] = np.nan  # a dropout: over 10 % of the rows degraded
    log, est = tmp_path / "log.csv", tmp_path / "est.csv"
    log.write_text("t_s,omega_td_rad_s,tau_motor_Nm\n" + "".join(f"{a:.9g},{w:.9g},1000\n" for a, w in zip(t, omega)))
    path = tmp_path / "c.toml"
    case.save(str(path))
    from drillcpp.estimate import estimate_file
    with pytest.warns(dc.DrillcppWarning, match="degraded or lost"):
        s = estimate_file(str(path), str(log), str(est))
    assert capsys.readouterr().out == ""
    assert s["rows"] == 400 and s["skipped"] == 0 and s["degraded"] + s["lost"] > 0.1
    assert s["last"].columns == tuple(dc.EST_COLUMNS) and s["last"]["t_s"] == 4.0
    assert est.read_text().splitlines()[0] == ",".join(dc.EST_COLUMNS)


def test_run_demo_returns_data_and_prints_nothing(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from drillcpp.demo import run_demo
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing to warn about on the shipped case
        s = run_demo(str(tmp_path), duration_s=2.0)
    assert capsys.readouterr().out == ""
    assert {Path(f).name for f in s["files"]} == {"demo.png", "demo_timeseries.csv", "summary.json", "map.png",
                                                  "map_pi.csv", "map_impedance.csv"}
    assert set(s) >= {"mu_static", "a1_N", "phases", "realtime_factor"}


def test_estimate_file_sinks_see_every_written_row(tmp_path):
    """The live outputs (WITS0 out, the dashboard) hang on estimate_file's sinks: they
    get every block as written, the estimates and the log's columns of the same rows."""
    from drillcpp.estimate import estimate_file
    seen, logt = [], []
    out = tmp_path / "e.csv"
    estimate_file(str(ROOT / "cases" / "paper_1750m.toml"), str(ROOT / "examples" / "data" / "paper_1750m_si.csv"),
                  str(out), sinks=[lambda est, rows: (seen.append(est.copy()), logt.append(rows["t_s"].copy()))])
    written = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    got = np.vstack(seen)
    assert got.shape == written.shape and len(got) > 100
    np.testing.assert_allclose(got, written, rtol=1e-8, atol=1e-12)   # the CSV keeps 9 digits
    np.testing.assert_allclose(np.concatenate(logt), written[:, 0], atol=1e-9)
