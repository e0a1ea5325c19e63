"""Phase 2 of the step: every coupling and processing step in topological order, accumulating into input sums.

``lower_flow`` starts the sums (fields: h, noise, lateral interaction; other slots at zero), lets the outputs of
the dynamic elements (from the state before the update) flow into their consumers, then lowers every node of the
flow (its kind's function, registry.FLOW / registry.PROCESSING) and adds its output into its consumers' slots.
Work on inputs that are exactly zero is skipped by a guard on their zero flags, which never changes the result.
"""

from __future__ import annotations

from dfc.graph.network import Node
from dfc.ir.lower.context import ALIAS, Lowering
from dfc.ir.lower.fields import lower_group_inputs
from dfc.ir.lower.processing import lower_gain  # noqa: F401 - importing a module registers its kinds' functions
from dfc.ir.lower.registry import FLOW, PROCESSING
from dfc.ir.lower.sources import lower_port  # noqa: F401 - importing a module registers its kinds' functions
from dfc.ir.ops import FALSE, Add, Comment, Copy, First, Guard, bcast
from dfc.lang.model import Step


def contribute(ctx: Lowering, producer: Node, output: str, consumer: Node, slot: str) -> None:
    """Add a producer's own buffer into a consumer slot (when not aliased; the pass ``fuse_slots`` may make the
    producer add into the slot itself)."""
    buf = ctx.slot_buffer.get((consumer.id, slot))
    if buf is None or buf is ALIAS:
        return
    buf = ctx.slot_value(consumer, slot)
    mode = ctx.slot_mode[(consumer.id, slot)]
    src = ctx.out(producer.id, output)
    nd_src = len(producer.output_shape(output))
    nd_dst = len(ctx.slot_shape(consumer, slot))
    expr = src.suffix(bcast(nd_dst) if nd_src == 0 and nd_dst else "")
    flag = ctx.flags.get((producer.id, output))
    body = [Copy(buf, expr) if mode == "write" else Add(buf, expr)]
    ctx.phase2.append(Comment(f"{producer.id} -> {consumer.id}{'' if slot in ('input', 'pre') else f'[{slot}]'}"))
    ctx.guard(flag, body, ctx.zero(buf, mode if mode == "write" else "add"), ctx.phase2)


def lower_flow(ctx: Lowering) -> None:
    out = ctx.phase2
    # input sums that several couplings add into start at zero
    for (nid, slot), mode in ctx.slot_mode.items():
        if mode == "add":
            out.extend(ctx.zero(ctx.slot_value(ctx.net.nodes[nid], slot), "write"))
    for group in ctx.layout.groups:
        lower_group_inputs(ctx, group)
    # outputs of dynamic elements (from phase 1 / the state) flow into their consumers
    for node in ctx.net.nodes.values():
        if node.in_flow:
            continue
        for output in node.element.outputs if node.element else ():
            for consumer, slot in ctx.consumers[node.id]:
                if any(s.node == node.id and s.output == output for s in consumer.inputs[slot]):
                    contribute(ctx, node, output, consumer, slot)
    for nid in ctx.net.order:
        node = ctx.net.nodes[nid]
        lower_flow_node(ctx, node)
        outputs = ("to_pre", "to_post") if node.kind == "hebbian" else ("output",)
        for output in outputs:
            for consumer, slot in ctx.consumers[node.id]:
                if any(s.node == node.id and s.output == output for s in consumer.inputs[slot]):
                    contribute(ctx, node, output, consumer, slot)


def lower_flow_node(ctx: Lowering, node: Node) -> None:
    if node.kind in FLOW:
        FLOW[node.kind](ctx, node)
        return
    out = ctx.phase2
    if not any(node.inputs.get("input", [])):
        dst, mode = ctx.destination(node)
        out.append(Comment(f"{node.label}: no inputs"))
        out.extend(ctx.zero(dst, "write"))
        ctx.flags[(node.id, "output")] = FALSE
        return
    spec = node.spec
    op = spec.op if isinstance(spec, Step) else node.kind
    src, flag = ctx.input_expr(node)
    dst, mode = ctx.destination(node)
    result = PROCESSING[op](ctx, node, src, flag, dst, mode)
    if result is None:  # the node is its input (an alias): nothing to compute
        return
    body, flag = result
    if node.starts_silent:
        out.append(Comment(f"{node.label} (silent on the first step)"))
        guarded: list = []
        ctx.guard(flag, body, ctx.zero(dst, mode), guarded)
        out.append(Guard(First(), ctx.zero(dst, "write"), guarded))
        ctx.flags[(node.id, "output")] = None
        return
    out.append(Comment(node.label))
    ctx.guard(flag, body, ctx.zero(dst, mode), out)
    ctx.flags[(node.id, "output")] = flag
