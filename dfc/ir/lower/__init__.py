"""Lowering a network (dfc/graph) to the step IR (dfc/ir/plan.py): ``lower(network, ...) -> Plan``.

The analysis (analysis.py) decides slot buffers; then the fields' outputs and zero
flags (fields.py), the flow (flow.py: one function per kind, registry.py) and the updates (dynamics.py) are
emitted in step order.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dfc.graph.network import Network
from dfc.ir.lower import cedar_steps  # noqa: F401 - importing a module registers its kinds' functions
from dfc.ir.lower import kernel_input  # noqa: F401 - registers kernel_convolution
from dfc.ir.lower.analysis import plan_slots
from dfc.ir.lower.context import Lowering
from dfc.ir.lower.dynamics import lower_updates
from dfc.ir.lower.fields import lower_field_outputs, lower_other_flags
from dfc.ir.lower.flow import lower_flow
from dfc.ir.plan import Plan


def lower(network: Network, batch: int = 1, dtype: Any = np.float64) -> Plan:
    ctx = Lowering(network, batch, np.dtype(dtype))
    plan_slots(ctx)
    lower_field_outputs(ctx)
    lower_other_flags(ctx)
    lower_flow(ctx)
    lower_updates(ctx)
    arch = network.architecture
    return Plan(
        name=arch.name, file=str(arch.file), dt_ms=arch.dt_ms, batch=batch, dtype=ctx.dtype,
        buffers=ctx.layout.buffers, views=ctx.layout.views, bind_views=ctx.bind_views, constants=ctx.constants,
        aliases=ctx.aliases, noise=ctx.noise, reads=ctx.reads, initial=ctx.initial, row_bounds=ctx.row_bounds,
        convolutions=ctx.convolutions, outputs=ctx.outputs, flags=ctx.phase1, flow=ctx.phase2, updates=ctx.phase3,
        fields=ctx.phase4,
    )


__all__ = ["lower"]
