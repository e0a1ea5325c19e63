"""Checks on the resolved graph besides shape inference: kernels that do not fit the space they are
applied to, Euler stability, and elements feeding nothing.

Kernels: a value per dimension (gauss ``sigma``/``shift``, box ``width``, the ``sigma`` of a dog's parts)
is one value or one per dimension of the space (a 0-D node counts as one dimension of one cell); an
array kernel has as many dimensions as the space (any, on a 0-D node); a 0-D node has no noise kernel.

Inputs: a projection or resize element takes one coupling (the compiled code would sum several in a
buffer of the output's shape, not the input's); a `sum` element in front adds several.

Stability: explicit Euler on du/dt = -u/tau multiplies the deviation by (1 - dt/tau) per step. It
oscillates for dt/tau > 1 and diverges for dt/tau >= 2, so dt/tau >= 2 is an error; dt/tau > 0.5 is
coarse and warns. dt/tau = 1 is legal (Cedar's own validation suite uses it).
"""

from __future__ import annotations

from typing import Any, Iterator, Sequence

import numpy as np

from dfc.graph.nodes import Node
from dfc.lang.diagnostics import Diagnostics, Location
from dfc.lang.kinds import KINDS
from dfc.lang.model import Architecture, Step
from dfc.lang.schema import KernelSpec
from dfc.units import format_duration

WARN_RATIO = 0.5
ERROR_RATIO = 2.0


def _time_constants(spec: Any) -> list[tuple[str, float]]:
    names = ("tau", "tau_build", "tau_decay")
    out = [(n, getattr(spec, n)) for n in names if isinstance(getattr(spec, n, None), float)]
    eta = getattr(spec, "learning_rate", None)
    if isinstance(eta, float) and eta > 0:  # dW = -eta r pre (W - post) dt with r, pre <= 1: 1/eta acts as a tau
        out.append(("(1/learning_rate)", 1.0 / eta))
    return out


def _short(ms: float) -> str:
    return f"{ms:.3g} ms"


def check_stability(architecture: Architecture, diag: Diagnostics) -> None:
    dt = architecture.dt_ms
    for element in architecture.elements.values():
        for name, tau in _time_constants(element.spec):
            ratio = dt / tau
            if ratio >= ERROR_RATIO:
                diag.error(
                    f"`{element.path}`: dt/{name} = {format_duration(dt)}/{format_duration(tau)} = {ratio:.3g}; the Euler step diverges for dt/{name} >= 2",
                    element.location,
                    hint=f"use dt <= {_short(tau / 2)} (dt/{name} <= 0.5 is accurate) or a {'smaller learning_rate' if name.startswith('(') else 'larger ' + name}",
                    code="unstable",
                )
            elif ratio > WARN_RATIO:
                diag.warning(
                    f"`{element.path}`: dt/{name} = {ratio:.3g} > 0.5; the Euler integration is coarse",
                    element.location,
                    hint=f"dt <= {_short(tau / 2)} follows the dynamics closely",
                    code="coarse",
                )


def check_dead_ends(nodes: dict[str, Node], diag: Diagnostics) -> None:
    """Warn about processing elements whose output goes nowhere (Cedar files often have some)."""
    read = {sig.node for node in nodes.values() for sigs in node.inputs.values() for sig in sigs}
    for node in nodes.values():
        processing = node.kind in KINDS and KINDS[node.kind].role == "processing" and node.kind != "output_port"
        if node.element is not None and processing and node.id not in read:
            diag.warning(f"`{node.id}` feeds nothing", node.location, hint="couple it to an element or remove it", code="dead-end")


def _per_dimension(kernel: KernelSpec) -> list[tuple[str, list]]:
    if kernel.kind == "gauss":
        return [("sigma", kernel.sigma), ("shift", kernel.shift)]
    if kernel.kind in ("dog", "mexican_hat"):
        return [("excitatory.sigma", kernel.excitatory.sigma), ("inhibitory.sigma", kernel.inhibitory.sigma)]
    if kernel.kind == "box":
        return [("width", kernel.width)]
    return []


def kernel_misfit(kernel: KernelSpec, shape: tuple[int, ...]) -> str:
    """Why ``kernel`` cannot be applied to a space of ``shape`` (as the compiler discretises it), or ``""``."""
    space = f"is applied to {len(shape)} dimension(s)" if shape else "is applied to a 0-D node (one dimension)"
    if kernel.kind == "array":
        ndim = np.ndim(kernel.values)
        return f"the array kernel has {ndim} dimension(s) but {space}" if shape and ndim != len(shape) else ""
    for name, values in _per_dimension(kernel):
        if len(values) not in (1, max(len(shape), 1)):
            return f"`{name}` has {len(values)} values but the kernel {space}; give one value, or one per dimension"
    return ""


def _kernel_uses(node: Node) -> Iterator[tuple[str, Sequence[KernelSpec], tuple[Location, ...]]]:
    """(what, kernels, where each is written) for every kernel list the node applies to its space."""
    if isinstance(node.spec, Step):
        if node.spec.op == "kernel":
            yield "kernel", node.spec.kernels, node.spec.kernel_locations
        return
    written = node.element.kernel_locations if node.element is not None else {}
    if node.kind == "field":
        yield "lateral kernel", node.spec.lateral, written.get("lateral", ())
        if node.spec.noise.kernel is not None:
            yield "noise kernel", [node.spec.noise.kernel], written.get("noise.kernel", ())
    elif node.kind == "convolution":
        yield "kernel", node.spec.kernel, written.get("kernel", ())


def check_kernels(nodes: dict[str, Node], diag: Diagnostics) -> None:
    """Report kernels that do not fit the shape of the node applying them (see the module docstring)."""
    for node in nodes.values():
        for what, kernels, locations in _kernel_uses(node):
            for i, kernel in enumerate(kernels):
                where = locations[i] if i < len(locations) else node.location
                if what == "noise kernel" and not node.shape:
                    diag.error(f"`{node.label}`: a 0-D node has no noise kernel", where, hint="remove `noise.kernel`; the noise of a node is one number per step", code="kernel")
                    continue
                problem = kernel_misfit(kernel, node.shape)
                if problem:
                    diag.error(f"`{node.label}`: {what}: {problem}", where, hint="match the kernel to the shape, or the shape to the kernel", code="kernel")


def check_single_inputs(nodes: dict[str, Node], diag: Diagnostics) -> None:
    """Report every coupling after the first into a projection or resize element."""
    for node in nodes.values():
        if node.element is None or node.kind not in ("projection", "resize"):
            continue
        for sig in node.inputs["input"][1:]:
            diag.error(
                f"`{node.label}` has {len(node.inputs['input'])} inputs; a {node.kind} takes one",
                sig.location,
                hint=f"add them first: couple them into a `sum` element and the sum into `{node.label}`",
                code="inputs",
            )
