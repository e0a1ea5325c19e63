"""The lowering's state and its shared helpers: names, buffers, constants, flags, writes and guards.

``Lowering`` is what every per-kind lowering function (dfc/ir/lower/kinds.py, fields.py, dynamics.py) receives:
it knows the network, the layout, where every output lives (``out``), the zero flags computed so far
(``flags``: None when the value may be anything, ``FALSE`` when it is exactly zero) and the decisions the
analyses made before lowering (analysis.py: slot buffers, shared projections).
"""

from __future__ import annotations

from enum import Enum
from typing import Any, Callable, Optional, Union

import numpy as np

from dfc.graph.network import Network, Node, Signal
from dfc.ir.layout import FieldGroup, Layout, build_layout, read_locations
from dfc.ir.ops import TRUE, Cond, Copy, Fill, Guard, Line, Op, Operand, Role, Ufunc, View, any_of, bcast
from dfc.ir.plan import ConvChoice, NoiseRequest
from dfc.lang.kinds import KINDS, default_output, slot_shape
from dfc.lang.model import Step

Write = Union[Operand, Callable[[View], Op]]
"""A value to store: an operand (copied or added), or the operation that writes it into a given ``out``."""


class SlotAlias(Enum):
    """The slot decision "no buffer of its own: read the single producer's output" (``ALIAS``), a typed
    sentinel beside a buffer name (``str``) and ``None`` (nothing connected, or read at use)."""

    ALIAS = "alias"


ALIAS = SlotAlias.ALIAS
SlotBuffer = Union[str, SlotAlias, None]
"""What ``Lowering.slot_buffer`` holds for an input slot: its buffer's name, ``ALIAS`` or None."""


