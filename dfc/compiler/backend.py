"""The backend interface: what turns a ``Plan`` (dfc/ir) into something that steps (docs/compiler.md).

A backend declares the lowering ``options`` it wants (e.g. the ``taps`` convolution, only worth it with fused
loops), the ``passes`` (Plan -> Plan, dfc/ir/passes.py) it runs on the lowered plan, and ``render``s the result.
The NumPy backend renders a Python module; the C backend runs on top of it: its plan is rendered by the NumPy
backend too, and ``native.translate_plan`` then replaces every run of operations it can run by a C kernel. A
torch backend would be one more class here: its options, its passes, and a ``render`` writing torch calls for
the operations of dfc/ir/ops.py (each declares what it reads and writes; ``views.Resolver`` gives layouts).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from dfc.compiler.numpy_backend import render
from dfc.ir.lower import Options
from dfc.ir.passes import Pass, drop_unused_flags, fold_known_flags, join_starts, split_starts
from dfc.ir.plan import Plan


@dataclass(frozen=True)
class Backend:
    name: str
    options: Options
    passes: tuple[Pass, ...]

    def prepare(self, plan: Plan) -> Plan:
        """The plan after this backend's passes."""
        for rewrite in self.passes:
            plan = rewrite(plan)
        return plan

    def render(self, plan: Plan) -> Any:
        """The NumPy step module of a prepared plan (a backend of its own kind overrides this)."""
        return render(plan)


NUMPY = Backend("numpy", Options(), (fold_known_flags, drop_unused_flags, join_starts))
"""One NumPy call per operation; the stack's start in one call."""

C = Backend("c", Options(taps=True), (fold_known_flags, drop_unused_flags, split_starts))
"""The NumPy module with runs of operations as C kernels (native.py): the ``taps`` convolution on offer, each
field's start and noise one fused loop."""

BACKENDS = {b.name: b for b in (NUMPY, C)}
