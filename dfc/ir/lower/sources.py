"""Lowering the flow part of the source kinds and the Hebbian readout (registry.FLOW):

* gauss input: a constant buffer, A prod_d exp(-(x_d - c_d)^2 / (2 sigma_d^2)) (``gauss_input_value``);
* box input: a constant buffer, amplitude on the box, reference elsewhere (dfc.semantics.cedar.sources.box_input);
* input and output ports: a buffer written from outside, or the view of what flows in;
* boost: A while its switch is above threshold;
* Hebbian readout: to_pre = W . post, to_post = pre . W (its update is in dynamics.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dfc.graph.network import Node
from dfc.ir.lower.context import ALIAS, Lowering
from dfc.ir.lower.registry import register
from dfc.ir.ops import FALSE, AnyOf, Comment, Copy, Fill, FlagRef, Line, MatMul, Role, RowMatMul, SetFlag, Ufunc, View, bcast
from dfc.semantics.cedar.sources import box_input


def hebbian_sizes(node: Node) -> tuple[tuple[int, ...], tuple[int, ...], int, int]:
    """A Hebbian element's pre and post shapes and their cell counts (W is stored as n x p)."""
    pre, post = tuple(node.spec.pre_shape), tuple(node.spec.post_shape)
    return pre, post, int(np.prod(pre)) if pre else 1, int(np.prod(post)) if post else 1


ROW_PRODUCTS_UP_TO = 64
"""A Hebbian readout with at most this many rows (pre cells) multiplies row by row below its bound; a larger one
(a 2-D pre side) is one product over all of W, as a per-row loop would cost a call per cell."""


@register("gauss_input")
def lower_gauss_input(ctx: Lowering, node: Node) -> None:
    name = ctx.reads[(node.id, "output")]
    ctx.buffer(name, node.shape, Role.CONSTANT, f"gauss input {node.id}")
    ctx.initial[name] = gauss_input_value(node.spec)


@register("box_input")
def lower_box_input(ctx: Lowering, node: Node) -> None:
    name = ctx.reads[(node.id, "output")]
    ctx.buffer(name, node.shape, Role.CONSTANT, f"box input {node.id}")
    ctx.initial[name] = box_input(node.shape, node.spec.amplitude, node.spec.reference, **node.spec.box())


@register("input_port")
@register("output_port")
def lower_port(ctx: Lowering, node: Node) -> None:
    name = ctx.reads[(node.id, "output")]
    sigs = node.inputs["input"]
    if node.kind == "input_port" and node.element is not None and not node.element.module:
        ctx.buffer(name, node.shape, Role.PORT, f"input port {node.id}: {node.spec.description}")
        ctx.initial[name] = float(node.spec.default)
        return
    if not sigs:
        ctx.buffer(name, node.shape, Role.OUTPUT, f"port {node.id}")
        ctx.initial[name] = float(getattr(node.spec, "default", 0.0))
        ctx.flags[(node.id, "output")] = None if getattr(node.spec, "default", 0.0) else FALSE
        return
    buf = ctx.slot_buffer.get((node.id, "input"))
    if buf is ALIAS and ctx.field_output(sigs[0]):
        # f(u) is recomputed after the update: a port holds the value of the step (copied here)
        ctx.buffer(name, node.shape, Role.OUTPUT, f"port {node.id}")
        ctx.phase2.append(Comment(f"port {node.id}"))
        ctx.phase2.append(Copy(View(name), ctx.out(sigs[0].node, sigs[0].output)))
        ctx.flags[(node.id, "output")] = ctx.flags.get((sigs[0].node, sigs[0].output))
    elif buf is ALIAS:
        ctx.aliases[name] = ctx.out(sigs[0].node, sigs[0].output).text
        ctx.flags[(node.id, "output")] = ctx.flags.get((sigs[0].node, sigs[0].output))
    else:
        ctx.aliases[name] = buf
        ctx.flags[(node.id, "output")] = None


@register("boost")
def lower_boost(ctx: Lowering, node: Node) -> None:
    name = ctx.reads[(node.id, "output")]
    ctx.buffer(name, node.shape, Role.OUTPUT, f"boost {node.id}")
    spec = node.spec
    switch = ctx.slot_value(node, "switch")
    if switch is None:
        ctx.initial[name] = spec.amplitude if spec.active else 0.0
        ctx.flags[(node.id, "output")] = None if (spec.active and spec.amplitude) else FALSE
        return
    on = ctx.buffer(f"on_{ctx.ident(node)}", (), Role.SCRATCH)
    nd = len(node.shape)
    ctx.phase2.append(Comment(f"boost `{node.id}`: {spec.amplitude:g} while its switch is above {spec.switch_threshold:g}"))
    ctx.phase2.append(Line([Ufunc("greater", (switch, float(spec.switch_threshold)), on), Ufunc("multiply", (on.suffix(bcast(nd)), float(spec.amplitude)), View(name))]))


@register("hebbian")
def lower_hebbian_outputs(ctx: Lowering, node: Node) -> None:
    ident = ctx.ident(node)
    pre, post, n, p = hebbian_sizes(node)
    W = ctx.buffer(f"W_{ident}", pre + post, Role.STATE, f"Hebbian weights {node.id}")
    to_pre = ctx.buffer(f"o_{ident}_to_pre", pre, Role.OUTPUT)
    to_post = ctx.buffer(f"o_{ident}_to_post", post, Role.OUTPUT)
    B = ctx.batch
    ctx.bind_views += [
        (f"Wf_{ident}", W.suffix(f".reshape({B}, {n}, {p})")),
        (f"tp_{ident}", to_pre.suffix(f".reshape({B}, {n}, 1)")),
        (f"tq_{ident}", to_post.suffix(f".reshape({B}, 1, {p})")),
    ]
    Wf, tp, tq = View(f"Wf_{ident}"), View(f"tp_{ident}"), View(f"tq_{ident}")
    post_in, pre_in = ctx.slot_value(node, "post"), ctx.slot_value(node, "pre")
    out = ctx.phase2
    out.append(Comment(f"Hebbian `{node.id}`: to_pre = W . post, to_post = pre . W"))
    # a side that is exactly zero (a Heaviside field below threshold) gives a zero product: skipped
    if post_in is not None:
        ctx.bind_views.append((f"hp_{ident}", post_in.suffix(f".reshape({B}, {p}, 1)")))
        hp = View(f"hp_{ident}")
        if n > ROW_PRODUCTS_UP_TO:
            ctx.guard(AnyOf(post_in), [MatMul(Wf, hp, tp)], [Fill(to_pre, 0.0)], out)
        else:  # rows of W that were never changed are zero: only the rows below the bound are multiplied
            bound = ctx.buffer(f"hr_{ident}", (), Role.SCRATCH, f"rows of {node.id}'s W that may be nonzero")
            ctx.row_bounds[node.id] = (bound.text, W.text, n)
            out.append(SetFlag(f"hz_{ident}", post_in))
            ctx.guard(FlagRef(f"hz_{ident}"), [RowMatMul(Wf, hp, tp, bound)], [Fill(to_pre, 0.0)], out)
    if pre_in is not None:
        ctx.bind_views.append((f"hq_{ident}", pre_in.suffix(f".reshape({B}, 1, {n})")))
        ctx.guard(AnyOf(pre_in), [MatMul(View(f"hq_{ident}"), Wf, tq)], [Fill(to_post, 0.0)], out)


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
