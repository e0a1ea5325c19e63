"""Lowering the processing steps of couplings and processing elements (registry.PROCESSING):

gain (out = c x), kernel/convolution (out = k * x), projection (a compression over dropped axes, the kept axes
reordered), sum (its input sum), product (the factors' product), resize (linear maps along each axis),
transfer_function (out = f(x), f a sigmoid), flip (out[i] = x[n - 1 - i] along the flipped axes: a reversed view).
Each returns ``(items, flag)``: the items writing (or adding into, ``mode``) ``dst``, and the result's zero flag.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from dfc.graph.network import Node
from dfc.ir.lower.context import Lowering
from dfc.ir.lower.convolve import convolve
from dfc.ir.lower.fields import sigmoid
from dfc.ir.lower.registry import register
from dfc.ir.ops import Add, BoolOp, Cond, Copy, Einsum, MatMul, Operand, Reduce, Ufunc, View, bcast, text
from dfc.lang.model import Step, kernel_label
from dfc.semantics.cedar.resize import OPENCV_METHODS, axis_matrices as cedar_axis_matrices
from dfc.semantics.kernels import centre_value, kernel_terms


@register("gain", "processing")
def lower_gain(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    spec = node.spec
    factor = spec.gain if isinstance(spec, Step) else spec.factor
    if factor == 1.0:
        return ctx.write(src, dst, mode, node.shape), flag
    if factor == -1.0:
        return [Ufunc("negative", (src,), dst) if mode == "write" else Ufunc("subtract", (dst, src), dst)], flag
    return ctx.write(lambda out: Ufunc("multiply", (src, float(factor)), out), dst, mode, node.shape), flag


@register("kernel", "processing")
@register("convolution", "processing")
def lower_kernel(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    spec = node.spec
    kernels = spec.kernels if isinstance(spec, Step) else spec.kernel
    border = spec.border
    terms = [t for k in kernels for t in kernel_terms(k, node.shape, border)]
    label = " + ".join(kernel_label(k) for k in kernels)
    if not node.shape:
        c = sum(centre_value(kernel_terms(k, (), border), border) for k in kernels)
        return ctx.write(lambda out: Ufunc("multiply", (src, float(c)), out), dst, mode, node.shape), flag
    return convolve(ctx, f"cv_{ctx.ident(node)}", src, dst, mode == "add", terms, node.shape, border, node.label, label, not node.starts_silent), flag


@register("projection", "processing")
def lower_projection(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    spec = node.spec
    proj = spec.projection if isinstance(spec, Step) else spec
    return _projection(ctx, node, src, dst, mode, proj.mapping, proj.compression), flag


@register("sum", "processing")
def lower_sum(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    if "[" not in text(src) and not node.starts_silent and not (len(node.inputs["input"]) == 1 and ctx.field_output(node.inputs["input"][0])):
        ctx.aliases[dst.text] = text(src)  # a sum element is its input sum
        ctx.flags[(node.id, "output")] = flag
        return None
    return ctx.write(src, dst, mode, node.shape), flag


@register("product", "processing")
def lower_product(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    sigs = node.inputs["input"]
    factors = [ctx.out(s.node, s.output).suffix(bcast(len(node.shape)) if not ctx.shape_of(s) and node.shape else "") for s in sigs]
    t = dst if mode == "write" else ctx.tmp(node.shape)
    body: list = [Copy(t, factors[0])] + [Ufunc("multiply", (t, f), t) for f in factors[1:]]
    if mode == "add":
        body.append(Add(dst, t))
    flags = [ctx.flags.get((s.node, s.output)) for s in sigs]
    known = tuple(f for f in flags if f is not None)
    return body, (BoolOp("and", known) if known else None)


@register("resize", "processing")
def lower_resize(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """One matrix per axis (a resize of zeros is zero: the flag stays): MatMuls, an einsum for the first of three axes."""
    sig = node.inputs["input"][0]
    in_shape = ctx.shape_of(sig)
    weights = axis_matrices(in_shape, node.shape, node.spec.method)
    mats = [ctx.const(f"rz_{ctx.ident(node)}_{a}", w) for a, w in enumerate(weights)]
    if len(node.shape) == 1:
        return ctx.write(lambda out: MatMul(src[":, None, :"], mats[0].suffix(".T"), out[":, None, :"]), dst, mode, node.shape), flag
    if len(node.shape) == 2:
        mid = ctx.tmp((node.shape[0], in_shape[1]), "rz")
        return [MatMul(mats[0], src, mid)] + ctx.write(lambda out: MatMul(mid, mats[1].suffix(".T"), out), dst, mode, node.shape), flag
    first = ctx.tmp((node.shape[0],) + tuple(in_shape[1:]), "rz")
    second = ctx.tmp(tuple(node.shape[:2]) + (in_shape[2],), "rz")
    body = [Einsum("ia,zabc->zibc", (mats[0], src), first), MatMul(mats[1], first, second)]
    return body + ctx.write(lambda out: MatMul(second, mats[2].suffix(".T"), out), dst, mode, node.shape), flag


_CEDAR_INTERPOLATION = {**OPENCV_METHODS, "cedar_nd_linear": "ND_LINEAR"}


def axis_matrices(in_shape: tuple, out_shape: tuple, method: str) -> list[np.ndarray]:
    """dfc's own centre-aligned maps (linear, nearest), else Cedar's (dfc.semantics.cedar.resize)."""
    if method in _CEDAR_INTERPOLATION:
        return cedar_axis_matrices(in_shape, out_shape, _CEDAR_INTERPOLATION[method])
    return [resize_matrix(n, m, method) for n, m in zip(in_shape, out_shape)]


@register("transfer_function", "processing")
def lower_transfer_function(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = f(x) with the field sigmoids' operations; f(0) need not be 0, so the result has no zero flag."""
    out = dst if mode == "write" else ctx.tmp(node.shape, "tf")
    body = sigmoid(node.spec.sigmoid, src, out, ctx.tmp(node.shape, "tfs"))
    if mode == "add":
        body.append(Add(dst, out))
    return body, None


