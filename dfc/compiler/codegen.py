"""Generate the step function: the plan over preallocated buffers, written out as NumPy source.

One step (docs/semantics.md):

1. outputs f(u) of every field from the state before the update;
2. every coupling and processing step in topological order, accumulating into input sums;
3. the explicit Euler update of every field, memory trace, boost ramp, slow boost and Hebbian weight.

The source is readable: each statement carries a comment naming the element or coupling it implements.
Work on inputs that are exactly zero (Heaviside/ReLU outputs below threshold, empty memory traces,
closed gates, ports at zero) is skipped with a runtime check, which changes the speed, never the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Optional

import numpy as np

from dfc.compiler.convolution import Strided, choose_method, make_convolution
from dfc.semantics.kernels import centre_value, kernel_terms
from dfc.compiler.layout import FieldGroup, Layout, build_layout, read_locations
from dfc.compiler.literals import _bcast, _lit
from dfc.compiler.updates import EulerUpdates, hebbian_sizes
from dfc.graph.network import Network, Node, Signal
from dfc.lang.model import Step, kernel_label

_COMPRESS = {"sum": "np.add.reduce", "mean": "np.mean", "max": "np.maximum.reduce", "min": "np.minimum.reduce"}
"""Projections' compressions; the ufuncs' own reduce skips np.max's Python wrapper (1.3 us a call here)."""


@dataclass
class NoiseRequest:
    name: str  # the adder's name in the generated code
    path: str  # element path (stream key)
    shape: tuple[int, ...]
    scale: float  # added to the input sum: q / sqrt(dt / 1 ms)
    members: tuple[tuple[str, float], ...] = ()  # a group of 0-D fields: (path, scale) per column


@dataclass
class ConvChoice:
    where: str
    kernels: str
    shape: tuple[int, ...]
    border: str
    method: str
    estimated_us: float


@dataclass
class Generated:
    source: str
    layout: Layout
    constants: dict[str, Any]
    noise: list[NoiseRequest]
    convolutions: list[ConvChoice]
    reads: dict[tuple[str, str], str]
    aliases: dict[str, str]
    initial: dict[str, Any]  # buffer or view name -> initial value (scalar or array without batch axis)
    row_bounds: dict[str, tuple[str, str, int]] = field(default_factory=dict)  # Hebbian -> (bound, W, rows)


