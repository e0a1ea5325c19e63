"""The reference interpreter: dfc's semantics, element by element, written for obviousness.

It shares no code with the generated step function except the kernel discretisation
(``dfc.semantics.kernels``) and the noise streams (``dfc.semantics.noise``), which define *which* kernel
and *which* random numbers; everything else (sigmoids, convolutions by explicit shifted sums,
projections, Euler updates) is written out again here. The tests hold both equal to 1e-12 in float64.

One step (docs/semantics.md):
1. every element's outputs from the state before the update;
2. processing steps in topological order;
3. Euler updates.
"""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence

import numpy as np

from dfc.graph.network import Network, Node
from dfc.graph.state import initial_value
from dfc.lang.kinds import KINDS, default_output, output_shape
from dfc.lang.model import Step
from dfc.semantics.cedar.convolution_input import convolve_with_kernel
from dfc.semantics.cedar.elementwise import flip, normalization, remove_mean, scalar_division, threshold, transfer_function
from dfc.semantics.cedar.rate_code import ramp as cedar_ramp, rate_matrix_to_space_code, space_to_rate_step
from dfc.semantics.cedar.resize import OPENCV_METHODS, nd_linear as cedar_nd_linear, resize as cedar_resize
from dfc.semantics.cedar.slicing import matrix_slice
from dfc.semantics.cedar.sources import box_input
from dfc.semantics.cedar.templates import template_of
from dfc.semantics.cedar.utilities import norm, switch as cedar_switch
from dfc.semantics.convolution import reference_convolve
from dfc.semantics.kernels import centre_value, kernel_terms
from dfc.semantics.noise import NoiseSource, seeds_for
from dfc.semantics.sigmoid import sigmoid


def convolve(x: np.ndarray, kernels: Sequence[Any], border: str) -> np.ndarray:
    """Sum over kernels of the convolution of x (B, *shape); a 0-D x keeps the kernel's centre value."""
    shape = x.shape[1:]
    if not shape:
        return x * sum(centre_value(kernel_terms(k, (), border), border) for k in kernels)
    total = np.zeros_like(x)
    for kernel in kernels:
        total = total + reference_convolve(x, kernel_terms(kernel, shape, border), border).astype(x.dtype)
    return total


def project(x: np.ndarray, mapping: Sequence[Any], compression: str, out_shape: tuple[int, ...]) -> np.ndarray:
    """Reduce dropped dimensions, move kept ones to their output dimension, copy along new ones."""
    reduce = {"sum": np.sum, "mean": np.mean, "max": np.max, "min": np.min}[compression]
    dropped = tuple(i + 1 for i, m in enumerate(mapping) if m == "drop")
    y = reduce(x, axis=dropped) if dropped else x
    kept = [m for m in mapping if m != "drop"]
    out = np.zeros((x.shape[0],) + out_shape, dtype=x.dtype)
    for index in np.ndindex(*out_shape):
        source = tuple(index[m] for m in kept)
        out[(slice(None),) + index] = y[(slice(None),) + source]
    return out


def resize(x: np.ndarray, shape: tuple[int, ...], method: str) -> np.ndarray:
    """Resample each axis with cell centres aligned (linear interpolation or nearest cell); cv::resize's other
    interpolations and Cedar's N-D linear mapping as dfc.semantics.cedar.resize computes them, instance by instance."""
    if method in OPENCV_METHODS:
        return np.stack([cedar_resize(v, shape, OPENCV_METHODS[method]) for v in x]).astype(x.dtype)
    if method == "cedar_nd_linear":
        return np.stack([cedar_nd_linear(v, shape) for v in x]).astype(x.dtype)
    y = x
    for axis, n_out in enumerate(shape):
        n_in = y.shape[axis + 1]
        positions = (np.arange(n_out) + 0.5) * n_in / n_out - 0.5
        if method == "nearest":
            index = np.clip(np.floor(positions + 0.5).astype(int), 0, n_in - 1)
            y = np.take(y, index, axis=axis + 1)
        else:
            y = np.apply_along_axis(lambda row: np.interp(positions, np.arange(n_in), row), axis + 1, y)
    return y


