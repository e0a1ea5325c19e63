"""Lowering the kinds of Cedar's step library that have their own semantics (registry.PROCESSING, registry.FLOW),
each with existing IR operations:

* matrix_slice: a view of the input, [start_d:end_d) along each dimension (dfc.semantics.cedar.slicing.slice_range);
* threshold: [x > lower] * [x <= upper] with NumPy's comparisons (0/1 in the float buffer);
* normalization: x / ||x||, the norm a reduction over all cells or over one axis, a zero norm counted as 1;
* remove_mean: x - mean(x) over all cells;
* scalar_division: x / d, a near-zero divisor replaced first (a masked copy);
* scalars_to_vector: each connected slot's 0-D value copied into its cell (0 elsewhere);
* norm: sqrt(sum x^2) over every cell (a multiply, a sum reduction, a sqrt); sine: factor sin(x);
* switch: g a + (1 - g) b with the 0-D factor g (or its sign), each term multiplied and added;
* rate_to_space_code: the bin of each cell by comparisons and a floor, one-hot along a new last axis (an equality
  with the bins' indices), times the valid mask and the values;
* const_vector, spatial_template: a constant buffer holding the values (dfc.semantics.cedar.sources, .templates);
* space_to_rate_code (phase 3): Cedar's closed-form sub-steps of tau dx/dt = -s x + o, on (B,) scalars, written so
  that no operation divides by zero (the simulator raises on it): a zero s or 1 - v is replaced by 1 where the
  result is then overwritten (dfc.semantics.cedar.rate_code.space_to_rate_step).

A processing function returns ``(items, flag)`` like those of processing.py: the items writing (or adding into,
``mode``) ``dst`` and the result's zero flag (kept where a zero input gives a zero output).
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from dfc.graph.network import Node
from dfc.ir.lower.context import Lowering
from dfc.ir.lower.registry import register
from dfc.ir.ops import FALSE, Add, Comment, Cond, Copy, Fill, Line, Operand, Reduce, Role, Ufunc, View, bcast
from dfc.semantics.cedar.elementwise import FLT_EPSILON
from dfc.semantics.cedar.rate_code import ramp
from dfc.semantics.cedar.slicing import slice_range
from dfc.semantics.cedar.templates import template_of


@register("matrix_slice", "processing")
def lower_matrix_slice(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = x[start_0:end_0, ...]: a view (a slice of zeros is zero: the flag stays); ``squeeze``: a one-cell
    range is an integer index."""
    spec = node.spec
    shape = ctx.shape_of(node.inputs["input"][0])  # a slice has one input (dfc.graph.network)
    ranges = [slice_range(n, lo, up, spec.anchor.capitalize()) for n, lo, up in zip(shape, spec.lower, spec.upper)]
    def cut(start: int, end: int, n: int) -> str:
        if spec.squeeze and end - start == 1:
            return str(start)  # an integer index drops the dimension
        return ":" if (start, end) == (0, n) else f"{start}:{end}"

    index = ", ".join(cut(start, end, n) for (start, end), n in zip(ranges, shape))
    view = src[f":, {index}"] if index.replace(", ", "").replace(":", "") else src
    return ctx.write(view, dst, mode, node.shape), flag


def threshold_at_zero(spec) -> float:
    """The threshold's output for a zero input (0 when the output of a zero input is zero)."""
    low = 1.0 if spec.lower is None else float(0.0 > spec.lower)
    high = 1.0 if spec.upper is None else float(0.0 <= spec.upper)
    return 0.0 if spec.lower is None and spec.upper is None else low * high


