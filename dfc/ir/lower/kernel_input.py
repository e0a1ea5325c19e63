"""Lowering ``kernel_convolution`` (Cedar's Convolution by its ``kernel`` input): out = k * x with k a value of
the step, so no tap is known when compiling. The taps' positions are: for output cell i and kernel cell b along
each axis, the input cell i + d_b read through the border (``dfc.semantics.cedar.convolution_input.tap_offsets``;
a zero border reads an extra cell held at 0). Each step builds a padded copy P of the input with constant index
arrays (one gather per axis), views its windows (``sliding_window_view``, no copy) and contracts them with the
flipped kernel (one einsum, unoptimised: a NumPy statement). The C backend leaves these to NumPy.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from dfc.graph.network import Node
from dfc.ir.lower.context import Lowering
from dfc.ir.lower.registry import register
from dfc.ir.ops import Cond, Copy, Operand, Statement, Ufunc, View, bcast
from dfc.semantics.cedar.convolution_input import tap_offsets
from dfc.semantics.convolution import map_index


def padded_indices(shape: tuple[int, ...], kernel_shape: tuple[int, ...], border: str, alternate: bool) -> list[np.ndarray]:
    """Per axis, the input cell of each of the n + K - 1 cells of the padded copy P (``n``, a zero cell, outside a
    zero border): P[t] = x[i + d_b] for t = i + K - 1 - b, the offsets d_b of consecutive kernel cells being
    consecutive (a folded kernel's taken unreduced: the cyclic border reads them modulo n)."""
    columns = (tuple(shape) + (1,), tuple(kernel_shape) + (1,)) if len(shape) == 1 else (tuple(shape), tuple(kernel_shape))
    folded = border == "cyclic" and any(k > n for k, n in zip(columns[1], columns[0]))
    indices = []
    for n, k in zip(shape, kernel_shape):
        offsets = tap_offsets(k, n, border, alternate, folded)
        assert all((offsets[0] - b - d) % n == 0 for b, d in enumerate(offsets)), offsets  # consecutive (modulo n when folded)
        cells = [map_index(t + offsets[0] - (k - 1), n, border) for t in range(n + k - 1)]
        indices.append(np.array([n if c is None else c for c in cells], dtype=np.intp))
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
    index = [ctx.const(f"kg_{ident}_{a}", g) for a, g in enumerate(padded_indices(shape, kshape, spec.border, spec.alternate_even_centre))]
    body: list = []
    source = src
    if spec.border == "zero":  # one more cell per axis, left at 0, for the reads outside
        source = ctx.buffer(f"kx_{ident}", tuple(n + 1 for n in shape), description=f"the input of {node.label} with a zero cell per axis")
        body.append(Copy(source[":, " + ", ".join(f":{n}" for n in shape)], src))
    padded, windows = View(f"kp_{ident}"), View(f"kw_{ident}")
    take = f"{source}[:, {index[0]}]" if len(shape) == 1 else f"{source}[:, {index[0]}][:, :, {index[1]}]"
    axes = tuple(range(1, len(shape) + 1))
    body.append(Statement(f"{padded} = {take}", (source, *index), (padded,)))
    body.append(Statement(f"{windows} = np.lib.stride_tricks.sliding_window_view({padded}, {kshape}, axis={axes})", (padded,), (windows,)))
    flipped = kernel.suffix("[:, ::-1]" if len(shape) == 1 else "[:, ::-1, ::-1]")  # window cell a holds kernel cell K - 1 - a
    spec_text = "zia,za->zi" if len(shape) == 1 else "zijab,zab->zij"
    # NumPy's einsum without path optimisation: with it, 20 times slower on these strided windows (50 x 50 by 11 x 11)
    contract = lambda out: Statement(f"np.einsum('{spec_text}', {windows}, {flipped}, out={out})", (windows, kernel), (out,))  # noqa: E731
    return body + ctx.write(contract, dst, mode, node.shape), flag
