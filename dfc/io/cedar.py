"""``dfc import-cedar``: a Cedar architecture file (JSON format 1) -> dfc module files.

    report = import_cedar("mid.json", "out/", with_data=True)
    print(report.table())

Layout of the output: ``main.yaml`` is Cedar's root group; each group ``G`` becomes a module file
``G.yaml`` next to the file of its parent group, and its own subgroups live in the folder ``G/``
(``Locus_coerulus.yaml`` includes ``Locus_coerulus/Habbit.yaml``). Group connectors become the module's
``input_port``/``output_port``; plugins (the paper's ROS side) become ports too, re-exported by every
enclosing module up to ``main.yaml`` (``Locus_coerulus_Habbit_block``) so that a world can bind them.
Names follow ``dfc.io.names`` (runs of other characters -> ``_``; collisions get ``_2``, ``_3``...).

Every Cedar step gets one row in the report: what it became and why for anything unusual. The files are
built in a temporary directory, validated with dfc's own loader and graph checks, and only then moved
into place (``dfc.io.cedar_write``).
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from dfc.io.cedar_data import SavedSlot, read_data
from dfc.io.cedar_graph import End, Graph, Node
from dfc.io.cedar_json import CedarImportError, Group, Step, read_architecture
from dfc.io.checked import out_of_range
from dfc.io.cedar_params import Params, number
from dfc.io.cedar_library import CEDAR_NAMESPACES, PORT_CLASSES, port_role
from dfc.io.cedar_steps import CLASSES, PLUGINS, Built, Context, is_plugin, plugin_settings
from dfc.io.cedar_time import Timing, resolve_timing
from dfc.io.cedar_write import ModuleText, write_tree
from dfc.io.names import NameTable
from dfc.lang.schema import PROCESSING_KINDS, SLOTS
from dfc.units import format_duration, parse_duration_ms
from dfc.version import __version__

__all__ = ["CedarImportError", "Report", "Row", "import_cedar"]


@dataclass
class Row:
    """One Cedar step and what it became."""

    cedar: str  # Cedar path, e.g. "Core/decision  phasic"
    cls: str
    file: str  # the dfc module file, relative to the output directory
    names: list[str]  # the dfc element(s)
    kind: str  # the dfc kind ("input_port + output_port" for a plugin with both)
    note: str = ""


@dataclass
class Report:
    source: str
    out_dir: str
    rows: list[Row] = field(default_factory=list)
    modules: list[tuple[str, str]] = field(default_factory=list)  # (Cedar group, dfc file)
    collisions: list[tuple[str, str, str]] = field(default_factory=list)  # (file, Cedar name, dfc name)
    omitted: list[str] = field(default_factory=list)  # connections not imported, with the reason
    notes: list[str] = field(default_factory=list)  # timing, data, extras
    files: list[str] = field(default_factory=list)

    def counts(self) -> Counter:
        """(Cedar class, dfc kind) -> number of steps."""
        return Counter((r.cls, r.kind) for r in self.rows)

    def table(self) -> str:
        """The mapping as plain text: notes, then one line per Cedar step, then the summary."""
        lines = [f"dfc import-cedar {self.source} -> {self.out_dir}", ""]
        lines += [f"  {n}" for n in self.notes] + [""]
        head = ("Cedar step", "class", "dfc", "kind", "note")
        body = [(r.cedar, r.cls, f"{r.file}: {', '.join(r.names)}", r.kind, r.note) for r in self.rows]
        widths = [min(max(len(x[i]) for x in [head, *body]), 58) for i in range(4)]
        for item in [head, *body]:
            lines.append("  ".join(text.ljust(w) for text, w in zip(item[:4], widths)) + ("  " + item[4] if item[4] else ""))
        lines += ["", f"{len(self.rows)} Cedar steps:"]
        lines += [f"  {n:4d}  {cls} -> {kind}" for (cls, kind), n in sorted(self.counts().items(), key=lambda kv: (-kv[1], kv[0]))]
        lines += ["", "groups -> modules:"] + [f"  {g or '(root)'} -> {f}" for g, f in self.modules]
        if self.collisions:
            lines += ["", "name collisions (numeric suffix added):"] + [f"  {f}: `{o}` -> {n}" for f, o, n in self.collisions]
        ports = [r for r in self.rows if "port" in r.kind]
        if ports:
            lines += ["", "became ports (a world binds them; an unbound input port is 0):"]
            lines += [f"  {r.cedar} ({r.cls}) -> {r.file}: {', '.join(r.names) or 'no port (unconnected)'}" for r in ports]
        if self.omitted:
            lines += ["", "connections not imported:"] + [f"  {o}" for o in self.omitted]
        return "\n".join(lines) + "\n"


@dataclass
class _Module:
    """The dfc module being built for one Cedar group."""

    group: Group
    rel: str  # file, relative to the output directory
    name: str = ""  # the module's name in its parent
    names: NameTable = field(default_factory=NameTable)
    steps: dict[str, str] = field(default_factory=dict)  # Cedar step -> dfc element
    plugin_ports: dict[tuple[str, str], str] = field(default_factory=dict)  # (plugin, slot) -> port
    outputs: dict[tuple[str, str], str] = field(default_factory=dict)  # (step, output slot) -> its own element (Class.per_output)
    connectors: dict[str, str] = field(default_factory=dict)  # Cedar connector -> port
    exposed: list[tuple[str, dict[str, Any]]] = field(default_factory=list)  # plugin ports offered upwards
    text: ModuleText = field(default_factory=ModuleText)

    @property
    def stem(self) -> str:
        return Path(self.rel).stem


class _Importer:
    def __init__(self, path: Path, root: Group, graph: Graph, timing: Timing, saved: list[SavedSlot]):
        self.path = path
        self.root = root
        self.graph = graph
        self.timing = timing
        self.saved: dict[str, list[SavedSlot]] = {}
        for item in saved:
            self.saved.setdefault(item.element, []).append(item)
        self.used_data: set[int] = set()
        self.modules: dict[str, _Module] = {}
        self.report = Report(str(path), "")

    # -- names and files ------------------------------------------------------------------------
    def plan(self, group: Group, rel: str, name: str = "") -> _Module:
        m = _Module(group, rel, name)
        self.modules[group.path] = m
        children = "" if not group.path else f"{str(Path(rel).with_suffix(''))}/"
        for step in group.steps.values():
            if is_plugin(step.cls):
                slots = self.plugin_slots(step)
                for slot, _ in slots:
                    m.plugin_ports[(step.name, slot)] = m.names.add(step.name if len(slots) == 1 else f"{step.name} {slot}")
            else:
                m.steps[step.name] = m.names.add(step.name)
                if CLASSES[step.cls].per_output:
                    for slot in dict.fromkeys(e.source.slot for e in self.graph.outputs(Node(step.group.path, step.name, "step"))):
                        m.outputs[(step.name, slot)] = m.names.add(f"{step.name} {slot}")
        for sub in group.groups.values():
            sub_name = m.names.add(sub.name)
            self.plan(sub, f"{children}{sub_name}.yaml", sub_name)
        for connector in group.connectors:
            m.connectors[connector] = m.names.add(connector)
        return m

    def plugin_slots(self, step: Step) -> list[tuple[str, str]]:
        """(slot, "in" | "out") of a plugin: the listed ones for the paper's, else the connected ones."""
        plugin = PLUGINS.get(step.cls)
        if plugin is not None:
            return [(s, "out") for s in plugin.outputs] + [(s, "in") for s in plugin.inputs]
        node = Node(step.group.path, step.name, "step")
        outs = dict.fromkeys(e.source.slot for e in self.graph.outputs(node))
        ins = dict.fromkeys(e.target.slot for e in self.graph.inputs(node))
        return [(s, "out") for s in outs] + [(s, "in") for s in ins]

    # -- elements -------------------------------------------------------------------------------
    def emit(self, group: Group) -> None:
        m = self.modules[group.path]
        for sub in group.groups.values():
            self.emit(sub)
        for step in group.steps.values():
            (self.plugin if is_plugin(step.cls) else self.element)(m, step)
        for connector, is_input in group.connectors.items():
            node = Node(group.path, connector, "source" if is_input else "sink")
            shape = self.graph.shape(node, "output")
            kind = "input_port" if is_input else "output_port"
            what = "input" if is_input else "output"
            m.text.elements.append((m.connectors[connector], {"kind": kind, "shape": list(shape)}, f"Cedar {what} connector `{connector}`"))
        for sub in group.groups.values():
            self.include(m, self.modules[sub.path])
        for conn in group.connections:
            self.couple(m, conn)

    def element(self, m: _Module, step: Step) -> None:
        cls = CLASSES[step.cls]
        node = Node(step.group.path, step.name, "step")
        if cls.kind in PROCESSING_KINDS and not self.graph.inputs(node) and not cls.per_output:
            built = Built({"kind": "sum", "shape": list(self.graph.shape(node, cls.outputs[0]))}, "no input connected: outputs 0 (a dfc `sum` of nothing)")
        else:
            params = Params(step)
            built = cls.build(params, Context(self.graph.in_shape(node), self.timing.tick_ms(step), self.graph.slot_shapes(node)))  # type: ignore[misc]
            params.check_defaults()
        spec, notes = built.spec, [built.note] if built.note else []
        name = m.steps[step.name]
        if step.cls == "Preshape" and self.graph.inputs(node, "inhibition"):
            notes.append("its `inhibition` input is ignored by the plugin's code, so that connection is not imported")
        if step.path in self.timing.undriven:
            notes.append("no Cedar trigger steps it (Cedar would leave it at its initial state); dfc steps it every dt")
        for item in self.saved.get(step.path, []):
            notes.append(self.initial(m, step, name, spec, item))
        comment = f"Cedar {step.cls} `{step.name}`" + "".join(f"\n{n}" for n in notes)
        m.text.elements.append((name, spec, comment))
        names = [name]
        for slot, extra in built.outputs.items():  # a step whose output slots are elements of their own
            if (step.name, slot) in m.outputs:
                names.append(m.outputs[(step.name, slot)])
                m.text.elements.append((names[-1], extra, f"Cedar {step.cls} `{step.name}`, output `{slot}`"))
                m.text.couplings.append(({"from": name, "to": names[-1]}, ""))
        self.report.rows.append(Row(step.path, step.cls, m.rel, names, spec["kind"], "; ".join(notes)))

    def initial(self, m: _Module, step: Step, name: str, spec: dict[str, Any], item: SavedSlot) -> str:
        """Use a saved slot as the element's initial state; returns the note for the table."""
        self.used_data.add(id(item))
        where = f"{self.path.name}.data {item.role}/{item.slot}"
        if spec["kind"] not in ("field", "memory_trace") or item.slot != "activation":
            return f"{where} not used (only the `activation` of fields and Preshapes is a state)"
        shape = tuple(spec["shape"])
        values = item.values
        if not shape and values.shape == (1, 1):
            array = values.reshape(())
        elif len(shape) == 1 and values.shape in ((shape[0], 1), (1, shape[0])):
            array = values.reshape(shape)
        elif len(shape) == 2 and values.shape == shape:
            array = values
        else:
            raise CedarImportError(f"`{step.path}`: the data file holds a {values.shape[0]}x{values.shape[1]} matrix for its {item.slot}, the element has shape {list(shape)}")
        if np.all(array == array.flat[0]):
            spec["initial"] = number(float(array.flat[0]))
            return f"initial state from {where}: {float(array.flat[0]):g} everywhere"
        file = f"{m.stem}.{name}.npy"
        spec["initial_file"] = file
        m.text.arrays[file] = np.asarray(array, dtype=np.float64)
        return f"initial state from {where}: {file} (range {array.min():.4g} .. {array.max():.4g})"

    def plugin(self, m: _Module, step: Step) -> None:
        node = Node(step.group.path, step.name, "step")
        plugin = PLUGINS.get(step.cls)
        settings = plugin_settings(step)
        names, kinds = [], []
        what_kind = "step" if step.cls.startswith(CEDAR_NAMESPACES) else "plugin"
        for slot, direction in self.plugin_slots(step):
            name = m.plugin_ports[(step.name, slot)]
            if direction == "out":
                shape = self.graph.shape(node, slot)
                kind, what = "input_port", f"provides `{slot}`"
            else:
                sources = [self.graph.shapes.get(e.source, ()) for e in self.graph.inputs(node, slot)]
                shape = next((s for s in sources if s), ())
                kind, what = "output_port", f"reads `{slot}`"
            role = f": {plugin.role}" if plugin else port_role(step.cls)
            description = f"Cedar {what_kind} {step.cls} `{step.path}` {what}{role}" + (f" ({settings})" if settings else "")
            spec = {"kind": kind, "shape": list(shape), "description": description}
            m.text.elements.append((name, spec, f"Cedar {what_kind} {step.cls} `{step.name}`, slot `{slot}`"))
            m.exposed.append((name, spec))
            names.append(name)
            kinds.append(kind)
        if step.cls in PORT_CLASSES:
            note = "no meaning off the robot: a port, bound by a world"
        else:
            note = "plugin: a port, bound by a world" + ("" if plugin else "; unknown plugin, ports from its connections")
        if not names:
            note = "plugin without connections: nothing to bind, no port"
        self.report.rows.append(Row(step.path, step.cls, m.rel, names, " + ".join(dict.fromkeys(kinds)) or "-", note))

    def include(self, m: _Module, child: _Module) -> None:
        """Include a subgroup's module and re-export its plugin ports."""
        file = os.path.relpath(child.rel, os.path.dirname(m.rel) or ".")
        m.text.modules.append((child.name, file, f"Cedar group `{child.group.path}`"))
        for port, spec in child.exposed:
            name = m.names.add(f"{child.name}_{port}")
            m.text.elements.append((name, dict(spec), f"re-exports `{child.name}.{port}`"))
            coupling = {"from": name, "to": f"{child.name}.{port}"} if spec["kind"] == "input_port" else {"from": f"{child.name}.{port}", "to": name}
            m.text.couplings.append((coupling, ""))
            m.exposed.append((name, spec))

    # -- couplings ------------------------------------------------------------------------------
    def source_ref(self, m: _Module, end: End) -> tuple[str, Optional[str]]:
        node = end.node
        if node.role == "step":
            step = self.graph.steps[node]
            if is_plugin(step.cls):
                return m.plugin_ports[(step.name, end.slot)], None
            if (step.name, end.slot) in m.outputs:
                return m.outputs[(step.name, end.slot)], None
            return m.steps[step.name], "activation" if end.slot == "activation" and CLASSES[step.cls].kind == "field" else None
        if node.group == m.group.path:
            return m.connectors[node.name], None
        child = self.modules[node.group]
        return f"{child.name}.{child.connectors[node.name]}", None

    def target_ref(self, m: _Module, end: End) -> tuple[str, Optional[str], str]:
        """(reference, dfc slot or None for the default, kind of the target)."""
        node = end.node
        if node.role == "step":
            step = self.graph.steps[node]
            if is_plugin(step.cls):
                return m.plugin_ports[(step.name, end.slot)], None, "output_port"
            cls = CLASSES[step.cls]
            return m.steps[step.name], cls.inputs[end.slot], cls.kind
        if node.group == m.group.path:
            return m.connectors[node.name], None, "output_port"
        child = self.modules[node.group]
        return f"{child.name}.{child.connectors[node.name]}", None, "input_port"

    def couple(self, m: _Module, conn: Any) -> None:
        edge = next(e for e in self.graph.edges if e.connection is conn)
        if edge in self.graph.empty:
            node = edge.source.node
            reason = f"it carries nothing: output connector `{node.group}/{node.name}` is connected to nothing inside its group"
            m.text.omitted.append(f"not imported: Cedar connection `{conn.text}`: {reason}")
            self.report.omitted.append(f"{m.group.label}: `{conn.text}`: {reason}")
            return
        target_step = self.graph.steps.get(edge.target.node)
        if target_step is not None and not is_plugin(target_step.cls) and edge.target.slot in CLASSES[target_step.cls].ignored:
            reason = CLASSES[target_step.cls].ignored[edge.target.slot]
            text = f"{m.group.label}: `{conn.text}`: {reason}"
            m.text.omitted.append(f"not imported: Cedar connection `{conn.text}`: {reason}")
            self.report.omitted.append(text)
            return
        source, output = self.source_ref(m, edge.source)
        target, slot, kind = self.target_ref(m, edge.target)
        coupling: dict[str, Any] = {"from": source, "to": target}
        if output and output != "sigmoid":
            coupling["output"] = output
        if slot and slot != SLOTS[kind][0]:
            coupling["slot"] = slot
        m.text.couplings.append((coupling, ""))

    # -- the whole import ------------------------------------------------------------------------
    def build(self) -> dict[str, ModuleText]:
        main = self.plan(self.root, "main.yaml")
        self.emit(self.root)
        unused = [s for items in self.saved.values() for s in items if id(s) not in self.used_data]
        for item in unused:
            self.report.notes.append(f"data for `{item.element}` {item.role}/{item.slot} not used: the element is a plugin or has no state")
        for m in self.modules.values():
            m.text.header = [f"Cedar {m.group.label} of {self.path.name}, imported by `dfc import-cedar` (dfc {__version__}).", "See import-report.md for what each Cedar step became."]
            self.report.modules.append((m.group.path, m.rel))
            self.report.collisions += [(m.rel, original, given) for original, _, given in m.names.collisions]
        main.text.header = [
            f"{self.path.name}, imported by `dfc import-cedar` (dfc {__version__}): one module file per Cedar group.",
            *self.timing.lines,
        ]
        if main.exposed:
            if any("port" in r.kind and "." in r.cls for r in self.report.rows):
                main.text.header.append(
                    "Cedar plugins and Cedar steps with no meaning off the robot (images, cameras, network) are ports:"
                    " an input_port for what the step provides, an output_port for what it reads; all are re-exported here for a world to bind."
                )
            else:
                main.text.header.append("Cedar plugins (ROS side) are ports: an input_port for what a plugin provides, an output_port for what it reads; all are re-exported here for a world to bind.")
        main.text.top = {"name": self.path.name.split(".")[0] or "cedar", "description": f"Imported from Cedar: {self.path.name}", "dt": format_duration(self.timing.dt_ms)}
        self.report.notes = [*self.timing.lines, *(x for g in self.root.walk() for x in g.extras), *self.report.notes]
        return {m.rel: m.text for m in self.modules.values()}


