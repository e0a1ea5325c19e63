"""Lowering ``kernel_convolution`` (Cedar's Convolution by its ``kernel`` input): out = k * x with k a value of
the step, so no tap is known when compiling. The taps' positions are: for output cell i and kernel cell b along
each axis, the input cell i + d_b read through the border (``dfc.semantics.cedar.convolution_input.tap_offsets``;
a zero border reads an extra cell held at 0). Each step gathers the windows W[z, i, b] = x[z, G[i, b]] with the
constant index arrays G (one NumPy statement) and contracts them with the kernel, out[z, i] = sum_b W[z, i, b]·k[z, b]
(one einsum). The C backend leaves both to NumPy.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from dfc.graph.network import Node
from dfc.ir.lower.context import Lowering
from dfc.ir.lower.registry import register
from dfc.ir.ops import Cond, Copy, Einsum, Operand, Statement, Ufunc, View, bcast
from dfc.semantics.cedar.convolution_input import tap_offsets
from dfc.semantics.convolution import map_index


def gather_indices(shape: tuple[int, ...], kernel_shape: tuple[int, ...], border: str, alternate: bool) -> list[np.ndarray]:
    """Per axis, G[i, b]: the input cell kernel cell b reads for output cell i (``n``, the zero cell, outside a zero border)."""
    columns = (tuple(shape) + (1,), tuple(kernel_shape) + (1,)) if len(shape) == 1 else (tuple(shape), tuple(kernel_shape))
    folded = border == "cyclic" and any(k > n for k, n in zip(columns[1], columns[0]))
    indices = []
    for n, k in zip(shape, kernel_shape):
        offsets = tap_offsets(k, n, border, alternate, folded)
        cells = [[map_index(i + d, n, border) for d in offsets] for i in range(n)]
        indices.append(np.array([[n if c is None else c for c in row] for row in cells], dtype=np.intp))
    return indices


@register("kernel_convolution", "processing")
def lower_kernel_convolution(ctx: Lowering, node: Node, src: Operand, flag: Optional[Cond], dst: View, mode: str):
    """A zero input or an unconnected kernel gives zeros: the input's flag stays."""
    spec = node.spec
    kernel = ctx.slot_value(node, "kernel")
    if kernel is None:
        return ctx.zero(dst, mode), flag
    ident = ctx.ident(node)
    shape, kshape = tuple(node.shape), tuple(spec.kernel_shape)
    if not kshape:  # a 1 x 1 kernel: k·x
        return ctx.write(lambda out: Ufunc("multiply", (src, kernel.suffix(bcast(len(shape)))), out), dst, mode, node.shape), flag
    index = [ctx.const(f"kg_{ident}_{a}", g) for a, g in enumerate(gather_indices(shape, kshape, spec.border, spec.alternate_even_centre))]
    body: list = []
    source = src
    if spec.border == "zero":  # one more cell per axis, left at 0, for the reads outside
        source = ctx.buffer(f"kx_{ident}", tuple(n + 1 for n in shape), description=f"the input of {node.label} with a zero cell per axis")
        body.append(Copy(source[":, " + ", ".join(f":{n}" for n in shape)], src))
    windows = View(f"kw_{ident}")
    if len(shape) == 1:
        gather, spec_text = f"{windows} = {source}[:, {index[0]}]", "zib,zb->zi"
    else:
        gather, spec_text = f"{windows} = {source}[:, {index[0]}[:, None, :, None], {index[1]}[None, :, None, :]]", "zijab,zab->zij"
    body.append(Statement(gather, (source, *index), (windows,)))
    return body + ctx.write(lambda out: Einsum(spec_text, (windows, kernel), out), dst, mode, node.shape), flag
