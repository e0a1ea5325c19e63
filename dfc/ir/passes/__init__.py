"""Rewrites Plan -> Plan that a backend chooses (``Backend.passes``, dfc/compiler/backend.py; docs/compiler.md).

core.py: the zero flags, unused buffers and the starts; convolutions.py: a convolution's gain folded into its
terms, and the expansion of each ``Convolve`` into its method's operations; sharing.py: convolution terms and
reductions shared between uses of one source; fusion.py: a coupling step writing straight into its consumer's
input sum.
"""

from dfc.ir.passes.convolutions import expand_convolutions, fold_gains
from dfc.ir.passes.core import (
    Pass,
    drop_unused_buffers,
    drop_unused_flags,
    fold_known_flags,
    join_starts,
    map_items,
    simplify,
    split_starts,
)
from dfc.ir.passes.fusion import fuse_slots
from dfc.ir.passes.sharing import share_reductions, share_terms

__all__ = [
    "Pass", "drop_unused_buffers", "drop_unused_flags", "expand_convolutions", "fold_gains", "fold_known_flags",
    "fuse_slots", "join_starts", "map_items", "share_reductions", "share_terms", "simplify", "split_starts",
]
