"""The import graph of dfc: no cycle between modules, and no import from a lower stage to a higher one.

Every module of dfc/ is parsed (not imported) and each ``import``/``from ... import`` anywhere in it counts:
at module level, inside functions, and under ``if TYPE_CHECKING:`` (a type-only import still ties two
modules together: a mixin split over two files is one module in two pieces).

The stages, lowest first (a module may import its own stage and the stages below it):

0. ``units``, ``version``: plain helpers every stage uses (durations in ms, the version string).
1. ``lang``: the language itself, the schema, the kind table and the loader: what a file may say.
2. ``semantics``: what the language means independently of any backend: kernel discretisation, the
   convolution's definition, the noise streams; it reads the language's specs.
3. ``graph``: the resolved network (shapes, order, checks) built from a loaded architecture.
4. ``ir``: the step IR lowered from the graph (buffers, views, operations, plans).
5. ``compiler``: the backends that render a plan (NumPy source, C) and the compiled step.
6. ``reference``, ``runtime``: the reference interpreter (a second stepper over the graph) and the simulator,
   recordings and checkpoints, which step any stepper; neither knows about worlds.
7. ``adapters``: worlds and their bindings to ports, driven through the runtime's simulator.
8. ``app``, ``io``, ``sweep``, ``report``, ``viz``, ``live``, ``cli``: what users run, built from the stages
   below (a run job, importers and exporters, sweeps, reports, plots, the live view, the command line).

``dfc/__init__`` is the facade (``dfc.load``, ``dfc.compile``, ``dfc.Simulator``): it may import anything, and only
the top stage, which is what users run, may import it.
"""

from __future__ import annotations

import ast
import warnings
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "dfc"
RANK = {
    "units": 0, "version": 0, "lang": 1, "semantics": 2, "graph": 3, "ir": 4, "compiler": 5, "reference": 6, "runtime": 6,
    "adapters": 7, "app": 8, "io": 8, "sweep": 8, "report": 8, "viz": 8, "live": 8, "cli": 8,
}

PENDING_IR_REFACTOR: set[frozenset[str]] = set()
"""Cycles of dfc/compiler or dfc/ir that the step-IR refactor (issue 15) removes: the test names them and lets them
pass. Empty now: the codegen/updates and native/native_c mixin pairs are gone. TODO(lead): remove when it lands."""

PENDING_ELSEWHERE: dict[tuple[str, str], str] = {}
"""Imports against the stages in files of other sessions of issue 15: named by the test, let pass.
TODO(lead): remove each entry once its file is fixed."""
FACADE_RANK = 8


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The dfc modules ``name`` imports (``from package import module`` names the module)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:  # `import dfc.a.b.c` of a name inside a module
                target = target.rpartition(".")[0]
            if target.startswith("dfc") and target != name:
                found.add(target)
    return found


GRAPH = nx.DiGraph()
for _name, _path in MODULES.items():
    GRAPH.add_node(_name)
    GRAPH.add_edges_from((_name, _target) for _target in _imports(_name, _path))


def _stage(module: str) -> str:
    return module.split(".")[1] if module != "dfc" else "dfc"


def test_every_stage_of_dfc_has_a_rank():
    stages = {_stage(m) for m in MODULES} - {"dfc"}
    assert stages <= set(RANK), f"give these stages a rank (and say why in the docstring): {sorted(stages - set(RANK))}"


def test_no_import_cycle_between_modules():
    cycles = [frozenset(c) for c in nx.strongly_connected_components(GRAPH) if len(c) > 1]
    pending = [c for c in cycles if c in PENDING_IR_REFACTOR]
    if pending:
        text = "; ".join(" <-> ".join(sorted(c)) for c in pending)
        print(f"import cycles let pass until the IR refactor lands (PENDING_IR_REFACTOR): {text}")
        warnings.warn(f"import cycles let pass until the IR refactor lands: {text}", stacklevel=1)
    rest = [sorted(c) for c in cycles if c not in PENDING_IR_REFACTOR]
    assert not rest, "import cycles: " + "; ".join(" -> ".join(c) for c in rest)


def test_no_module_imports_a_higher_stage_or_the_facade():
    wrong, pending = [], []
    for source, target in GRAPH.edges:
        if source == "dfc":
            continue  # the facade imports anything
        have, want = RANK[_stage(source)], FACADE_RANK if target == "dfc" else RANK[_stage(target)]
        if want > have:
            text = f"{source} ({_stage(source)}, stage {have}) imports {target} ({_stage(target)}, stage {want})"
            (pending if (source, target) in PENDING_ELSEWHERE else wrong).append(text)
    if pending:
        print("imports against the stages let pass (PENDING_ELSEWHERE): " + "; ".join(pending))
        warnings.warn("imports against the stages let pass: " + "; ".join(pending), stacklevel=1)
    assert not wrong, "\n".join(sorted(wrong))


def test_the_checker_sees_imports_in_functions_and_under_type_checking(tmp_path):
    """The parser finds what the tests above rely on: a function-level, a relative and a TYPE_CHECKING import."""
    probe = tmp_path / "probe.py"
    probe.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from dfc.lang import kinds\n\ndef f():\n    import dfc.graph.network\n    from .state import initial_value\n")
    assert _imports("dfc.graph.probe", probe) == {"dfc.lang.kinds", "dfc.graph.network", "dfc.graph.state"}