def gauss_input(spec: Any) -> np.ndarray:
    shape = tuple(spec.shape)
    out = np.full(shape, float(spec.amplitude))
    for axis, n in enumerate(shape):
        c = spec.center[axis if len(spec.center) > 1 else 0]
        s = spec.sigma[axis if len(spec.sigma) > 1 else 0]
        cyc = spec.cyclic[axis if len(spec.cyclic) > 1 else 0]
        d = np.arange(n) - c
        if cyc:
            d = np.minimum(np.abs(d), n - np.abs(d))
        g = np.exp(-(d**2) / (2 * s**2))
        if spec.normalize:
            g = g / g.sum()
        out = out * g.reshape([n if a == axis else 1 for a in range(len(shape))])
    return out


NORMS = {"l1": "L1Norm", "l2": "L2Norm", "inf": "InfinityNorm"}


def normalize(x: np.ndarray, norm: str, along: Optional[int]) -> np.ndarray:
    """x / ||x|| over every cell, or each line along ``along`` by its own norm; a zero norm counts as 1."""
    if along is None or x.ndim == 1:
        return normalization(x, NORMS[norm])
    lines = np.moveaxis(x, along, -1)
    out = np.stack([normalization(line, NORMS[norm]) for line in lines.reshape(-1, lines.shape[-1])]).reshape(lines.shape)
    return np.moveaxis(out, -1, along)


def _squeezed(x: np.ndarray, squeeze: bool) -> np.ndarray:
    return np.squeeze(x, axis=tuple(d for d, n in enumerate(x.shape) if n == 1)) if squeeze else x


CEDAR_STEPS = {  # one instance (no batch axis) of each Cedar step kind, through dfc.semantics.cedar
    "matrix_slice": lambda x, spec: _squeezed(matrix_slice(x, spec.lower, spec.upper, spec.anchor.capitalize()), spec.squeeze),
    "threshold": lambda x, spec: threshold(x, spec.lower or 0.0, spec.upper or 0.0, spec.lower is not None, spec.upper is not None),
    "normalization": lambda x, spec: normalize(x, spec.norm, spec.along),
    "remove_mean": lambda x, spec: remove_mean(x),
    "norm": lambda x, spec: norm(x),
    "sine": lambda x, spec: spec.factor * np.sin(x),
}


