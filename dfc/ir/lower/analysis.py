"""Analyses of the network the lowering reads before it emits anything (decisions recorded on ``Lowering``).

* ``plan_slots``: each element's input slots get a buffer summing their couplings, or none: a single producer
  of the slot's shape is read directly (the slot *aliases* it), a processing step with one input reads its
  producer (broadcast at use); and a coupling step with one consumer writes straight into that consumer's sum
  (slot fusion: no buffer, no copy).
* ``plan_folds``: a kernel step followed by a gain step is one convolution with the gain in its amplitudes.
* ``count_shared_terms``: a convolution term (or a projection) applied to the same whole field output or trace
  more than once is computed once per step and scaled from there.
"""

from __future__ import annotations

from typing import Optional

from dfc.graph.network import Node, Signal
from dfc.ir.lower.context import ALIAS, Lowering
from dfc.ir.ops import Role
from dfc.lang.kinds import KINDS
from dfc.lang.model import Step
from dfc.semantics.kernels import kernel_terms


def _is_state(ctx: Lowering, sig: Signal) -> bool:
    """True for outputs that *are* state buffers, updated in place in phase 3: an input must copy them
    in phase 2, or an element updated later in phase 3 would read the new value (not synchronous)."""
    kind = ctx.net.nodes[sig.node].kind
    return kind in KINDS and sig.output in KINDS[kind].state


def fusable_node(ctx: Lowering, node: Node) -> bool:
    """A coupling step with one consumer can write straight into that consumer's input sum (not into a
    product, whose factors are multiplied one by one)."""
    if node.element is not None or node.starts_silent or len(ctx.consumers[node.id]) != 1:
        return False
    return ctx.consumers[node.id][0][0].kind != "product"


def _fusable(ctx: Lowering, sig: Signal) -> bool:
    node = ctx.net.nodes[sig.node]
    if not fusable_node(ctx, node):
        return False
    (consumer, slot), = ctx.consumers[node.id]
    return ctx.slot_shape(consumer, slot) == node.shape and consumer.kind == "field"


def plan_slots(ctx: Lowering) -> None:
    for node in ctx.net.nodes.values():
        ident = ctx.ident(node)
        for slot, sigs in node.inputs.items():
            key = (node.id, slot)
            if node.kind == "field":
                ctx.slot_buffer[key] = f"s_{ident}"
                ctx.slot_mode[key] = "group"
                continue
            if not sigs:
                ctx.slot_buffer[key] = None
                continue
            shape = ctx.slot_shape(node, slot)
            if node.kind == "product":  # factors are read one by one, never summed
                ctx.slot_buffer[key] = None
                continue
            single = len(sigs) == 1
            if single and node.in_flow and node.kind not in ("input_port", "output_port", "boost") and slot == "input":
                # a processing step with one input reads its producer directly (broadcast at use)
                ctx.slot_buffer[key] = None
                continue
            if single and ctx.shape_of(sigs[0]) == shape and not _fusable(ctx, sigs[0]) and not _is_state(ctx, sigs[0]):
                ctx.slot_buffer[key] = ALIAS
                continue
            name = ctx.buffer(f"i_{ident}_{slot}", shape, Role.INPUT, f"input `{slot}` of {node.id}").text
            ctx.slot_buffer[key] = name
            ctx.slot_mode[key] = "write" if single else "add"
    for node in ctx.net.nodes.values():
        if fusable_node(ctx, node):
            (consumer, slot), = ctx.consumers[node.id]
            buf = ctx.slot_buffer.get((consumer.id, slot))
            if buf is not None and buf is not ALIAS and ctx.slot_shape(consumer, slot) == node.shape:
                mode = ctx.slot_mode[(consumer.id, slot)]
                ctx.fused[node.id] = (buf, "add" if mode == "group" else mode)


def plan_folds(ctx: Lowering) -> None:
    """A coupling's kernel step followed by its gain step becomes one convolution (amplitudes times the
    gain): one pass less per step, and no buffer for the unscaled result."""
    for node in ctx.net.nodes.values():
        if not (isinstance(node.spec, Step) and node.spec.op == "gain") or node.starts_silent or len(node.inputs["input"]) != 1:
            continue
        sig = node.inputs["input"][0]
        k = ctx.net.nodes[sig.node]
        if (isinstance(k.spec, Step) and k.spec.op == "kernel" and k.shape and k.shape == node.shape and not k.starts_silent
                and len(ctx.consumers[k.id]) == 1 and k.id not in ctx.fused and ctx.slot_buffer.get((node.id, "input")) is None):
            ctx.folds[node.id] = k
            ctx.folded.add(k.id)


def share_key(ctx: Lowering, src, term, shape: tuple[int, ...], border: str) -> Optional[tuple]:
    """Terms with equal taps on the same field output or trace are computed once (shared); only the
    outputs of phase 1 and trace states qualify, as they do not change during phase 2."""
    if not term.separable or term.amplitude == 0.0 or not ctx.stable(src):
        return None
    return (src.text, shape, border, tuple(term.lows), tuple(t.tobytes() for t in term.taps))


def projection_key(ctx: Lowering, node: Node) -> Optional[tuple]:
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
    src = ctx.out(sig.node, sig.output)
    if not ctx.stable(src):
        return None
    return ("projection", src.text, tuple(proj.mapping), proj.compression)


def count_shared_terms(ctx: Lowering) -> None:
    counts: dict[tuple, int] = {}
    for group in ctx.layout.groups:
        if not group.shape:
            continue
        for m in group.members:
            for k in m.spec.lateral:
                for t in kernel_terms(k, m.shape, m.spec.border):
                    key = share_key(ctx, ctx.out(m.id, "sigmoid"), t, m.shape, m.spec.border)
                    counts[key] = counts.get(key, 0) + 1
    for node in ctx.net.nodes.values():
        spec = node.spec
        op = spec.op if isinstance(spec, Step) else node.kind
        if op not in ("kernel", "convolution") or not node.shape or node.starts_silent or len(node.inputs.get("input", [])) != 1:
            continue
        sig = node.inputs["input"][0]
        if ctx.shape_of(sig) != node.shape:
            continue
        src = ctx.out(sig.node, sig.output)
        for k in (spec.kernels if isinstance(spec, Step) else spec.kernel):
            for t in kernel_terms(k, node.shape, spec.border):
                key = share_key(ctx, src, t, node.shape, spec.border)
                counts[key] = counts.get(key, 0) + 1
    for node in ctx.net.nodes.values():
        key = projection_key(ctx, node)
        if key is not None:
            counts[key] = counts.get(key, 0) + 1
    ctx.shared_terms = {key for key, n in counts.items() if key is not None and n > 1}
    ctx.shared_done = {}