class Lowering:
    """The state of lowering one network: what has been emitted so far (phase lists, buffers, constants, noise
    requests, flags) and the analyses' decisions; passed to every per-kind lowering function."""

    def __init__(self, network: Network, batch: int, dtype: np.dtype):
        self.net = network
        self.batch = batch
        self.dtype = np.dtype(dtype)
        self.layout: Layout = build_layout(network, batch, dtype)
        self.constants: dict[str, Any] = {}
        self.noise: list[NoiseRequest] = []
        self.convolutions: list[ConvChoice] = []
        self.aliases: dict[str, str] = {}
        self.initial: dict[str, Any] = {}
        self.row_bounds: dict[str, tuple[str, str, int]] = {}
        self.bind_views: list[tuple[str, View]] = []
        self.outputs: list = []  # f(u) of every field: after each update (and after a reset or load)
        self.phase1: list = []  # zero flags of the outputs, at the start of a step
        self.phase2: list = []
        self.phase3: list = []
        self.phase4: list = []  # the fields' Euler updates, each range followed by its new f(u)
        self.flags: dict[tuple[str, str], Optional[Cond]] = {}
        self.reads = read_locations(self.layout)
        self.consumers: dict[str, list[tuple[Node, str]]] = {nid: [] for nid in network.nodes}
        for node in network.nodes.values():
            for slot, sigs in node.inputs.items():
                for sig in sigs:
                    self.consumers[sig.node].append((node, slot))
        # decisions of the analyses (analysis.py), made before any operation is emitted
        self.slot_buffer: dict[tuple[str, str], SlotBuffer] = {}  # None: no buffer; ALIAS: the producer's own
        self.slot_mode: dict[tuple[str, str], str] = {}
        self._tmp_count = 0

    # ------------------------------------------------------------------------------------------ names
    def ident(self, node: Node) -> str:
        return self.layout.ident(node)

    def out(self, node_id: str, output: str = "output") -> View:
        kind = self.net.nodes[node_id].kind
        if output == "output" and kind in KINDS and "output" not in KINDS[kind].outputs:
            output = default_output(kind)
        name = self.reads[(node_id, output)]
        return View(self.aliases.get(name, name))

    def stable(self, src: Operand) -> bool:
        """A whole field output f(u) or a trace's (boost's) state: computed before phase 2 and unchanged during it."""
        if not isinstance(src, View) or src.text != src.name:
            return False
        return src.text in self._stable_names

    @property
    def _stable_names(self) -> set[str]:
        names = getattr(self, "_stable", None)
        if names is None:
            # the default outputs of the kinds whose outputs come from the state before the update
            names = self._stable = {self.reads[(n.id, default_output(n.kind))] for n in self.net.nodes.values() if n.kind in KINDS and not KINDS[n.kind].in_flow}
        return names

    def shape_of(self, sig: Signal) -> tuple[int, ...]:
        return self.net.nodes[sig.node].output_shape(sig.output)

    def buffer(self, name: str, shape: tuple[int, ...], role: Role = Role.SCRATCH, description: str = "", zeroed: bool = True, boolean: bool = False) -> View:
        if name not in self.layout.buffers:
            self.layout.add(name, shape, role, description, zeroed, boolean)
        return View(name)

    def tmp(self, shape: tuple[int, ...], hint: str = "t") -> View:
        self._tmp_count += 1
        return self.buffer(f"tmp{self._tmp_count}_{hint}", shape, Role.SCRATCH, zeroed=False)

    def const(self, name: str, value: Any) -> View:
        if isinstance(value, np.ndarray):
            value = np.ascontiguousarray(value, dtype=self.dtype if value.dtype.kind == "f" else value.dtype)
        self.constants[name] = value
        return View(name)

    def group_params(self, group: FieldGroup, start: int, stop: int, name: str, values: list[float]) -> Operand:
        """One literal when every field of the range has the same value, else a (1, k, 1...) constant."""
        if len(set(values)) == 1:
            return float(values[0])
        nd = len(group.shape)
        arr = np.asarray(values, dtype=float).reshape((1, len(values)) + (1,) * nd)
        return self.const(f"P_{group.name}_{start}_{name}", arr)

    def flat_params(self, value: Operand, group: FieldGroup) -> Operand:
        """A per-field parameter array reshaped to (1, k), for (B, k) sums; literals pass through."""
        if isinstance(value, View):
            flat = f"{value.text}_k"
            self.constants[flat] = self.constants[value.text].reshape(1, group.k)
            return View(flat)
        return value

    # ------------------------------------------------------------------------------------------ slots
    def slot_shape(self, node: Node, slot: str) -> tuple[int, ...]:
        """The shape of a slot's sum: the kind's rule (dfc/lang/kinds.py); a gate is 0-D unless a coupling into it
        has a shape; a processing step's input has the step's shape."""
        fixed = slot_shape(node.kind, node.spec, node.shape, slot)
        if fixed is not None:
            return fixed
        if slot == "gate":
            sigs = node.inputs["gate"]
            return node.shape if sigs and any(self.shape_of(s) for s in sigs) else ()
        return node.shape

    def slot_value(self, node: Node, slot: str) -> Optional[View]:
        """The view holding the summed input of a slot (None when nothing is connected)."""
        buf = self.slot_buffer.get((node.id, slot))
        if buf is ALIAS:
            sig = node.inputs[slot][0]
            return self.out(sig.node, sig.output)
        return None if buf is None else View(buf)

    def field_output(self, sig: Signal) -> bool:
        """A field's f(u): valid during the step, recomputed at its end (so never aliased by an output)."""
        return self.net.nodes[sig.node].kind == "field" and sig.output in ("sigmoid", "output")

    def input_expr(self, node: Node) -> tuple[Operand, Optional[Cond]]:
        """The input of a processing node (and its zero flag)."""
        sigs = node.inputs.get("input", [])
        if len(sigs) == 1 and self.slot_buffer.get((node.id, "input")) is None:
            sig = sigs[0]
            expr = self.out(sig.node, sig.output)
            if not self.shape_of(sig) and node.shape and node.kind != "projection" and not (isinstance(node.spec, Step) and node.spec.op == "projection"):
                expr = expr.suffix(bcast(len(node.shape)))
            return expr, self.flags.get((sig.node, sig.output))
        buf = self.slot_value(node, "input")
        return (0.0 if buf is None else buf), any_of([self.flags.get((s.node, s.output)) for s in sigs])

    # ------------------------------------------------------------------------------------------ writes
    def guard(self, flag: Optional[Cond], body: list, otherwise: list, target: list) -> None:
        """``body`` when ``flag`` may be nonzero, ``otherwise`` when it is exactly zero: a ``Guard`` on the flag,
        ``TRUE`` when nothing is known (None), ``FALSE`` when it is known to be zero; the pass
        ``fold_known_flags`` (dfc/ir/passes/core.py) replaces the known ones by their block."""
        target.append(Guard(TRUE if flag is None else flag, list(body), list(otherwise)))

    def destination(self, node: Node) -> tuple[View, str]:
        name = self.reads.get((node.id, "output"))
        assert name is not None, node.id
        if name not in self.layout.buffers and name not in self.layout.views:
            self.buffer(name, node.shape, Role.OUTPUT, f"output of {node.label}")
            self.layout.buffers[name].internal = node.element is None and not node.starts_silent
        return View(name), "write"

    def write(self, value: Write, dst: View, mode: str, shape: tuple[int, ...]) -> list:
        """Store a computed value into dst (mode ``write``) or add it (``add``)."""
        if callable(value):
            if mode == "write":
                return [value(dst)]
            t = self.tmp(shape)
            return [Line([value(t), Ufunc("add", (dst, t), dst)])]
        if mode == "write":
            return [Copy(dst, value)]
        return [Ufunc("add", (dst, value), dst)]

    @staticmethod
    def zero(dst: View, mode: str) -> list:
        return [Fill(dst, 0.0)] if mode == "write" else []


