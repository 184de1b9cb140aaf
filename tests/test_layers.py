"""The Python package is layered: each module imports only modules of lower
layers (LAYERS, lowest first; modules of one layer are peers and do not import
each other), so there is no import circle, and no import inside a function
exists to dodge one. No module is over MAX_LINES lines, and the README's
layout section lists exactly the package's modules, in this order.

Read with ast, nothing imported: every import of the package's own modules,
at the top of a module or inside a function, counts. An import of a module
of a subpackage (``drillcpp.io.csv``) also runs the subpackage's __init__
(``io``), so it counts as an import of both."""
import ast
import functools
import re
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "python" / "drillcpp"
README = PKG.parents[1] / "README.md"
MAX_LINES = 600

# Lowest first. A name is the module's path in the package without ".py"
# ("io.csv"); "io" is io/__init__.py, "__init__" the package's own.
LAYERS = [
    ("_ffi",),                       # cdef, loading the library, errors, check()
    ("_table",),                     # column names, Table
    ("_handle",),                    # Handle, StandaloneHandle, out_array
    ("_stream",),                    # Progress, block writers, size and disk checks
    ("_tasks",),                     # tasks in this process, local processes or Dask
    ("units",),                      # RPM, DEG, M_H; rig units (pint)
    ("case",),                       # the case document and its tables
    ("operating_points",),           # the bit-rock law from operating points (drillcpp_opfit); its rows
    ("reference", "simulator", "observer", "formation", "depth_follow"),
    ("io.channels",),                # channels, channel maps, column resolution
    ("io.log",),                     # Log: clock, nulls, conversion to SI
    ("io.csv", "io.las", "io.witsml", "io.writers", "io.wits0", "io.wits0_server"),
    ("io.wits0_source",),            # a live WITS0 feed as a Log (TCP, stdin, a serial device)
    ("io.read",),                    # open_log, read_log: the format by content
    ("io.survey",),                  # read_survey, write_survey
    ("io",),                         # drillcpp.io: every reader and writer by name
    ("rigstate",),                   # rig states and depth tracking (the C detector)
    ("friction",),                   # the string at depth, tare, mu per off-bottom window
    ("plotting",),
    ("rig_log",),                    # formation sensing from a rig log (the operating-point path)
    ("_state",),                     # estimate --state: the checkpoint file
    ("estimate",),
    ("wits0_out", "dashboard_feed", "dashboard_replay"),  # WITS0 frames out, a log as a WITS0 source;
                                     # the dashboard's bounded store; a log replayed into a growing file
    ("dashboard",),                  # drillcpp dashboard: the page's server over estimate_file with a sink
    ("sweeps",),
    ("demo",),
    ("cli_wits0", "cli_dashboard"),  # the command line's WITS0 and dashboard parts (for cli)
    ("cli",),
    ("__init__", "__main__"),
]
LAYER = {m: i for i, layer in enumerate(LAYERS) for m in layer}


def module_name(path: Path) -> str:
    rel = path.relative_to(PKG).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts.pop()
    return ".".join(parts)


@functools.cache
def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def is_package(name: str) -> bool:
    return name == "__init__" or (PKG / name.replace(".", "/") / "__init__.py").is_file()


def resolve(name: str, target: str) -> list[str]:
    """The package modules an import of `target` (relative to drillcpp, "" the
    package itself) from module `name` runs: the module and the subpackages
    above it that `name` is not inside."""
    if target in ("", "__init__"):
        return ["__init__"]
    parts = target.split(".")
    out = []
    for i in range(1, len(parts) + 1):
        m = ".".join(parts[:i])
        if m in LAYER or (PKG / (m.replace(".", "/") + ".py")).is_file() or is_package(m):
            if not (name == m or name.startswith(m + ".")):  # a subpackage's __init__ runs before its modules
                out.append(m)
    return out


def package_imports(name: str, path: Path) -> list[tuple[int, str, bool]]:
    """(line, imported module, at module level) of every import of the package's modules."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = name.split(".") if is_package(name) and name != "__init__" else name.split(".")[:-1]
    nested: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            nested |= {id(n) for n in ast.walk(node) if n is not node}
    found = []
    for node in ast.walk(tree):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name[len("drillcpp."):] if a.name != "drillcpp" else "" for a in node.names
                       if a.name == "drillcpp" or a.name.startswith("drillcpp.")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - (node.level - 1)] if node.level > 1 else here
                mod = ".".join(base + ([node.module] if node.module else []))
            elif node.module and (node.module == "drillcpp" or node.module.startswith("drillcpp.")):
                mod = node.module[len("drillcpp."):] if node.module != "drillcpp" else ""
            else:
                continue
            for a in node.names:  # `from . import io`: the module io; `from .case import Case`: case
                sub = f"{mod}.{a.name}" if mod else a.name
                targets.append(sub if sub in modules() else mod)
        for t in targets:
            for m in resolve(name, t):
                if m != name:
                    found.append((node.lineno, m, id(node) not in nested))
    return sorted(set(found))


def test_the_check_sees_imports_in_functions_and_through_subpackages(tmp_path):
    src = tmp_path / "m.py"
    src.write_text("def f():\n    from . import sweeps\nfrom .io.csv import CsvLog\nimport drillcpp\n")
    got = {(m, top) for _, m, top in package_imports("case", src)}
    assert got == {("sweeps", False), ("io", True), ("io.csv", True), ("__init__", True)}


def test_every_module_has_a_layer():
    assert sorted(modules()) == sorted(LAYER), "add a new module to LAYERS (and the README's layout)"


def test_modules_import_only_lower_layers():
    bad = []
    for name, path in modules().items():
        for line, m, _ in package_imports(name, path):
            if m not in LAYER or name not in LAYER or LAYER[m] >= LAYER[name]:
                bad.append(f"{path.relative_to(PKG)}:{line} imports {m}")
    assert bad == [], "imports of a module of the same or a higher layer:\n" + "\n".join(bad)


def test_package_imports_are_at_module_level():
    bad = [f"{path.relative_to(PKG)}:{line} imports {m} inside a function or class"
           for name, path in modules().items() for line, m, top in package_imports(name, path) if not top]
    assert bad == [], "\n".join(bad)


def test_no_module_is_over_max_lines():
    long = {str(p.relative_to(PKG)): n for p in modules().values()
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert long == {}, f"modules over {MAX_LINES} lines: split them"


def readme_modules() -> list[str]:
    """The modules the README's layout section lists under `python/drillcpp/`, in order."""
    text = README.read_text(encoding="utf-8")
    layout = text.split("\n## Layout\n", 1)[1].split("\n## ", 1)[0]
    part = layout.split("`python/drillcpp/`", 1)[1].split("`tests/`", 1)[0]
    return [m for m in re.findall(r"`((?:\w+/)*\w+\.py)`", part) if not m.startswith("tests/")]


def test_readme_layout_lists_the_package_in_layer_order():
    listed = readme_modules()
    files = sorted(str(p.relative_to(PKG)) for p in modules().values())
    assert sorted(listed) == files, "the README's layout section and python/drillcpp/ differ"
    layers = [LAYER[module_name(PKG / f)] for f in listed]
    assert layers == sorted(layers), "the README lists the modules out of layer order"
