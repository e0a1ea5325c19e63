"""What the simulator, the worlds and the live view need of a stepper: the ``Stepper`` protocol.

A stepper advances one architecture by one Euler step of dt per ``step()`` (docs/semantics.md: every
element's outputs from the state before the update, the processing steps in topological order, then the
updates u(t + dt) = u(t) + dt / tau * (-u(t) + ...)). Two classes implement it, structurally (neither names
this class): the generated step function ``dfc.compiler.compiled.CompiledArchitecture`` and the reference
interpreter ``dfc.reference.ReferenceInterpreter``. A new backend's stepper implements the same members.

Arrays carry the batch axis first: ``read()`` gives a (batch, *shape) array; ``set_input`` takes anything
that broadcasts to it. ``live_views`` says whether ``read()`` gives the stepper's own arrays, which stay put
and change in place with each step (the compiled step: look them up once), or arrays that may be new after
each step (the reference interpreter: read again after each step).
"""

from __future__ import annotations

from typing import Any, Mapping, Optional, Protocol, Sequence, runtime_checkable

import numpy as np


@runtime_checkable
class Stepper(Protocol):
    """One architecture, stepped in fixed dt (see the module docstring)."""

    network: Any  # dfc.graph.network.Network: the resolved graph it steps
    batch: int  # independent instances stepped together (the first axis of every array)
    dtype: np.dtype
    step_index: int  # steps done since the last reset (the simulator un-counts a step that failed)
    noise: Any  # dfc.semantics.noise.NoiseSource: its ``seeds`` are the run's, one per instance
    live_views: bool

    @property
    def input_ports(self) -> Mapping[str, Any]:
        """The top-level input ports by path (their graph nodes: ``shape``, ``spec.default``)."""
        ...

    def step(self) -> None:
        """One Euler step of dt; ``step_index`` grows by one."""
        ...

    def run(self, steps: int) -> None:
        """``steps`` steps, as many calls of ``step()`` give."""
        ...

    def reset(self, seeds: Optional[Sequence[int]] = None) -> None:
        """Back to the initial state (each kind's initial value) and step 0; new noise seeds if given."""
        ...

    def read(self, element: str, output: Optional[str] = None) -> np.ndarray:
        """The (batch, *shape) value of an element's output (its kind's default output when None)."""
        ...

    def set_input(self, port: str, value: Any) -> None:
        """The value a top-level input port holds from the next step on."""
        ...

    def refresh_outputs(self) -> None:
        """Recompute the outputs of the state (a field's f(u)) after the state was written through ``read()``."""
        ...

    def state_dict(self) -> dict[str, Any]:
        """Everything a checkpoint holds: the state, the ports' values, the noise streams, the step index."""
        ...

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Continue from a ``state_dict()`` of a stepper of the same architecture."""
        ...


__all__ = ["Stepper"]
