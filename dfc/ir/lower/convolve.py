"""Lowering a convolution dst (+)= kernel * src: one ``Convolve`` operation. What happens to it is the passes'
(dfc/ir/passes/convolutions.py): a gain folded into it, its terms shared with other uses of the same source, and
its method chosen and expanded into operations (``expand_convolutions``)."""

from __future__ import annotations

from dfc.ir.lower.context import Lowering
from dfc.ir.ops import Convolve, View


def convolve(ctx: Lowering, name: str, src: View, dst: View, accumulate: bool, terms: list, shape: tuple[int, ...], border: str, where: str, label: str, shareable: bool = True) -> list:
    """The ``Convolve`` for dst (+)= kernel * src; ``shareable`` (and a source that phase 2 leaves unchanged, a
    whole field output or trace: ``Lowering.stable``) lets ``share_terms`` compute a term once for every use."""
    return [Convolve(dst, src, tuple(terms), tuple(shape), border, accumulate, name, where, label, shareable and ctx.stable(src))]