@register("flip", "processing")
def lower_flip(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """out = x read through a view reversed along each flipped axis (a flip of zeros is zero: the flag stays)."""
    flags = list(node.spec.flipped) * (len(node.shape) if len(node.spec.flipped) == 1 else 1)
    index = ", ".join("::-1" if f else ":" for f in flags)
    return ctx.write(src[f":, {index}"] if any(flags) else src, dst, mode, node.shape), flag


def _projection(ctx: Lowering, node: Node, src: View, dst: View, mode: str, mapping: list, compression: str) -> list:
    sig = node.inputs["input"][0]
    in_shape = ctx.shape_of(sig) if len(node.inputs["input"]) == 1 else node.shape
    axes = tuple(i + 1 for i, m in enumerate(mapping) if m == "drop")
    kept = [(i, m) for i, m in enumerate(mapping) if m != "drop"]
    out_nd = len(node.shape)
    reduced_shape = tuple(in_shape[i] for i, _ in kept)
    in_order = [m for _, m in kept]
    identity = in_order == sorted(in_order) and len(kept) == out_nd
    if identity:
        if axes:
            return ctx.write(lambda out: Reduce(compression, src, axes, out), dst, mode, node.shape)
        return ctx.write(src, dst, mode, node.shape)
    if axes:
        red = ctx.tmp(reduced_shape, "proj")
        lines: list = [Reduce(compression, src, axes, red)]
    else:
        red, lines = src, []
    order = sorted(range(len(kept)), key=lambda j: kept[j][1])
    perm = (0,) + tuple(1 + j for j in order)
    targets = {m for _, m in kept}
    index = "[:, " + ", ".join(":" if d in targets else "None" for d in range(out_nd)) + "]" if out_nd else ""
    view = red.suffix(f".transpose({perm}){index}" if perm != tuple(range(len(perm))) else index)
    if axes or red.text in ctx.layout.buffers or red.text in ctx.layout.views:
        vname = f"pv_{ctx.ident(node)}"
        ctx.bind_views.append((vname, view))
        view = View(vname)
    lines.extend(ctx.write(view, dst, mode, node.shape))
    return lines


def resize_matrix(n_in: int, n_out: int, method: str) -> np.ndarray:
    """Rows map output cells to input cells, cell centres aligned: x = (i + 0.5) n_in / n_out - 0.5."""
    m = np.zeros((n_out, n_in))
    for i in range(n_out):
        x = (i + 0.5) * n_in / n_out - 0.5
        if method == "nearest":
            m[i, min(max(math.floor(x + 0.5), 0), n_in - 1)] = 1.0
            continue
        x = min(max(x, 0.0), n_in - 1.0)
        lo = math.floor(x)
        hi = min(lo + 1, n_in - 1)
        w = x - lo
        m[i, lo] += 1.0 - w
        m[i, hi] += w
    return m