def _validate(main: Path) -> None:
    """Load and check the generated files with dfc itself; any error aborts the import."""
    from dfc.graph.network import build_network
    from dfc.lang.diagnostics import DiagnosticError, Diagnostics
    from dfc.lang.loader import load

    diag = Diagnostics()
    try:
        build_network(load(main, diagnostics=diag), diag)
    except DiagnosticError as exc:
        user = out_of_range(exc.diagnostics, str(main.parent), "OUTPUT")
        if user:
            raise CedarImportError(f"{user}\n  (the names are those of the generated dfc files; the table of `dfc import-cedar` maps them to Cedar steps)") from None
        errors = [d.format() for d in exc.diagnostics.sorted() if d.severity == "error"][:8]
        raise CedarImportError("the generated dfc files do not validate (a bug in the importer; please report it):\n  " + "\n  ".join(errors)) from None


def import_cedar(
    source: Union[str, Path],
    out_dir: Union[str, Path],
    with_data: bool = False,
    dt: Optional[str] = None,
    force: bool = False,
) -> Report:
    """Import a Cedar architecture into ``out_dir`` (``main.yaml`` + one module per group).

    ``with_data`` loads ``SOURCE.data`` (Cedar's saved state) as initial values; ``dt`` (e.g. ``"20 ms"``)
    overrides the triggers' step size. Raises ``CedarImportError`` naming the offending element; on
    error nothing is written.
    """
    path = Path(source)
    dt_ms = None
    if dt is not None:
        try:
            dt_ms = parse_duration_ms(dt)
        except ValueError as exc:
            raise CedarImportError(f"--dt: {exc}") from None
        if dt_ms <= 0:
            raise CedarImportError("--dt must be > 0")
    root = read_architecture(path)
    graph = Graph(root)
    timing = resolve_timing(root, dt_ms)
    saved: list[SavedSlot] = []
    if with_data:
        data = path.with_name(path.name + ".data")
        if not data.exists():
            raise CedarImportError(f"--with-data: there is no data file {data}")
        saved = read_data(data, root)
    importer = _Importer(path, root, graph, timing, saved)
    files = importer.build()
    report = importer.report
    report.out_dir = str(out_dir)
    report.files = write_tree(Path(out_dir), files, {"import-report.md": "```\n" + report.table() + "```\n"}, _validate, force)
    return report