class Codegen(EulerUpdates):
    """The plan of one network, as source: phase 1 and 2 here, phase 3 in ``EulerUpdates``."""

    def __init__(self, network: Network, batch: int, dtype: np.dtype, convolution: Optional[str] = None, native: bool = False):
        self.net = network
        self.native = native  # the step will run native kernels: the `taps` convolution is on offer
        self.batch = batch
        self.dtype = np.dtype(dtype)
        self.force_method = convolution
        self.layout = build_layout(network, batch, dtype)
        self.constants: dict[str, Any] = {}
        self.noise: list[NoiseRequest] = []
        self.convolutions: list[ConvChoice] = []
        self.aliases: dict[str, str] = {}
        self.initial: dict[str, Any] = {}
        self.row_bounds: dict[str, tuple[str, str, int]] = {}
        self.bind_views: list[tuple[str, str]] = []  # derived views built at bind time: (name, expression)
        self.outputs: list[str] = []  # f(u) of every field: after each update (and after a reset or load)
        self.phase1: list[str] = []  # zero flags of the outputs, at the start of a step
        self.phase2: list[str] = []
        self.phase3: list[str] = []
        self.phase4: list[str] = []  # the fields' Euler updates, each range followed by its new f(u)
        self.flags: dict[tuple[str, str], Optional[str]] = {}
        self.reads = read_locations(self.layout)
        self.consumers: dict[str, list[tuple[Node, str]]] = {nid: [] for nid in network.nodes}
        for node in network.nodes.values():
            for slot, sigs in node.inputs.items():
                for sig in sigs:
                    self.consumers[sig.node].append((node, slot))
        self.fused: dict[str, tuple[str, str]] = {}  # producer id -> (slot buffer, "write"|"add")
        self.slot_buffer: dict[tuple[str, str], Optional[str]] = {}
        self.slot_mode: dict[tuple[str, str], str] = {}
        self._tmp_count = 0

    # ------------------------------------------------------------------------------------------
    # naming helpers
    def ident(self, node: Node) -> str:
        return self.layout.ident(node)

    def out(self, node_id: str, output: str = "output") -> str:
        node = self.net.nodes[node_id]
        if node.kind == "field" and output == "output":
            output = "sigmoid"
        if node.kind in ("memory_trace", "slow_boost", "iterative_boost") and output == "output":
            output = "activation"
        name = self.reads[(node_id, output)]
        return self.aliases.get(name, name)

    def shape_of(self, sig: Signal) -> tuple[int, ...]:
        return self.net.nodes[sig.node].output_shape(sig.output)

    def buffer(self, name: str, shape: tuple[int, ...], role: str = "scratch", description: str = "", zeroed: bool = True, boolean: bool = False) -> str:
        if name not in self.layout.buffers:
            self.layout.add(name, shape, role, description, zeroed, boolean)
        return name

    def tmp(self, shape: tuple[int, ...], hint: str = "t") -> str:
        self._tmp_count += 1
        return self.buffer(f"tmp{self._tmp_count}_{hint}", shape, "scratch", zeroed=False)

    def const(self, name: str, value: Any) -> str:
        if isinstance(value, np.ndarray):
            value = np.ascontiguousarray(value, dtype=self.dtype if value.dtype.kind == "f" else value.dtype)
        self.constants[name] = value
        return name

    # ------------------------------------------------------------------------------------------
    def _plan_folds(self) -> None:
        """A coupling's kernel step followed by its gain step becomes one convolution (amplitudes times the
        gain): one pass less per step, and no buffer for the unscaled result."""
        self.folds: dict[str, Node] = {}
        self.folded: set[str] = set()
        for node in self.net.nodes.values():
            if not (isinstance(node.spec, Step) and node.spec.op == "gain") or node.starts_silent or len(node.inputs["input"]) != 1:
                continue
            sig = node.inputs["input"][0]
            k = self.net.nodes[sig.node]
            if (isinstance(k.spec, Step) and k.spec.op == "kernel" and k.shape and k.shape == node.shape and not k.starts_silent
                    and len(self.consumers[k.id]) == 1 and k.id not in self.fused and self.slot_buffer.get((node.id, "input")) is None):
                self.folds[node.id] = k
                self.folded.add(k.id)

    def generate(self) -> Generated:
        self._plan_slots()
        self._plan_folds()
        self._count_shared_terms()
        self._emit_phase1()
        self._emit_phase2()
        self._emit_phase3()
        source = self._source()
        return Generated(source, self.layout, self.constants, self.noise, self.convolutions, self.reads, self.aliases, self.initial, self.row_bounds)

    # ------------------------------------------------------------------------------------------
    # slots and fusion
    def _slot_shape(self, node: Node, slot: str) -> tuple[int, ...]:
        if node.kind == "hebbian":
            return {"pre": tuple(node.spec.pre_shape), "post": tuple(node.spec.post_shape), "gate": ()}[slot]
        if node.kind == "boost":
            return ()
        if slot == "gate":
            sigs = node.inputs["gate"]
            return node.shape if sigs and any(self.shape_of(s) for s in sigs) else ()
        if node.kind in ("slow_boost", "iterative_boost"):
            return node.shape
        return node.shape

    def _plan_slots(self) -> None:
        for node in self.net.nodes.values():
            ident = self.ident(node)
            for slot, sigs in node.inputs.items():
                key = (node.id, slot)
                if node.kind == "field":
                    self.slot_buffer[key] = f"s_{ident}"
                    self.slot_mode[key] = "group"
                    continue
                if not sigs:
                    self.slot_buffer[key] = None
                    continue
                shape = self._slot_shape(node, slot)
                if node.kind == "product":  # factors are read one by one, never summed
                    self.slot_buffer[key] = None
                    continue
                single = len(sigs) == 1
                if single and node.in_flow and node.kind not in ("input_port", "output_port", "boost") and slot == "input":
                    # a processing step with one input reads its producer directly (broadcast at use)
                    self.slot_buffer[key] = None
                    continue
                if single and self.shape_of(sigs[0]) == shape and not self._fusable(sigs[0]) and not self._is_state(sigs[0]):
                    self.slot_buffer[key] = "alias"
                    continue
                name = self.buffer(f"i_{ident}_{slot}", shape, "input", f"input `{slot}` of {node.id}")
                self.slot_buffer[key] = name
                self.slot_mode[key] = "write" if single else "add"
        for node in self.net.nodes.values():
            if self._fusable_node(node):
                (consumer, slot), = self.consumers[node.id]
                buf = self.slot_buffer.get((consumer.id, slot))
                if buf and buf != "alias" and self._slot_shape(consumer, slot) == node.shape:
                    mode = self.slot_mode[(consumer.id, slot)]
                    self.fused[node.id] = (buf, "add" if mode == "group" else mode)

    def _field_output(self, sig: Signal) -> bool:
        """A field's f(u): valid during the step, recomputed at its end (so never aliased by an output)."""
        return self.net.nodes[sig.node].kind == "field" and sig.output in ("sigmoid", "output")

    def _is_state(self, sig: Signal) -> bool:
        """True for outputs that *are* state buffers, updated in place in phase 3: an input must copy them
        in phase 2, or an element updated later in phase 3 would read the new value (not synchronous)."""
        kind = self.net.nodes[sig.node].kind
        return (kind == "field" and sig.output == "activation") or (kind in ("memory_trace", "slow_boost", "iterative_boost") and sig.output == "activation") or sig.output == "weights"

    def _fusable_node(self, node: Node) -> bool:
        """A coupling step with one consumer can write straight into that consumer's input sum (not into a
        product, whose factors are multiplied one by one)."""
        if node.element is not None or node.starts_silent or len(self.consumers[node.id]) != 1:
            return False
        return self.consumers[node.id][0][0].kind != "product"

    def _fusable(self, sig: Signal) -> bool:
        node = self.net.nodes[sig.node]
        if not self._fusable_node(node):
            return False
        (consumer, slot), = self.consumers[node.id]
        return self._slot_shape(consumer, slot) == node.shape and consumer.kind == "field"

    def slot_value(self, node: Node, slot: str) -> Optional[str]:
        """The name holding the summed input of a slot (None when nothing is connected)."""
        key = (node.id, slot)
        buf = self.slot_buffer.get(key)
        if buf == "alias":
            sig = node.inputs[slot][0]
            return self.out(sig.node, sig.output)
        return buf

    def input_expr(self, node: Node) -> tuple[str, Optional[str]]:
        """The input of a processing node (and its zero flag)."""
        sigs = node.inputs.get("input", [])
        if len(sigs) == 1 and self.slot_buffer.get((node.id, "input")) is None:
            sig = sigs[0]
            expr = self.out(sig.node, sig.output)
            nd_in = len(self.shape_of(sig))
            if nd_in == 0 and node.shape and node.kind not in ("projection",) and not (isinstance(node.spec, Step) and node.spec.op == "projection"):
                expr += _bcast(len(node.shape))
            return expr, self.flags.get((sig.node, sig.output))
        buf = self.slot_value(node, "input")
        flags = [self.flags.get((s.node, s.output)) for s in sigs]
        return buf or "0.0", (None if any(f is None for f in flags) else " or ".join(f"({f})" for f in flags) or "False")

    # ------------------------------------------------------------------------------------------
    # phase 1: field outputs
    def _sigmoid(self, spec: Any, src: str, dst: str, tmp: str, params: Optional[dict[str, str]] = None) -> list[str]:
        p = params or {}
        kind = spec.kind
        if kind == "abs":
            # 0.5 (1 + b x / (1 + b |x|)) written as 0.5 + 0.5 x / (1/b + |x|): one pass fewer
            theta = p.get("threshold", _lit(spec.threshold))
            inv = p.get("inv_beta", _lit(1.0 / spec.beta) if spec.beta else None)
            x = src
            lines = []
            if theta != "0.0":
                lines.append(f"np.subtract({src}, {theta}, out={dst})")
                x = dst
            if inv is None:  # b = 0: a constant 0.5
                return [f"{dst}.fill(0.5)"]
            lines.append(f"np.abs({x}, out={tmp}); np.add({tmp}, {inv}, out={tmp}); np.divide({x}, {tmp}, out={dst}); np.multiply({dst}, 0.5, out={dst}); np.add({dst}, 0.5, out={dst})")
            return lines
        if kind == "exp":  # 1/(1+exp(-x)) = (1 + tanh(x/2)) / 2, which cannot overflow
            half = p.get("half_beta", _lit(spec.beta / 2))
            theta = p.get("threshold", _lit(spec.threshold))
            first = f"np.multiply({src}, {half}, out={dst})" if theta == "0.0" else f"np.subtract({src}, {theta}, out={dst}); np.multiply({dst}, {half}, out={dst})"
            return [first, f"np.tanh({dst}, out={dst}); np.add({dst}, 1.0, out={dst}); np.multiply({dst}, 0.5, out={dst})"]
        if kind == "heaviside":
            return [f"np.greater({src}, {p.get('threshold', _lit(spec.threshold))}, out={dst})"]
        if kind in ("relu", "semilinear"):
            theta, beta = p.get("threshold", _lit(spec.threshold)), p.get("beta", _lit(spec.beta))
            lines = [f"np.maximum({src}, {theta}, out={dst}); np.subtract({dst}, {theta}, out={dst})" if theta != "0.0" else f"np.maximum({src}, 0.0, out={dst})"]
            if beta != "1.0":
                lines.append(f"np.multiply({dst}, {beta}, out={dst})")
            return lines
        assert kind == "linear"
        lines = [f"np.multiply({src}, {p.get('factor', _lit(spec.factor))}, out={dst})"]
        if p.get("offset", _lit(spec.offset)) != "0.0":
            lines.append(f"np.add({dst}, {p.get('offset', _lit(spec.offset))}, out={dst})")
        return lines

    def _group_params(self, group: FieldGroup, start: int, stop: int, name: str, values: list[float]) -> str:
        if len(set(values)) == 1:
            return _lit(values[0])
        nd = len(group.shape)
        arr = np.asarray(values, dtype=float).reshape((1, len(values)) + (1,) * nd)
        return self.const(f"P_{group.name}_{start}_{name}", arr)

    def _flat_params(self, name: str, group: FieldGroup) -> str:
        """A per-field parameter array reshaped to (1, k), for (B, k) sums; scalars pass through."""
        if name.startswith("P_"):
            flat = f"{name}_k"
            self.constants[flat] = self.constants[name].reshape(1, group.k)
            return flat
        return name

    def _emit_phase1(self) -> None:
        out = self.phase1
        for group in self.layout.groups:
            for kind, start, stop in group.ranges:
                members = group.members[start:stop]
                sl = f"[:, {start}:{stop}]" if (start, stop) != (0, group.k) else ""
                src, dst, tmp = f"U_{group.name}{sl}", f"F_{group.name}{sl}", f"T_{group.name}{sl}"
                specs = [m.spec.sigmoid for m in members]
                params = {}
                for attr in ("beta", "threshold", "factor", "offset"):
                    if hasattr(specs[0], attr):
                        params[attr] = self._group_params(group, start, stop, attr, [getattr(s, attr) for s in specs])
                if kind == "abs":
                    if specs[0].beta:  # ranges never mix zero and non-zero slopes (layout._range_key)
                        params["inv_beta"] = self._group_params(group, start, stop, "inv_beta", [1.0 / sp.beta for sp in specs])
                if kind == "exp":
                    params["half_beta"] = self._group_params(group, start, stop, "half_beta", [s.beta / 2 for s in specs])
                names = ", ".join(f"`{m.id}`" for m in members)
                sigmoid = self._sigmoid(specs[0], src, dst, tmp, params)
                self.outputs.append(f"# {kind} sigmoid of {names}")
                self.outputs.extend(sigmoid)
                self.phase4.append(f"# fields {names}: u += dt/tau (-u + S), S = h + every input; then f(u)")
                self.phase4.append(self._euler(group, start, stop))
                self.phase4.extend(sigmoid)
                if kind in ("heaviside", "relu", "semilinear") and group.shape:
                    for m in members:
                        flag = f"nz_{self.ident(m)}"
                        out.append(f"{flag} = f_{self.ident(m)}.any()  # `{m.id}` has output above threshold")
                        self.flags[(m.id, "sigmoid")] = flag
        for node in self.net.nodes.values():
            ident = self.ident(node)
            if node.kind == "memory_trace" and node.shape and self.consumers[node.id]:
                flag = f"nz_{ident}"
                out.append(f"{flag} = v_{ident}.any()  # memory trace `{node.id}` is not empty")
                self.flags[(node.id, "activation")] = flag
            elif node.kind == "input_port" and node.shape and not node.inputs["input"]:
                flag = f"nz_{ident}"
                out.append(f"{flag} = o_{ident}.any()  # port `{node.id}` is not zero")
                self.flags[(node.id, "output")] = flag
            elif node.kind == "gauss_input" and node.spec.amplitude == 0.0:
                self.flags[(node.id, "output")] = "False"

    # ------------------------------------------------------------------------------------------
    # phase 2: couplings and processing
    def _guard(self, flag: Optional[str], body: list[str], otherwise: list[str], target: list[str]) -> None:
        if flag is None:
            target.extend(body)
        elif flag == "False":
            target.extend(otherwise)
        else:
            target.append(f"if {flag}:")
            target.extend("    " + line for line in body)
            if otherwise:
                target.append("else:")
                target.extend("    " + line for line in otherwise)

    def _destination(self, node: Node) -> tuple[str, str]:
        if node.id in self.fused:
            return self.fused[node.id]
        name = self.reads.get((node.id, "output"))
        assert name is not None, node.id
        if name not in self.layout.buffers and name not in self.layout.views:
            self.buffer(name, node.shape, "output", f"output of {node.label}")
        return name, "write"

    def _write(self, value_expr: str, dst: str, mode: str, shape: tuple[int, ...], writes_out: bool) -> list[str]:
        """Store a computed value: ``value_expr`` uses ``{out}`` when it can write in place."""
        if writes_out:
            if mode == "write":
                return [value_expr.format(out=dst)]
            t = self.tmp(shape)
            return [value_expr.format(out=t) + f"; np.add({dst}, {t}, out={dst})"]
        if mode == "write":
            return [f"np.copyto({dst}, {value_expr})"]
        return [f"np.add({dst}, {value_expr}, out={dst})"]

    def _zero(self, dst: str, mode: str) -> list[str]:
        return [f"{dst}.fill(0.0)"] if mode == "write" else []

    def _contribute(self, producer: Node, output: str, consumer: Node, slot: str) -> None:
        """Add a producer's own buffer into a consumer slot (when not fused and not aliased)."""
        if producer.id in self.fused:
            return
        buf = self.slot_buffer.get((consumer.id, slot))
        if buf in (None, "alias"):
            return
        mode = self.slot_mode[(consumer.id, slot)]
        src = self.out(producer.id, output)
        nd_src = len(producer.output_shape(output))
        nd_dst = len(self._slot_shape(consumer, slot))
        expr = src + (_bcast(nd_dst) if nd_src == 0 and nd_dst else "")
        flag = self.flags.get((producer.id, output))
        body = [f"np.copyto({buf}, {expr})" if mode == "write" else f"np.add({buf}, {expr}, out={buf})"]
        self.phase2.append(f"# {producer.id} -> {consumer.id}{'' if slot in ('input', 'pre') else f'[{slot}]'}")
        self._guard(flag, body, self._zero(buf, mode if mode == "write" else "add"), self.phase2)

    def _emit_phase2(self) -> None:
        out = self.phase2
        # input sums that several couplings add into start at zero
        for (nid, slot), mode in self.slot_mode.items():
            if mode == "add":
                out.append(f"{self.slot_buffer[(nid, slot)]}.fill(0.0)")
        for group in self.layout.groups:
            self._emit_group_inputs(group)
        # outputs of dynamic elements (from phase 1 / the state) flow into their consumers
        for node in self.net.nodes.values():
            if node.in_flow:
                continue
            for output in node.element.outputs if node.element else ():
                for consumer, slot in self.consumers[node.id]:
                    if any(s.node == node.id and s.output == output for s in consumer.inputs[slot]):
                        self._contribute(node, output, consumer, slot)
        for nid in self.net.order:
            node = self.net.nodes[nid]
            self._emit_flow_node(node)
            outputs = ("to_pre", "to_post") if node.kind == "hebbian" else ("output",)
            for output in outputs:
                for consumer, slot in self.consumers[node.id]:
                    if any(s.node == node.id and s.output == output for s in consumer.inputs[slot]):
                        self._contribute(node, output, consumer, slot)

    def _emit_group_inputs(self, group: FieldGroup) -> None:
        """S = h + self-excitation or global inhibition, plus noise; then lateral interaction and couplings add
        into S: the resting level starts the sum, so the Euler update is u += dt/tau (S - u)."""
        out = self.phase2
        nd = len(group.shape)
        g = group.name
        gis = [m.spec.global_inhibition for m in group.members]
        levels = [m.spec.resting_level for m in group.members]
        if nd == 0:
            h = self._group_params(group, 0, group.k, "h", levels)
            selfs = []
            for m in group.members:
                c = sum(centre_value(kernel_terms(k, (), m.spec.border), m.spec.border) for k in m.spec.lateral)
                selfs.append(c + m.spec.global_inhibition)
            if any(selfs):
                coef = self._group_params(group, 0, group.k, "self", selfs)
                out.append(f"# nodes {', '.join(m.id for m in group.members)}: h + self-excitation (kernel centre) + global inhibition")
                out.append(f"np.multiply(F_{g}, {coef}, out=S_{g}); np.add(S_{g}, {h}, out=S_{g})")
            else:
                out.append(f"# nodes {', '.join(m.id for m in group.members)}: resting level h")
                out.append(f"np.copyto(S_{g}, {h})")
            noisy = [(j, m) for j, m in enumerate(group.members) if m.spec.noise.strength > 0]
            if noisy and len(noisy) == group.k and all(m.spec.noise.kernel is None for m in group.members):
                members = tuple((m.id, m.spec.noise.strength / math.sqrt(self.net.dt_ms)) for _, m in noisy)
                self.noise.append(NoiseRequest(f"noise_{g}", "", (), 0.0, members))
                out.append(f"noise_{g}(S_{g})  # nodes {', '.join(m.id for m in group.members)}: noise q/sqrt(dt) * xi (x dt/tau below)")
                return
            for m in group.members:
                self._emit_noise(m, out)
            return
        if any(gis):
            gsum = self.buffer(f"G_{g}", (group.k,), "scratch", "h + g * sum of each field's output", zeroed=False)
            coef = self._flat_params(self._group_params(group, 0, group.k, "global", gis), group)
            h = self._group_params(group, 0, group.k, "h", levels)
            hk = self._flat_params(h, group) if h.startswith("P_") else h
            cells = int(np.prod(group.shape))
            ones = self.const(f"ones_{g}", np.ones((cells, 1)))
            self.bind_views.append((f"Fr_{g}", f"F_{g}.reshape({self.batch}, {group.k}, {cells})"))
            out.append(f"# h + global inhibition g * sum of f over all cells, for {', '.join(m.id for m in group.members)}")
            out.append(f"np.matmul(Fr_{g}, {ones}, out={gsum}[..., None]); np.multiply({gsum}, {coef}, out={gsum}); np.add({gsum}, {hk}, out={gsum})")
            starts = [f"{gsum}[:, {j}{', None' * nd}]" for j in range(group.k)]
            whole = f"{gsum}{'[..., ' + ', '.join(['None'] * nd) + ']'}"
        else:
            out.append(f"# resting level h of {', '.join(m.id for m in group.members)}")
            starts = [_lit(level) for level in levels]
            whole = None if self.native else self._group_params(group, 0, group.k, "h", levels)
        if self.native:
            # field by field, so that each field's start and noise are one pass of the native kernels
            for m, start in zip(group.members, starts):
                out.append(f"np.copyto(s_{self.ident(m)}, {start})")
                self._emit_noise(m, out)
        else:
            out.append(f"np.copyto(S_{g}, {whole})")
            for m in group.members:
                self._emit_noise(m, out)
        for m in group.members:
            ident = self.ident(m)
            terms = [t for k in m.spec.lateral for t in kernel_terms(k, m.shape, m.spec.border)]
            if terms:
                label = " + ".join(kernel_label(k) for k in m.spec.lateral)
                lines = self._convolve(f"lat_{ident}", f"f_{ident}", f"s_{ident}", True, terms, m.shape, m.spec.border, f"lateral of {m.id}", label)
                out.append(f"# `{m.id}`: lateral interaction {label}")
                self._guard(self.flags.get((m.id, "sigmoid")), lines, [], out)

    def _emit_noise(self, m: Any, out: list[str]) -> None:
        """S += q/sqrt(dt) * xi for one field or node (xi convolved with the noise kernel when it has one)."""
        q = m.spec.noise.strength
        if q <= 0:
            return
        ident = self.ident(m)
        scale = q / math.sqrt(self.net.dt_ms)
        name = f"noise_{ident}"
        self.noise.append(NoiseRequest(name, m.id, m.shape, scale))
        if m.spec.noise.kernel is not None:
            xi = self.buffer(f"xi_{ident}", m.shape, "scratch", f"noise of {m.id}")
            terms = kernel_terms(m.spec.noise.kernel, m.shape, m.spec.border)
            code = self._convolution(f"nk_{ident}", terms, m.shape, m.spec.border, f"noise kernel of {m.id}", kernel_label(m.spec.noise.kernel))
            lines = code.emit(xi, f"s_{ident}", accumulate=True)
            self._take(lines)
            out.append(f"# `{m.id}`: correlated noise, q = {q:g}")
            out.append(f"{xi}.fill(0.0); {name}({xi})")
            out.extend(lines.lines)
        else:
            out.append(f"{name}(s_{ident})  # `{m.id}`: noise q = {q:g}, q/sqrt(dt) * xi (x dt/tau below)")

    def _share_key(self, src: str, term: Any, shape: tuple[int, ...], border: str) -> Optional[tuple]:
        """Terms with equal taps on the same field output or trace are computed once (shared); only the
        outputs of phase 1 and trace states qualify, as they do not change during phase 2."""
        if not term.separable or term.amplitude == 0.0 or not (src.startswith("f_") or src.startswith("v_")) or "[" in src:
            return None
        return (src, shape, border, tuple(term.lows), tuple(t.tobytes() for t in term.taps))

    def _count_shared_terms(self) -> None:
        counts: dict[tuple, int] = {}
        for group in self.layout.groups:
            if not group.shape:
                continue
            for m in group.members:
                for k in m.spec.lateral:
                    for t in kernel_terms(k, m.shape, m.spec.border):
                        key = self._share_key(f"f_{self.ident(m)}", t, m.shape, m.spec.border)
                        counts[key] = counts.get(key, 0) + 1
        for node in self.net.nodes.values():
            spec = node.spec
            op = spec.op if isinstance(spec, Step) else node.kind
            if op not in ("kernel", "convolution") or not node.shape or node.starts_silent or len(node.inputs.get("input", [])) != 1:
                continue
            sig = node.inputs["input"][0]
            if self.shape_of(sig) != node.shape:
                continue
            src = self.out(sig.node, sig.output)
            for k in (spec.kernels if isinstance(spec, Step) else spec.kernel):
                for t in kernel_terms(k, node.shape, spec.border):
                    key = self._share_key(src, t, node.shape, spec.border)
                    counts[key] = counts.get(key, 0) + 1
        for node in self.net.nodes.values():
            key = self._projection_key(node)
            if key is not None:
                counts[key] = counts.get(key, 0) + 1
        self.shared_terms = {key for key, n in counts.items() if key is not None and n > 1}
        self.shared_done: dict[tuple, tuple[str, float]] = {}

    def _projection_key(self, node: Node) -> Optional[tuple]:
        """Reductions (max, sum, ...) of the same field output or trace over the same axes, computed once."""
        spec = node.spec
        op = spec.op if isinstance(spec, Step) else node.kind
        if op != "projection" or node.starts_silent or len(node.inputs.get("input", [])) != 1:
            return None
        proj = spec.projection if isinstance(spec, Step) else spec
        kept = [m for m in proj.mapping if m != "drop"]
        if kept != sorted(kept) or len(kept) != len(node.shape) or len(kept) == len(proj.mapping):
            return None
        sig = node.inputs["input"][0]
        src = self.out(sig.node, sig.output)
        if not (src.startswith("f_") or src.startswith("v_")):
            return None
        return ("projection", src, tuple(proj.mapping), proj.compression)

    def _convolve(self, name: str, src: str, dst: str, accumulate: bool, terms: list, shape: tuple[int, ...], border: str, where: str, label: str, shareable: bool = True) -> list[str]:
        """Statements for dst (+)= kernel * src. A term also used elsewhere on the same source is computed
        into a shared buffer on first use and scaled from there by every later use."""
        lines: list[str] = []
        plain = []
        acc = accumulate
        for term in terms:
            key = self._share_key(src, term, shape, border) if shareable else None
            known = self.shared_done.get(key) if key is not None else None
            if key is None or key not in self.shared_terms or (known is not None and not 1e-6 <= abs(term.amplitude / known[1]) <= 1e6):
                plain.append(term)  # not shared, or scaling the shared result would cost precision
                continue
            if key not in self.shared_done:
                n = len(self.shared_done)
                buf = self.buffer(f"sh{n}_{name}", shape, "scratch", f"convolution shared by every use of {src}", zeroed=False)
                code = self._convolution(f"{name}_sh{n}", [term], shape, border, where, label)
                emitted = code.emit(src, buf, accumulate=False)
                self._take(emitted)
                lines.extend(emitted.lines)
                self.shared_done[key] = (buf, term.amplitude)
            else:
                self.convolutions.append(ConvChoice(where, label, shape, border, "shared", 0.0))
            buf, amplitude = self.shared_done[key]
            ratio = term.amplitude / amplitude
            if ratio == 1.0:
                lines.append(f"np.add({dst}, {buf}, out={dst})" if acc else f"np.copyto({dst}, {buf})")
            else:
                lines.extend(self._write(f"np.multiply({buf}, {_lit(ratio)}, out={{out}})", dst, "add" if acc else "write", shape, True))
            acc = True
        for i, run in enumerate(self._method_runs(plain, shape, border)):
            code = self._convolution(name if i == 0 else f"{name}_{i}", run, shape, border, where, label)
            emitted = code.emit(src, dst, accumulate=acc)
            self._take(emitted)
            lines.extend(emitted.lines)
            acc = True
        return lines

    def _method_runs(self, terms: list, shape: tuple[int, ...], border: str) -> list[list]:
        """A native plan picks a method per term of a sum of kernels (a DoG's narrow Gauss tap by tap, its wide
        one banded); each term adds into the output in turn either way, so the sum's order is unchanged."""
        if not terms or not self.native or self.force_method or len(terms) == 1:
            return [terms] if terms else []
        runs: list[list] = []
        last = None
        for term in terms:
            method = choose_method([term], shape, border, self.batch, self.dtype, self.native)
            if method != last:  # terms of one method stay together (an FFT transforms their sum once)
                runs.append([])
            runs[-1].append(term)
            last = method
        return runs

    def _convolution(self, name: str, terms: list, shape: tuple[int, ...], border: str, where: str, label: str):
        from dfc.compiler.convolution import available_methods, estimated_cost_us

        options = available_methods(terms, shape, border, self.native or self.force_method == "taps")
        method = self.force_method if self.force_method in options else choose_method(terms, shape, border, self.batch, self.dtype, self.native)
        self.convolutions.append(ConvChoice(where, label, shape, border, method, estimated_cost_us(method, terms, shape, self.batch, self.dtype)))
        return make_convolution(method, name, terms, shape, border, self.batch, self.dtype)

    def _take(self, emitted: Any) -> None:
        for name, value in emitted.constants.items():
            assert name not in self.constants, f"constant `{name}` emitted twice"  # names must be unique per use
            self.constants[name] = value
        for name, (shape, zeroed) in emitted.scratch.items():
            if name not in self.layout.buffers:
                self.layout.buffers[name] = type(next(iter(self.layout.buffers.values())))(tuple(shape), "scratch", "", zeroed)

    def _emit_flow_node(self, node: Node) -> None:
        out = self.phase2
        ident = self.ident(node)
        kind = node.kind
        if kind == "gauss_input":
            self._source_constant(node)
            return
        if kind == "input_port":
            self._emit_port(node)
            return
        if kind == "output_port":
            self._emit_port(node)
            return
        if kind == "boost":
            self._emit_boost(node)
            return
        if kind == "hebbian":
            self._emit_hebbian_outputs(node)
            return
        if node.id in self.folded:  # emitted by the gain step that follows it (_plan_folds)
            return
        if not any(node.inputs.get("input", [])):
            dst, mode = self._destination(node)
            out.append(f"# {node.label}: no inputs")
            out.extend(self._zero(dst, "write"))
            self.flags[(node.id, "output")] = "False"
            return
        spec = node.spec
        op = spec.op if isinstance(spec, Step) else kind
        src, flag = self.input_expr(node)
        dst, mode = self._destination(node)
        body: list[str] = []
        if op == "gain" and node.id in self.folds:
            # kernel then gain on one coupling: one convolution with the gain in its amplitudes
            knode = self.folds[node.id]
            src, flag = self.input_expr(knode)
            factor = spec.gain
            terms = [replace(t, amplitude=t.amplitude * factor) for k in knode.spec.kernels for t in kernel_terms(k, knode.shape, knode.spec.border)]
            label = " + ".join(kernel_label(k) for k in knode.spec.kernels) + f" ×{factor:g}"
            body = self._convolve(f"cv_{ident}", src, dst, mode == "add", terms, knode.shape, knode.spec.border, knode.label, label)
        elif op == "gain":
            factor = spec.gain if isinstance(spec, Step) else spec.factor
            if factor == 1.0:
                body = self._write(src, dst, mode, node.shape, False)
            elif factor == -1.0:
                body = [f"np.negative({src}, out={dst})" if mode == "write" else f"np.subtract({dst}, {src}, out={dst})"]
            else:
                body = self._write(f"np.multiply({src}, {_lit(factor)}, out={{out}})", dst, mode, node.shape, True)
        elif op in ("kernel", "convolution"):
            kernels = spec.kernels if isinstance(spec, Step) else spec.kernel
            border = spec.border
            terms = [t for k in kernels for t in kernel_terms(k, node.shape, border)]
            label = " + ".join(kernel_label(k) for k in kernels)
            if not node.shape:
                c = sum(centre_value(kernel_terms(k, (), border), border) for k in kernels)
                body = self._write(f"np.multiply({src}, {_lit(c)}, out={{out}})", dst, mode, node.shape, True)
            else:
                shareable = not node.starts_silent
                body = self._convolve(f"cv_{ident}", src, dst, mode == "add", terms, node.shape, border, node.label, label, shareable)
        elif op == "projection":
            proj = spec.projection if isinstance(spec, Step) else spec
            key = self._projection_key(node)
            if key is not None and key in self.shared_terms:
                if key not in self.shared_done:
                    buf = self.buffer(f"sh{len(self.shared_done)}_{ident}", node.shape, "scratch", f"projection shared by every use of {src}", zeroed=False)
                    self.shared_done[key] = (buf, 1.0)
                    body = self._projection(node, src, buf, "write", proj.mapping, proj.compression)
                else:
                    buf, body = self.shared_done[key][0], []
                body = body + self._write(buf, dst, mode, node.shape, False)
            else:
                body = self._projection(node, src, dst, mode, proj.mapping, proj.compression)
        elif op == "sum" and node.id not in self.fused and "[" not in src and not node.starts_silent and not (len(node.inputs["input"]) == 1 and self._field_output(node.inputs["input"][0])):
            self.aliases[dst] = src  # a sum element is its input sum
            self.flags[(node.id, "output")] = flag
            return
        elif op == "sum":
            body = self._write(src, dst, mode, node.shape, False)
        elif op == "product":
            sigs = node.inputs["input"]
            factors = [self.out(s.node, s.output) + (_bcast(len(node.shape)) if not self.shape_of(s) and node.shape else "") for s in sigs]
            t = dst if mode == "write" else self.tmp(node.shape)
            body = [f"np.copyto({t}, {factors[0]})"] + [f"np.multiply({t}, {f}, out={t})" for f in factors[1:]]
            if mode == "add":
                body.append(f"np.add({dst}, {t}, out={dst})")
            flags = [self.flags.get((s.node, s.output)) for s in sigs]
            flag = None if all(f is None for f in flags) else " and ".join(f"({f})" for f in flags if f is not None)
        elif op == "resize":
            body = self._resize(node, src, dst, mode)
        else:  # pragma: no cover - every kind is handled above
            raise AssertionError(op)
        if node.starts_silent:
            out.append(f"# {node.label} (silent on the first step)")
            out.append("if first:")
            out.extend("    " + line for line in self._zero(dst, "write"))
            out.append("else:")
            guarded: list[str] = []
            self._guard(flag, body, self._zero(dst, mode), guarded)
            out.extend("    " + line for line in guarded)
            self.flags[(node.id, "output")] = None
            return
        out.append(f"# {node.label}")
        self._guard(flag, body, self._zero(dst, mode), out)
        self.flags[(node.id, "output")] = flag

    def _projection(self, node: Node, src: str, dst: str, mode: str, mapping: list, compression: str) -> list[str]:
        sig = node.inputs["input"][0]
        in_shape = self.shape_of(sig) if len(node.inputs["input"]) == 1 else node.shape
        axes = tuple(i + 1 for i, m in enumerate(mapping) if m == "drop")
        kept = [(i, m) for i, m in enumerate(mapping) if m != "drop"]
        out_nd = len(node.shape)
        reduced_shape = tuple(in_shape[i] for i, _ in kept)
        in_order = [m for _, m in kept]
        identity = in_order == sorted(in_order) and len(kept) == out_nd
        fn = _COMPRESS[compression]
        if identity:
            if axes:
                return self._write(f"{fn}({src}, axis={axes}, out={{out}})", dst, mode, node.shape, True)
            return self._write(src, dst, mode, node.shape, False)
        if axes:
            red = self.tmp(reduced_shape, "proj")
            lines = [f"{fn}({src}, axis={axes}, out={red})"]
        else:
            red, lines = src, []
        order = sorted(range(len(kept)), key=lambda j: kept[j][1])
        perm = (0,) + tuple(1 + j for j in order)
        targets = {m for _, m in kept}
        index = "[:, " + ", ".join(":" if d in targets else "None" for d in range(out_nd)) + "]" if out_nd else ""
        view = f"{red}.transpose({perm}){index}" if perm != tuple(range(len(perm))) else f"{red}{index}"
        if axes or red in self.layout.buffers or red in self.layout.views:
            vname = f"pv_{self.ident(node)}"
            self.bind_views.append((vname, view))
            view = vname
        lines.extend(self._write(view, dst, mode, node.shape, False))
        return lines

    def _resize(self, node: Node, src: str, dst: str, mode: str) -> list[str]:
        sig = node.inputs["input"][0]
        in_shape = self.shape_of(sig)
        mats = [self.const(f"rz_{self.ident(node)}_{a}", _resize_matrix(in_shape[a], node.shape[a], node.spec.method)) for a in range(len(node.shape))]
        if len(node.shape) == 1:
            return self._write(f"np.matmul({src}[:, None, :], {mats[0]}.T, out={{out}}[:, None, :])", dst, mode, node.shape, True)
        mid = self.tmp((node.shape[0], in_shape[1]), "rz")
        return [f"np.matmul({mats[0]}, {src}, out={mid})"] + self._write(f"np.matmul({mid}, {mats[1]}.T, out={{out}})", dst, mode, node.shape, True)

    def _source_constant(self, node: Node) -> None:
        name = self.reads[(node.id, "output")]
        self.buffer(name, node.shape, "constant", f"gauss input {node.id}")
        self.initial[name] = gauss_input_value(node.spec)

    def _emit_port(self, node: Node) -> None:
        name = self.reads[(node.id, "output")]
        sigs = node.inputs["input"]
        if node.kind == "input_port" and node.element is not None and not node.element.module:
            self.buffer(name, node.shape, "port", f"input port {node.id}: {node.spec.description}")
            self.initial[name] = float(node.spec.default)
            return
        if not sigs:
            self.buffer(name, node.shape, "output", f"port {node.id}")
            self.initial[name] = float(getattr(node.spec, "default", 0.0))
            self.flags[(node.id, "output")] = None if getattr(node.spec, "default", 0.0) else "False"
            return
        buf = self.slot_buffer.get((node.id, "input"))
        if buf == "alias" and self._field_output(sigs[0]):
            # f(u) is recomputed after the update: a port holds the value of the step (copied here)
            self.buffer(name, node.shape, "output", f"port {node.id}")
            self.phase2.append(f"# port {node.id}")
            self.phase2.append(f"np.copyto({name}, {self.out(sigs[0].node, sigs[0].output)})")
            self.flags[(node.id, "output")] = self.flags.get((sigs[0].node, sigs[0].output))
        elif buf == "alias":
            self.aliases[name] = self.out(sigs[0].node, sigs[0].output)
            self.flags[(node.id, "output")] = self.flags.get((sigs[0].node, sigs[0].output))
        else:
            self.aliases[name] = buf
            self.flags[(node.id, "output")] = None

    def _emit_boost(self, node: Node) -> None:
        name = self.reads[(node.id, "output")]
        self.buffer(name, node.shape, "output", f"boost {node.id}")
        spec = node.spec
        switch = self.slot_value(node, "switch")
        if switch is None:
            self.initial[name] = spec.amplitude if spec.active else 0.0
            self.flags[(node.id, "output")] = None if (spec.active and spec.amplitude) else "False"
            return
        on = self.buffer(f"on_{self.ident(node)}", (), "scratch")
        nd = len(node.shape)
        self.phase2.append(f"# boost `{node.id}`: {spec.amplitude:g} while its switch is above {spec.switch_threshold:g}")
        self.phase2.append(f"np.greater({switch}, {_lit(spec.switch_threshold)}, out={on}); np.multiply({on}{_bcast(nd)}, {_lit(spec.amplitude)}, out={name})")

    def _emit_hebbian_outputs(self, node: Node) -> None:
        ident = self.ident(node)
        pre, post, n, p = hebbian_sizes(node)
        W = self.buffer(f"W_{ident}", pre + post, "state", f"Hebbian weights {node.id}")
        to_pre = self.buffer(f"o_{ident}_to_pre", pre, "output")
        to_post = self.buffer(f"o_{ident}_to_post", post, "output")
        B = self.batch
        self.bind_views += [
            (f"Wf_{ident}", f"{W}.reshape({B}, {n}, {p})"),
            (f"tp_{ident}", f"{to_pre}.reshape({B}, {n}, 1)"),
            (f"tq_{ident}", f"{to_post}.reshape({B}, 1, {p})"),
        ]
        post_in, pre_in = self.slot_value(node, "post"), self.slot_value(node, "pre")
        out = self.phase2
        out.append(f"# Hebbian `{node.id}`: to_pre = W . post, to_post = pre . W")
        # a side that is exactly zero (a Heaviside field below threshold) gives a zero product: skipped
        if post_in:
            self.bind_views.append((f"hp_{ident}", f"{post_in}.reshape({B}, {p}, 1)"))
            if n > ROW_PRODUCTS_UP_TO:
                self._guard(f"{post_in}.any()", [f"np.matmul(Wf_{ident}, hp_{ident}, out=tp_{ident})"], [f"{to_pre}.fill(0.0)"], out)
            else:  # rows of W that were never changed are zero: only the rows below the bound are multiplied
                bound = self.buffer(f"hr_{ident}", (), "scratch", f"rows of {node.id}'s W that may be nonzero")
                self.row_bounds[node.id] = (bound, W, n)
                out.append(f"hz_{ident} = {post_in}.any()")  # a flag statement: the native kernels compute it
                self._guard(f"hz_{ident}", [f"_matmul_rows(Wf_{ident}, hp_{ident}, tp_{ident}, int({bound}[0]))"], [f"{to_pre}.fill(0.0)"], out)
        if pre_in:
            self.bind_views.append((f"hq_{ident}", f"{pre_in}.reshape({B}, 1, {n})"))
            self._guard(f"{pre_in}.any()", [f"np.matmul(hq_{ident}, Wf_{ident}, out=tq_{ident})"], [f"{to_post}.fill(0.0)"], out)

    # ------------------------------------------------------------------------------------------
    def _source(self) -> str:
        arch = self.net.architecture
        names = sorted(set(self.layout.buffers) | set(self.layout.views) | set(self.constants) | {r.name for r in self.noise} | set(self.aliases))
        header = [
            f'"""Step function of `{arch.name}`, generated by dfc from {arch.file}.',
            "",
            f"dt = {arch.dt_ms:g} ms, dtype = {self.dtype.name}, batch = {self.batch}. Do not edit: regenerate with `dfc compile`.",
            "Every array has a leading batch axis. `bind(ns)` takes the buffers from `dfc.compile(...)` and",
            "returns `step(first)` and `outputs()`; `first` is True on the first step after a reset.",
            '"""',
            "",
            "import numpy as np",
            "import scipy.fft",
            "",
        ]
        if self.row_bounds:
            header += ["", *HEBBIAN_HELPERS.splitlines()]
        header += ["", "def bind(ns):"]
        body = [f"    {name} = ns[{name!r}]" for name in names]
        body += [f"    {name} = {expr}" for name, expr in self.bind_views]
        body.append("")
        body.append("    def outputs():")
        body.append("        # the fields' outputs f(u) of the current state")
        body.extend(f"        {line}" for line in self.outputs or ["pass"])
        body.append("")
        body.append("    def step(first):")
        body.append("        if first:  # a state written before the first step (reset, load, a test) is current")
        body.append("            outputs()")
        sections = [
            ("1. which outputs are zero (f(u) is of the state before this step: computed after the last one)", self.phase1),
            ("2. couplings and processing steps, in topological order", self.phase2),
            ("3. Euler update of every dynamic element", self.phase3),
        ]
        for title, lines in sections:
            body.append(f"        # ---- {title}")
            body.extend(f"        {line}" if line else "" for line in lines)
        body.append("        # ---- 4. Euler update of every field and its new output f(u) (so that after a step u and f(u) agree)")
        body.extend(f"        {line}" for line in self.phase4)
        body.append("")
        body.append("    return step, outputs")
        return "\n".join(header + body) + "\n"


