"""The backend interface: what turns a ``Plan`` (dfc/ir) into something that steps (docs/compiler.md).

A backend declares whether it wants the ``taps`` convolution (only worth it with fused loops), the ``passes``
(Plan -> Plan, dfc/ir/passes/) it runs on the lowered plan, and ``render``s the result.
The NumPy backend renders a Python module; the C backend runs on top of it: its plan is rendered by the NumPy
backend too, and ``native.translate_plan`` then replaces every run of operations it can run by a C kernel. A
torch backend would be one more entry here: whether it wants taps, its passes, and a ``render`` writing torch calls for
the operations of dfc/ir/ops.py (each declares what it reads and writes; ``views.Resolver`` gives layouts).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from dfc.compiler.numpy_backend import render
from dfc.ir.passes import Pass, drop_unused_flags, expand_convolutions, fold_gains, fold_known_flags, fuse_slots, join_starts, share_reductions, share_terms, split_starts
from dfc.ir.plan import Plan


@dataclass(frozen=True)
class Backend:
    name: str
    taps: bool  # the taps convolution is on offer (worth it only with fused loops), a method per term of a sum
    after: tuple[Pass, ...]  # the passes after the convolutions are expanded

    def passes(self, convolution: Optional[str] = None) -> tuple[Pass, ...]:
        """This backend's passes, in order (``convolution``: a method the user forces where it applies)."""
        return (fold_gains, share_reductions, fuse_slots, share_terms, expand_convolutions(self.taps, convolution), *self.after)

    def prepare(self, plan: Plan, convolution: Optional[str] = None) -> Plan:
        """The plan after this backend's passes."""
        for rewrite in self.passes(convolution):
            plan = rewrite(plan)
        return plan

    def render(self, plan: Plan) -> Any:
        """The NumPy step module of a prepared plan (a backend of its own kind overrides this)."""
        return render(plan)


NUMPY = Backend("numpy", False, (fold_known_flags, drop_unused_flags, join_starts))
"""One NumPy call per operation; the stack's start in one call."""

C = Backend("c", True, (fold_known_flags, drop_unused_flags, split_starts))
"""The NumPy module with runs of operations as C kernels (native.py): the ``taps`` convolution on offer, each
field's start and noise one fused loop."""

BACKENDS = {b.name: b for b in (NUMPY, C)}
