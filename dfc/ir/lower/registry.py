"""One lowering function per element kind (as Nengo's ``Builder.register``).

``FLOW[kind](ctx, node)`` emits the node's part of phase 2 (couplings and processing, in topological order);
``UPDATE[kind](ctx, node)`` its Euler update in phase 3. A processing step (gain, kernel, projection, ...)
registers with ``processing``: its function returns the items computing ``dst`` from ``src`` (the common
part — no inputs, silent first step, zero guard — is done once in kinds.py).
"""

from __future__ import annotations

from typing import Callable

FLOW: dict[str, Callable] = {}
UPDATE: dict[str, Callable] = {}
PROCESSING: dict[str, Callable] = {}


def register(kind: str, phase: str = "flow") -> Callable[[Callable], Callable]:
    table = {"flow": FLOW, "update": UPDATE, "processing": PROCESSING}[phase]

    def decorate(fn: Callable) -> Callable:
        assert kind not in table, f"{kind} registered twice for {phase}"
        table[kind] = fn
        return fn

    return decorate