ROW_PRODUCTS_UP_TO = 64
"""A Hebbian readout with at most this many rows (pre cells) multiplies row by row below its bound; a larger one
(a 2-D pre side) is one product over all of W, as a per-row loop would cost a call per cell."""

HEBBIAN_HELPERS = '''
def _matmul_rows(W, x, out, rows):
    """out[:, k] = W[:, k] . x for k < rows, one product per row (a row's result does not depend on the
    others, so an instance gives the same bits alone or in a batch); rows from `rows` on are zero in W."""
    for k in range(rows):
        np.matmul(W[:, k : k + 1], x, out=out[:, k : k + 1])
    out[:, rows:].fill(0.0)


def _raise_row_bound(bound, changed, mask, any_row):
    """Raise `bound` (rows of W that may be nonzero) over the rows an update changes (`changed` != 0)."""
    np.not_equal(changed, 0.0, out=mask)
    np.logical_or.reduce(mask, axis=0, out=any_row[0])
    np.maximum(bound, any_row.shape[-1] - int(np.argmax(any_row[0, ::-1])), out=bound)
'''


def gauss_input_value(spec: Any) -> np.ndarray:
    """out = A prod_d exp(-(x_d - c_d)^2 / (2 sigma_d^2)), cyclic distances wrap (Cedar GaussInput)."""
    shape = tuple(spec.shape)
    nd = len(shape)
    centers = spec.center * nd if len(spec.center) == 1 else spec.center
    sigmas = spec.sigma * nd if len(spec.sigma) == 1 else spec.sigma
    cyclic = spec.cyclic * nd if len(spec.cyclic) == 1 else spec.cyclic
    value = np.array(spec.amplitude, dtype=float)
    for a in range(nd):
        x = np.arange(shape[a], dtype=float)
        dist = x - centers[a]
        if cyclic[a]:
            dist = np.abs(dist)
            dist = np.minimum(dist, shape[a] - dist)
        g = np.exp(-(dist**2) / (2.0 * sigmas[a] ** 2))
        if spec.normalize:
            g = g / g.sum()
        value = np.multiply.outer(value, g)
    return value


def _resize_matrix(n_in: int, n_out: int, method: str) -> np.ndarray:
    """Rows map output cells to input cells, cell centres aligned: x = (i + 0.5) n_in / n_out - 0.5."""
    m = np.zeros((n_out, n_in))
    for i in range(n_out):
        x = (i + 0.5) * n_in / n_out - 0.5
        if method == "nearest":
            m[i, min(max(int(math.floor(x + 0.5)), 0), n_in - 1)] = 1.0
            continue
        x = min(max(x, 0.0), n_in - 1.0)
        lo = int(math.floor(x))
        hi = min(lo + 1, n_in - 1)
        w = x - lo
        m[i, lo] += 1.0 - w
        m[i, hi] += w
    return m


def generate(network: Network, batch: int = 1, dtype: Any = np.float64, convolution: Optional[str] = None, native: bool = False) -> Generated:
    return Codegen(network, batch, np.dtype(dtype), convolution, native).generate()


__all__ = ["Generated", "NoiseRequest", "ConvChoice", "generate", "gauss_input_value", "Strided"]