class ReferenceInterpreter:
    """Steps a network element by element. Same interface as ``CompiledArchitecture``."""

    live_views = False
    """``read()`` may return a new array after each step: read again to see the next state."""

    def __init__(self, network: Network, dtype: Any = None, batch: int = 1, seed: Optional[int] = None, seeds: Optional[Sequence[int]] = None, noise: str = "philox"):
        self.network = network
        self.batch = batch
        self.dtype = np.dtype(dtype or network.architecture.dtype)
        self.noise_method = noise
        self.noise = NoiseSource(seeds_for(network.architecture.seed if seed is None else seed, batch, seeds), self.dtype, noise)
        self.adders = {}
        for node in network.nodes.values():
            if node.kind == "field" and node.spec.noise.strength > 0:
                scale = node.spec.noise.strength / np.sqrt(network.dt_ms)
                self.adders[node.id] = self.noise.adder(node.id, node.shape, scale)
        self.ports = {n.id: n for n in network.nodes.values() if n.kind == "input_port" and n.element is not None and not n.element.module}
        self.state: dict[str, np.ndarray] = {}
        self.port_values: dict[str, np.ndarray] = {}
        self.values: dict[tuple[str, str], np.ndarray] = {}
        self.step_index = 0
        self.reset()

    def _zeros(self, shape: tuple[int, ...]) -> np.ndarray:
        return np.zeros((self.batch,) + tuple(shape), self.dtype)

    def reset(self, seeds: Optional[Sequence[int]] = None) -> None:
        for node in self.network.nodes.values():
            for output in _state_outputs(node):
                shape = output_shape(node.kind, node.spec, node.shape, output)
                self.state[node.id] = self._zeros(shape) + np.asarray(initial_value(node), dtype=self.dtype)
        for pid, node in self.ports.items():
            self.port_values[pid] = self._zeros(node.shape) + node.spec.default
        self.noise.reseed(seeds if seeds is not None else self.noise.seeds)
        self.step_index = 0
        self.values = {(n.id, "input"): self._zeros(n.shape) for n in self.network.nodes.values() if n.kind == "field"}
        self._outputs()

    @property
    def input_ports(self) -> Mapping[str, Node]:
        return self.ports

    def set_input(self, port: str, value: Any) -> None:
        if port not in self.ports:
            raise KeyError(f"`{port}` is not a top-level input port")
        self.port_values[port][...] = value

    def read(self, element: str, output: Optional[str] = None) -> np.ndarray:
        node = self.network.nodes[element]
        if output is None:
            output = default_output(node.kind)
        if output in _state_outputs(node):
            return self.state[element]
        return self.values[(element, output)]

    # ------------------------------------------------------------------------------------------
    def _slot(self, node: Node, slot: str, shape: Optional[tuple[int, ...]] = None) -> Optional[np.ndarray]:
        """Sum of a slot's inputs, broadcast to ``shape`` (0-D inputs go to every cell); None when
        nothing is connected."""
        signals = node.inputs.get(slot, [])
        if not signals:
            return None
        total = None
        for sig in signals:
            value = self.values[(sig.node, sig.output)]
            total = value if total is None else _broadcast_add(total, value)
        if shape is not None:
            total = _expand(total, shape) + self._zeros(shape)
        return total

    def _outputs(self) -> None:
        for node in self.network.nodes.values():
            if node.kind == "field":
                u = self.state[node.id]
                self.values[(node.id, "activation")] = u.copy()
                self.values[(node.id, "sigmoid")] = sigmoid(node.spec.sigmoid, u)
            elif "activation" in _state_outputs(node):  # a memory trace, slow boost or boost ramp
                self.values[(node.id, "activation")] = self.state[node.id].copy()

    def _flow(self, node: Node, first: bool) -> None:
        kind = node.kind
        if kind == "gauss_input":
            self.values[(node.id, "output")] = self._zeros(node.shape) + gauss_input(node.spec)
            return
        if kind == "box_input":  # Cedar's BoxInput
            self.values[(node.id, "output")] = self._zeros(node.shape) + box_input(node.shape, node.spec.amplitude, node.spec.reference, **node.spec.box())
            return
        if kind == "const_vector":  # Cedar's ConstVector
            self.values[(node.id, "output")] = self._zeros(node.shape) + np.asarray(node.spec.values)
            return
        if kind == "rate_to_space_code":  # Cedar's RateMatrixToSpaceCode, instance by instance
            spec, x, values = node.spec, self._slot(node, "input"), self._slot(node, "values", node.shape[:-1])
            if x is None:
                self.values[(node.id, "output")] = self._zeros(node.shape)
                return
            self.values[(node.id, "output")] = np.stack(
                [rate_matrix_to_space_code(x[b], spec.lower, spec.upper, spec.bins, None if values is None else values[b]) for b in range(self.batch)]
            ).astype(self.dtype)
            return
        if kind == "scalars_to_vector":  # Cedar's ScalarsToVector
            value = self._zeros(node.shape)
            for slot in node.inputs:
                entry = self._slot(node, slot)
                if entry is not None:
                    value[(slice(None), int(slot.rsplit("_", 1)[1])) if node.shape else slice(None)] = entry
            self.values[(node.id, "output")] = value
            return
        if kind == "spatial_template":  # Cedar's SpatialTemplate
            self.values[(node.id, "output")] = self._zeros(node.shape) + template_of(node.spec)  # either variant
            return
        if kind == "input_port" and node.id in self.ports:
            self.values[(node.id, "output")] = self.port_values[node.id].copy()
            return
        if kind == "boost":
            switch = self._slot(node, "switch")
            on = (switch > node.spec.switch_threshold).astype(self.dtype) if switch is not None else float(node.spec.active)
            self.values[(node.id, "output")] = self._zeros(node.shape) + _expand(on * node.spec.amplitude, node.shape)
            return
        if kind == "switch":  # Cedar's Switch: g a + (1 - g) b, per instance
            a, b, g = (self._slot(node, slot, shape) for slot, shape in (("input", node.shape), ("other", node.shape), ("factor", ())))
            zero = self._zeros(node.shape)
            self.values[(node.id, "output")] = np.stack([
                cedar_switch(zero[i] if a is None else a[i], zero[i] if b is None else b[i], 0.0 if g is None else float(g[i]), node.spec.binary)
                for i in range(self.batch)]).astype(self.dtype)
            return
        if kind == "hebbian":
            W = self.state[node.id]
            pre_shape, post_shape = tuple(node.spec.pre_shape), tuple(node.spec.post_shape)
            pre, post = self._slot(node, "pre"), self._slot(node, "post")
            n, p = int(np.prod(pre_shape)), int(np.prod(post_shape))
            Wf = W.reshape(self.batch, n, p)
            post_v = self._zeros(post_shape) if post is None else post + self._zeros(post_shape)
            pre_v = self._zeros(pre_shape) if pre is None else pre + self._zeros(pre_shape)
            self.values[(node.id, "to_pre")] = np.einsum("bip,bp->bi", Wf, post_v.reshape(self.batch, p)).reshape((self.batch,) + pre_shape)
            self.values[(node.id, "to_post")] = np.einsum("bi,bip->bp", pre_v.reshape(self.batch, n), Wf).reshape((self.batch,) + post_shape)
            return
        x = self._slot(node, "input", node.shape if kind in ("input_port", "output_port", "sum") else None)
        if x is None:
            value = self._zeros(node.shape) + (getattr(node.spec, "default", 0.0) if kind == "input_port" else 0.0)
        elif kind in ("input_port", "output_port", "sum"):
            value = x + self._zeros(node.shape)
        elif kind == "product":
            value = self._zeros(node.shape) + 1.0
            for sig in node.inputs["input"]:
                value = value * _expand(self.values[(sig.node, sig.output)], node.shape)
        else:
            spec = node.spec
            op = spec.op if isinstance(spec, Step) else kind
            if op == "gain":
                value = x * (spec.gain if isinstance(spec, Step) else spec.factor)
            elif op in ("kernel", "convolution"):
                kernels = spec.kernels if isinstance(spec, Step) else spec.kernel
                value = convolve(x, kernels, spec.border)
            elif op == "projection":
                proj = spec.projection if isinstance(spec, Step) else spec
                value = project(x, proj.mapping, proj.compression, node.shape)
            elif op == "resize":
                value = resize(x, node.shape, spec.method)
            elif op == "transfer_function":  # Cedar's TransferFunction, cell by cell
                value = transfer_function(x, spec.sigmoid).astype(self.dtype)
            elif op == "flip":  # Cedar's Flip, instance by instance
                flags = list(spec.flipped) * (len(node.shape) if len(spec.flipped) == 1 else 1)
                value = np.stack([flip(x[b], flags) for b in range(x.shape[0])]).astype(self.dtype)
            elif op == "scalar_division":  # Cedar's ScalarDivision
                d = self._slot(node, "divisor")
                value = np.stack([scalar_division(x[b], 0.0 if d is None else float(d[b]), spec.treat_zero, spec.replacement) for b in range(x.shape[0])]).astype(self.dtype)
            elif op == "kernel_convolution":  # Cedar's Convolution by its `kernel` input
                k = self._slot(node, "kernel", tuple(spec.kernel_shape))
                value = self._zeros(node.shape) if k is None else np.stack([convolve_with_kernel(x[b], k[b], spec.border, spec.alternate_even_centre) for b in range(x.shape[0])]).astype(self.dtype)
            elif op in CEDAR_STEPS:  # Cedar's MatrixSlice, Threshold, Normalization, RemoveMean, Norm, SinusDynamics
                value = np.stack([CEDAR_STEPS[op](x[b], spec) for b in range(x.shape[0])]).astype(self.dtype)
            else:  # pragma: no cover
                raise AssertionError(op)
        if node.starts_silent and first:
            value = np.zeros_like(value)
        self.values[(node.id, "output")] = value

    def refresh_outputs(self) -> None:
        """Recompute the fields' outputs f(u) after writing a state directly."""
        self._outputs()

    def step(self) -> None:
        first = self.step_index == 0
        if first:
            self._outputs()
        for nid in self.network.order:
            self._flow(self.network.nodes[nid], first)
        dt = self.network.dt_ms
        updates: dict[str, np.ndarray] = {}
        for node in self.network.nodes.values():
            spec = node.spec
            if node.kind == "field":
                u = self.state[node.id]
                f = self.values[(node.id, "sigmoid")]
                lateral = convolve(f, spec.lateral, spec.border) if spec.lateral else 0.0
                cells = tuple(range(1, f.ndim))
                global_ = spec.global_inhibition * (f.sum(axis=cells, keepdims=True) if cells else f)
                inputs = self._slot(node, "input", node.shape)
                noise = self._zeros(node.shape)
                if node.id in self.adders:
                    self.adders[node.id](noise)
                    if spec.noise.kernel is not None:
                        noise = convolve(noise, [spec.noise.kernel], spec.border)
                drive = spec.resting_level + lateral + global_ + (0.0 if inputs is None else inputs) + noise
                self.values[(node.id, "input")] = drive + self._zeros(node.shape)  # the `input` probe: h + every input
                updates[node.id] = u + dt / spec.tau * (-u + drive)
            elif node.kind == "memory_trace":
                v = self.state[node.id]
                s = self._slot(node, "input", node.shape)
                s = self._zeros(node.shape) if s is None else s
                fs = sigmoid(spec.sigmoid, s)
                target = fs if spec.build_target == "sigmoid" else s
                dv = (target - v) * fs / spec.tau_build - v * (1.0 - fs) / spec.tau_decay
                gate = self._slot(node, "gate")
                a = 1.0 if gate is None else _expand(gate, node.shape)
                if gate is not None and spec.gate_threshold is not None:
                    a = a * (a > spec.gate_threshold)
                updates[node.id] = v + dt * a * dv
            elif node.kind == "slow_boost":
                v = self.state[node.id]
                a = self._slot(node, "active", node.shape)
                t = self._slot(node, "threshold", node.shape)
                a = 0.0 if a is None else a
                t = 0.0 if t is None else t
                updates[node.id] = v + dt * (a * (a - v) * a / spec.tau_build + t * (-v * (1.0 - a)) / spec.tau_decay)
            elif node.kind == "iterative_boost":
                b = self.state[node.id]
                ready = self._slot(node, "ready", node.shape)
                stop = self._slot(node, "stop", node.shape)
                ramp = np.minimum(b + spec.rate * dt, spec.limit)
                held = np.where(stop > spec.stop_threshold, b, ramp) if stop is not None else ramp
                updates[node.id] = np.where(ready > spec.ready_threshold, held, 0.0) if ready is not None else np.zeros_like(b)
            elif node.kind == "space_to_rate_code":  # Cedar's SpaceToRateCode, instance by instance
                x, a = self.state[node.id], self._slot(node, "input", (spec.size,))
                a = self._zeros((spec.size,)) if a is None else a
                positions = cedar_ramp(spec.size, spec.lower, spec.upper)
                updates[node.id] = np.array([space_to_rate_step(float(x[b]), a[b], positions, dt, spec.tau, spec.jump, spec.no_peak == "nan") for b in range(self.batch)])
            elif node.kind == "hebbian":
                W = self.state[node.id]
                pre, post, gate = self._slot(node, "pre"), self._slot(node, "post"), self._slot(node, "gate")
                if pre is None:
                    continue
                pre_shape, post_shape = tuple(spec.pre_shape), tuple(spec.post_shape)
                pre_v = pre + self._zeros(pre_shape)
                post_v = self._zeros(post_shape) if post is None else post + self._zeros(post_shape)
                r = np.ones(self.batch, self.dtype) if gate is None else gate
                coef = -spec.learning_rate * r.reshape((self.batch,) + (1,) * len(pre_shape)) * pre_v
                coef = coef.reshape(coef.shape + (1,) * len(post_shape))
                updates[node.id] = W + dt * coef * (W - post_v.reshape((self.batch,) + (1,) * len(pre_shape) + post_shape))
        for nid, value in updates.items():
            self.state[nid] = value.astype(self.dtype)
        self._outputs()  # f(u) of the new state: after a step, u and f(u) agree
        self.step_index += 1

    def run(self, steps: int) -> None:
        for _ in range(steps):
            self.step()

    def state_dict(self) -> dict[str, Any]:
        return {
            "state": {k: v.copy() for k, v in self.state.items()},
            "ports": {k: v.copy() for k, v in self.port_values.items()},
            "noise": self.noise.state(),
            "step_index": self.step_index,
            "seeds": list(self.noise.seeds),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        for k, v in state["state"].items():
            self.state[k] = np.array(v, dtype=self.dtype)
        for k, v in state["ports"].items():
            self.port_values[k][...] = v
        self.noise.reseed(state["seeds"])
        self.noise.set_state(state["noise"])
        self.step_index = int(state["step_index"])
        self._outputs()


def _state_outputs(node: Node) -> tuple[str, ...]:
    """The outputs of ``node`` that are its state (one at most per kind: a field's activation, the weights)."""
    return KINDS[node.kind].state if node.kind in KINDS else ()


def _expand(value: Any, shape: tuple[int, ...]) -> Any:
    """A (B,) value as (B, 1, ..., 1) so it broadcasts over ``shape``."""
    if isinstance(value, np.ndarray) and value.ndim == 1 and shape:
        return value.reshape((value.shape[0],) + (1,) * len(shape))
    return value


def _broadcast_add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    if a.ndim < b.ndim:
        a = a.reshape(a.shape + (1,) * (b.ndim - a.ndim))
    elif b.ndim < a.ndim:
        b = b.reshape(b.shape + (1,) * (a.ndim - b.ndim))
    return a + b