@register("threshold", "processing")
def lower_threshold(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = [x > lower] * [x <= upper]; the flag stays only where a zero input gives 0."""
    spec = node.spec
    if spec.lower is None and spec.upper is None:
        return ctx.write(src, dst, mode, node.shape), flag
    out = dst if mode == "write" else ctx.tmp(node.shape, "th")
    body: list = []
    if spec.lower is not None:
        body.append(Ufunc("greater", (src, float(spec.lower)), out))
    if spec.upper is not None:
        if spec.lower is None:
            body.append(Ufunc("less_equal", (src, float(spec.upper)), out))
        else:
            high = ctx.tmp(node.shape, "thu")
            body += [Ufunc("less_equal", (src, float(spec.upper)), high), Ufunc("multiply", (out, high), out)]
    if mode == "add":
        body.append(Add(dst, out))
    return body, (flag if threshold_at_zero(spec) == 0.0 else None)


def _norm(ctx: Lowering, node: Node, src: View, axes: tuple[int, ...], norm_shape: tuple[int, ...]) -> tuple[list, View]:
    """The items computing ||x|| over ``axes`` (batch axis 0 excluded) into a new buffer, a zero norm made 1."""
    ident = ctx.ident(node)
    n = ctx.buffer(f"nrm_{ident}", norm_shape, Role.SCRATCH, f"the norm of {node.label}", zeroed=False)
    t = ctx.tmp(node.shape, "nrm")
    if node.spec.norm == "l2":
        body: list = [Ufunc("multiply", (src, src), t), Reduce("sum", t, axes, n), Ufunc("sqrt", (n,), n)]
    else:
        body = [Ufunc("abs", (src,), t), Reduce("sum" if node.spec.norm == "l1" else "max", t, axes, n)]
    zero = ctx.tmp(norm_shape, "nz")
    body += [Ufunc("equal", (n, 0.0), zero), Ufunc("add", (n, zero), n)]
    return body, n


@register("normalization", "processing")
def lower_normalization(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = x / ||x|| (each line along ``along`` by its own norm); zeros stay zeros, so the flag stays."""
    nd = len(node.shape)
    along = node.spec.along
    if not isinstance(src, View):
        return ctx.write(src, dst, mode, node.shape), flag
    if nd == 0:  # ||x|| = |x| for every norm
        n, zero = ctx.tmp((), "nrm"), ctx.tmp((), "nz")
        body: list = [Ufunc("abs", (src,), n), Ufunc("equal", (n, 0.0), zero), Ufunc("add", (n, zero), n)]
        denominator = n
    elif along is None:
        body, n = _norm(ctx, node, src, tuple(range(1, nd + 1)), ())
        denominator = n.suffix(bcast(nd))
    else:  # the norm of every line along `along`, broadcast back along it
        body, n = _norm(ctx, node, src, (along + 1,), tuple(s for d, s in enumerate(node.shape) if d != along))
        denominator = n[":, " + ", ".join("None" if d == along else ":" for d in range(nd))]
    return body + ctx.write(lambda out: Ufunc("divide", (src, denominator), out), dst, mode, node.shape), flag


@register("scalar_division", "processing")
def lower_scalar_division(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = x / d, a divisor within FLT_EPSILON of 0 replaced (``treat_zero``); zeros stay zeros: the flag stays."""
    spec = node.spec
    ident = ctx.ident(node)
    d = ctx.slot_value(node, "divisor")
    div = ctx.buffer(f"div_{ident}", (), Role.SCRATCH, f"the divisor of {node.label}", zeroed=False)
    body: list = [Copy(div, 0.0 if d is None else d)]
    if spec.treat_zero:
        near = ctx.buffer(f"dz_{ident}", (), Role.SCRATCH, zeroed=False, boolean=True)
        a = ctx.tmp((), "dabs")
        body.append(Line([Ufunc("abs", (div,), a), Ufunc("less_equal", (a, FLT_EPSILON), near), Copy(div, float(spec.replacement), near)]))
    nd = len(node.shape)
    return body + ctx.write(lambda out: Ufunc("divide", (src, div.suffix(bcast(nd))), out), dst, mode, node.shape), flag


@register("remove_mean", "processing")
def lower_remove_mean(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = x - mean(x) over every cell (a zero input gives zero: the flag stays)."""
    nd = len(node.shape)
    if nd == 0 or not isinstance(src, View):  # one cell: x - x
        return ctx.zero(dst, mode), flag
    m = ctx.buffer(f"mean_{ctx.ident(node)}", (), Role.SCRATCH, f"the mean of {node.label}", zeroed=False)
    body: list = [Reduce("mean", src, tuple(range(1, nd + 1)), m)]
    return body + ctx.write(lambda out: Ufunc("subtract", (src, m.suffix(bcast(nd))), out), dst, mode, node.shape), flag


@register("norm", "processing")
def lower_norm(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = sqrt(sum of x^2) over every cell of the one input, 0-D (|x| for a 0-D input); zero stays zero: the flag stays."""
    nd = len(ctx.shape_of(node.inputs["input"][0]))  # a norm has one input (dfc.graph.network)
    if nd == 0:
        return ctx.write(lambda out: Ufunc("abs", (src,), out), dst, mode, ()), flag
    t, n = ctx.tmp(ctx.shape_of(node.inputs["input"][0]), "nsq"), ctx.tmp((), "nsum")
    body: list = [Line([Ufunc("multiply", (src, src), t), Reduce("sum", t, tuple(range(1, nd + 1)), n)])]
    return body + ctx.write(lambda out: Ufunc("sqrt", (n,), out), dst, mode, ()), flag


@register("sine", "processing")
def lower_sine(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = factor sin(x) (sin 0 = 0: the flag stays)."""
    t = ctx.tmp(node.shape, "sin")
    return [Ufunc("sin", (src,), t)] + ctx.write(lambda out: Ufunc("multiply", (t, float(node.spec.factor)), out), dst, mode, node.shape), flag


@register("switch")
def lower_switch(ctx: Lowering, node: Node) -> None:
    """out = g a + (1 - g) b, a and b the slots `input` and `other` (0 when unconnected), g the 0-D `factor`
    (0 when unconnected) or its sign with ``binary``."""
    out = ctx.buffer(ctx.reads[(node.id, "output")], node.shape, Role.OUTPUT, f"switch {node.id}")
    items = ctx.phase2
    items.append(Comment(f"switch `{node.id}`: g input + (1 - g) other"))
    a = ctx.input_expr(node)[0] if node.inputs["input"] else None  # one coupling: the producer's output itself
    b, g = ctx.slot_value(node, "other"), ctx.slot_value(node, "factor")
    if g is None or (a is None and b is None):
        items.append(Copy(out, 0.0) if b is None else Copy(out, b))
        ctx.flags[(node.id, "output")] = FALSE if b is None else None
        return
    ident, nd = ctx.ident(node), len(node.shape)
    f = ctx.buffer(f"swf_{ident}", (), Role.SCRATCH, f"the factor of {node.label}", zeroed=False)
    h = ctx.buffer(f"swh_{ident}", (), Role.SCRATCH, zeroed=False)
    items.append(Ufunc("sign", (g,), f) if node.spec.binary else Copy(f, g))
    items.append(Ufunc("subtract", (1.0, f), h))
    t = ctx.tmp(node.shape, "swb")
    terms = [(a, f), (b, h)]
    first = True
    for value, weight in terms:
        if value is None:
            continue
        if first:
            items.append(Ufunc("multiply", (value, weight.suffix(bcast(nd))), out))
            first = False
        else:
            items.append(Line([Ufunc("multiply", (value, weight.suffix(bcast(nd))), t), Ufunc("add", (out, t), out)]))
    ctx.flags[(node.id, "output")] = None


@register("const_vector")
def lower_const_vector(ctx: Lowering, node: Node) -> None:
    name = ctx.reads[(node.id, "output")]
    ctx.buffer(name, node.shape, Role.CONSTANT, f"const vector {node.id}")
    ctx.initial[name] = np.asarray(node.spec.values, dtype=float)


@register("scalars_to_vector")
def lower_scalars_to_vector(ctx: Lowering, node: Node) -> None:
    """out[i] = the 0-D input of slot scalar_i, 0 where nothing is connected."""
    name = ctx.reads[(node.id, "output")]
    out = ctx.buffer(name, node.shape, Role.OUTPUT, f"scalars to vector {node.id}")
    ctx.phase2.append(Comment(f"scalars to vector `{node.id}`"))
    connected = {slot: ctx.slot_value(node, slot) for slot, sigs in node.inputs.items() if sigs}
    if len(connected) < node.spec.size:
        ctx.phase2.append(Fill(out, 0.0))
    for slot, value in connected.items():
        ctx.phase2.append(Copy(out[f":, {slot.rsplit('_', 1)[1]}"] if node.shape else out, value))
    ctx.flags[(node.id, "output")] = None if connected else FALSE


@register("rate_to_space_code")
def lower_rate_to_space_code(ctx: Lowering, node: Node) -> None:
    """out[..., k] = [k = floor(t (bins - 1) + 1/2)] [0 <= t <= 1] (values or 1), t = (x - lower) / (upper - lower)."""
    spec = node.spec
    ident = ctx.ident(node)
    out = ctx.buffer(ctx.reads[(node.id, "output")], node.shape, Role.OUTPUT, f"rate to space code {node.id}")
    items = ctx.phase2
    items.append(Comment(f"rate to space code `{node.id}`: {spec.bins} bins over [{spec.lower:g}, {spec.upper:g}]"))
    if not node.inputs["input"]:
        items.append(Fill(out, 0.0))
        ctx.flags[(node.id, "output")] = FALSE
        return
    x, _ = ctx.input_expr(node)
    shape = node.shape[:-1]
    new = "[:, " + ", ".join([":"] * len(shape)) + ", None]"  # a trailing axis for the bins
    t, ok, k = ctx.tmp(shape, "rt"), ctx.tmp(shape, "rok"), ctx.tmp(shape, "rk")
    U = Ufunc
    items.append(Line([U("subtract", (x, float(spec.lower)), t), U("divide", (t, float(spec.upper - spec.lower)), t)]))
    items.append(Line([U("greater_equal", (t, 0.0), ok), U("less_equal", (t, 1.0), k), U("multiply", (ok, k), ok)]))  # 0 <= t <= 1
    items.append(Line([U("multiply", (t, float(spec.bins - 1)), k), U("add", (k, 0.5), k), U("floor", (k,), k)]))
    bins = ctx.const(f"bins_{ident}", np.arange(spec.bins, dtype=float))
    items.append(Line([U("equal", (k[new[1:-1]], bins), out), U("multiply", (out, ok[new[1:-1]]), out)]))
    values = ctx.slot_value(node, "values")
    if values is not None:  # the slot holds the input's shape (a 0-D coupling is broadcast into its buffer)
        items.append(U("multiply", (out, values[new[1:-1]]), out))
    ctx.flags[(node.id, "output")] = None


@register("spatial_template")
def lower_spatial_template(ctx: Lowering, node: Node) -> None:
    name = ctx.reads[(node.id, "output")]
    ctx.buffer(name, node.shape, Role.CONSTANT, f"spatial template {node.id}")
    ctx.initial[name] = spatial_template_value(node.spec)


def spatial_template_value(spec) -> np.ndarray:
    """The template of a spatial_template element (dfc.semantics.cedar.sources.spatial_template, or the older
    SpatialTemplate's, dfc.semantics.cedar.templates)."""
    return template_of(spec)


@register("space_to_rate_code", "update")
def lower_space_to_rate_code(ctx: Lowering, node: Node) -> None:
    """x <- v_r (v^T x + h o / tau S_T) + h_r o / tau (Cedar's sub-steps), or x <- o / s with ``jump``."""
    spec = node.spec
    ident = ctx.ident(node)
    x = ctx.buffer(f"v_{ident}", (), Role.STATE, f"state of {node.id}")
    a = ctx.slot_value(node, "input")
    out = ctx.phase3
    out.append(Comment(f"space to rate code `{node.id}`: tau dx/dt = -s x + o (Cedar's sub-steps)"))
    if a is None:  # s = o = 0: the state holds (a jump goes to its no-peak value)
        if spec.jump:
            out.append(Copy(x, ctx.const(f"np_{ident}", np.array(0.0 if spec.no_peak == "zero" else np.nan))))
        return

    def scalar(name: str, boolean: bool = False) -> View:
        return ctx.buffer(f"sr{name}_{ident}", (), Role.SCRATCH, zeroed=False, boolean=boolean)  # sr: not the state v_

    U = Ufunc
    p = ctx.const(f"ramp_{ident}", ramp(spec.size, spec.lower, spec.upper).reshape(1, spec.size))
    t = ctx.buffer(f"srap_{ident}", (spec.size,), Role.SCRATCH, zeroed=False)
    s, o, zero, safe = scalar("s"), scalar("o"), scalar("z", True), scalar("ss")
    out.append(Line([Reduce("sum", a, (1,), s), U("multiply", (a, p), t), Reduce("sum", t, (1,), o)]))
    out.append(Line([U("equal", (s, 0.0), zero), U("add", (s, zero), safe)]))  # s, with 1 where it is 0
    if spec.jump:
        out.append(U("divide", (o, safe), x))
        out.append(Copy(x, ctx.const(f"np_{ident}", np.array(0.0 if spec.no_peak == "zero" else np.nan)), zero))
        return
    dt, tau = float(ctx.net.dt_ms), float(spec.tau)
    h, big, steps, rest, v, vr, vt, d, dz, st, w = (scalar(n, n in ("big", "dz")) for n in ("h", "big", "T", "hr", "v", "vr", "vt", "d", "dz", "st", "w"))
    out.append(Line([U("multiply", (s, dt / tau), h), U("greater_equal", (h, 2.0), big)]))  # dt / tau * s >= 2
    out.append(Line([U("divide", (tau, safe), w), Fill(h, dt), Copy(h, w, big)]))  # h = dt, or tau / s where unstable
    out.append(Line([U("divide", (dt, h), steps), U("floor", (steps,), steps), U("multiply", (h, steps), rest), U("subtract", (dt, rest), rest)]))
    out.append(Line([U("multiply", (h, s), v), U("divide", (v, tau), v), U("subtract", (1.0, v), v)]))
    out.append(Line([U("multiply", (rest, s), vr), U("divide", (vr, tau), vr), U("subtract", (1.0, vr), vr)]))
    out.append(Line([U("power", (v, steps), vt), U("subtract", (1.0, v), d), U("equal", (d, 0.0), dz), U("add", (d, dz), d)]))
    out.append(Line([U("subtract", (1.0, vt), st), U("divide", (st, d), st), Copy(st, steps, dz)]))  # S_T, T where v = 1
    # x = v_r (v^T x + h o / tau S_T) + h_r o / tau
    out.append(Line([U("multiply", (h, o), w), U("divide", (w, tau), w), U("multiply", (w, st), w), U("multiply", (vt, x), d), U("add", (d, w), d), U("multiply", (vr, d), d)]))
    out.append(Line([U("multiply", (rest, o), w), U("divide", (w, tau), w), U("add", (d, w), x)]))
