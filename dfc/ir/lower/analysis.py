"""Analyses of the network the lowering reads before it emits anything (decisions recorded on ``Lowering``).

* ``plan_slots``: each element's input slots get a buffer summing their couplings, or none: a single producer
  of the slot's shape is read directly (the slot *aliases* it), a processing step with one input reads its
  producer (broadcast at use).
Slot fusion, gain folding and shared convolution terms and reductions are passes over the plan (dfc/ir/passes/).
"""

from __future__ import annotations


from dfc.graph.network import Signal
from dfc.ir.lower.context import ALIAS, Lowering
from dfc.ir.ops import Role
from dfc.lang.kinds import KINDS


def _is_state(ctx: Lowering, sig: Signal) -> bool:
    """True for outputs that *are* state buffers, updated in place in phase 3: an input must copy them
    in phase 2, or an element updated later in phase 3 would read the new value (not synchronous)."""
    kind = ctx.net.nodes[sig.node].kind
    return kind in KINDS and sig.output in KINDS[kind].state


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
            if single and ctx.shape_of(sigs[0]) == shape and not _is_state(ctx, sigs[0]):
                ctx.slot_buffer[key] = ALIAS
                continue
            name = ctx.buffer(f"i_{ident}_{slot}", shape, Role.INPUT, f"input `{slot}` of {node.id}").text
            ctx.slot_buffer[key] = name
            ctx.slot_mode[key] = "write" if single else "add"
