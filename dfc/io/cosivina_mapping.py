"""Mapping COSIVINA elements to dfc elements and couplings, and checking the step order.

``Mapper`` turns each COSIVINA element into dfc element(s) and *reads* (one per input), then the reads
into couplings with numpy's broadcasting made explicit; ``dfc.io.cosivina_timing.timing`` then decides which
reads are silent on step 1 and refuses orders dfc cannot express (docs/import-cosivina.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from dfc.io.cosivina_source import Axis, CosElement, CosivinaImportError, Part, Size, custom_pattern, plain, render_parts
from dfc.io.names import NameTable

_NOISE_CHAIN = ("GaussKernel1D", "GaussKernel2D", "ScaleInput", "SumInputs")
_SUMS = {"verticalSum": (0,), "horizontalSum": (1,), "fullSum": (0, 1)}


# ----------------------------------------------------------------------------------------------
# The mapping


def dfc_shape(size: Size) -> list[int]:
    """(1, 1) -> [], (1, N) and (N, 1) -> [N], (M, N) -> [M, N]."""
    return [n for n in size if n > 1] if 1 in size else list(size)


def _dfc_axes(size: Size) -> list[int]:
    """The COSIVINA axes that are dfc dimensions."""
    return [a for a, n in enumerate(size) if n > 1] if 1 in size else [0, 1]


@dataclass
class Signal:
    """A COSIVINA component as a dfc output: element, output (None: the default), COSIVINA size."""

    element: str
    output: Optional[str]
    size: Size


@dataclass
class Read:
    """An element reading one input; becomes one coupling."""

    reader: CosElement
    target: str  # the dfc element
    source: tuple[str, str]  # (label, component) of the COSIVINA input
    ops: dict[str, Any] = field(default_factory=dict)  # kernel/border, pipeline, projection, gain
    broadcast_to: Optional[Size] = None  # numpy-broadcast the input to this size (explicit projection)
    scalar_native: bool = True  # the target broadcasts a 0-D input itself (field, sum, product)
    internal: Optional[str] = None  # a helper dfc element of the reader itself, instead of `source`
    silent: bool = False


@dataclass
class Row:
    """One line of the mapping table: COSIVINA element -> dfc element(s)."""

    label: str
    cls: str
    dfc: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


@dataclass
class Noise:
    """A noise chain up to some element: q (amplitude times gains), its kernel and border, its size."""

    gain: float
    kernel: Optional[dict[str, Any]]
    border: Optional[str]
    size: Size


class Mapper:
    """Builds the dfc elements and reads of every COSIVINA element (``run``), then the couplings."""

    def __init__(self, elements: list[CosElement]):
        self.order = elements
        self.by_label = {e.label: e for e in elements}
        self.names = NameTable()
        self.elements: dict[str, dict[str, Any]] = {}
        self.signals: dict[tuple[str, str], Signal] = {}
        self.reads: list[Read] = []
        self.rows = {e.label: Row(e.label, e.cls) for e in elements}
        self.notes: list[str] = []
        self.noise: dict[str, dict[str, Any]] = {}  # field label -> its noise keys
        self.chain: dict[str, Noise] = {}
        self.noise_targets: dict[str, list[str]] = {}  # noise element -> the fields it is the noise of
        self.silent: list[str] = []  # what is silent on step 1, for the header
        self.used = {(label, comp) for e in elements for label, comp in e.inputs}

    def run(self) -> None:
        for e in self.order:
            for label, component in e.inputs:
                self.resolve(e, label, component)
        self.plan_noise()
        for e in self.order:
            if e.label not in self.chain:
                getattr(self, f"_{e.cls}")(e)

    # -- inputs ---------------------------------------------------------------------------------
    def resolve(self, e: CosElement, label: str, component: str) -> tuple[CosElement, str]:
        source = self.by_label.get(label)
        if source is None:
            raise CosivinaImportError(f"{e.where()}: its input '{label}' is not an element of this file")
        component = component or source.components()[0]
        if component not in source.components():
            raise CosivinaImportError(f"{e.where()}: input '{label}' has no component `{component}` (it has: {', '.join(source.components())})")
        if component in ("inputSum", "kernelFFT"):
            raise CosivinaImportError(f"{e.where()}: reads `{component}` of '{label}', for which dfc has no output")
        return source, component

    def inputs(self, e: CosElement) -> list[tuple[CosElement, str]]:
        """The inputs that carry a signal: noise chains (field noise, or dropped zeros) left out."""
        return [(s, c) for s, c in (self.resolve(e, *i) for i in e.inputs) if s.label not in self.chain]

    def single_input(self, e: CosElement, size: Optional[Size] = None) -> tuple[CosElement, str]:
        inputs = self.inputs(e)
        if not inputs:
            raise CosivinaImportError(f"{e.where()}: needs an input (COSIVINA reads its first input in every step)")
        if len(inputs) > 1:
            self.rows[e.label].notes.append(f"only the first of {len(inputs)} inputs is read, as in COSIVINA")
        source, component = inputs[0]
        got = source.component_size(component)
        if size is not None and got != size:
            raise CosivinaImportError(f"{e.where()}: input '{source.label}' has size {list(got)} but the element has size {list(size)}")
        return source, component

    # -- registering ----------------------------------------------------------------------------
    def add(self, e: CosElement, spec: dict[str, Any], component: Optional[str] = None) -> str:
        """Register a dfc element for (a component of) ``e``: named after it, described as its origin."""
        extra = component is not None and component != e.components()[0]
        name = self.names.add(f"{e.label} {component}" if extra else e.label)
        self.elements[name] = spec | {"description": f"COSIVINA {e.cls} '{e.label}'" + (f", component {component}" if extra else "")}
        self.rows[e.label].dfc.append(name)
        comp = component or e.components()[0]
        self.signals[(e.label, comp)] = Signal(name, None, e.component_size(comp))
        return name

    def read(self, e: CosElement, target: str, source: CosElement, component: str, **kw: Any) -> None:
        self.reads.append(Read(e, target, (source.label, component), **kw))

    def operation(self, e: CosElement, ops: list[dict[str, Any]], source: CosElement, component: str) -> str:
        """One dfc element for operations on one input: a convolution, a gain, or a `sum` of several."""
        shape = dfc_shape(e.size())
        if len(ops) == 1 and set(ops[0]) == {"kernel", "border"}:
            name = self.add(e, {"kind": "convolution", "shape": shape, "kernel": ops[0]["kernel"], "border": ops[0]["border"]})
            self.read(e, name, source, component)
        elif len(ops) == 1 and set(ops[0]) == {"gain"}:
            name = self.add(e, {"kind": "gain", "shape": shape, "factor": ops[0]["gain"]})
            self.read(e, name, source, component)
        else:
            name = self.add(e, {"kind": "sum", "shape": shape})
            for op in ops:
                self.read(e, name, source, component, ops=op)
        return name

    # -- sources and fields ---------------------------------------------------------------------
    def _NeuralField(self, e: CosElement) -> None:
        size = e.size()
        spec: dict[str, Any] = {
            "kind": "field", "shape": dfc_shape(size), "tau": f"{plain(e.number('tau'))} ms", "resting_level": plain(e.number("h")),
            "sigmoid": {"kind": "exp", "beta": plain(e.number("beta"))},
        }
        name = self.add(e, spec | self.noise.get(e.label, {}))
        self.signals[(e.label, "activation")] = Signal(name, "activation", size)
        for source, component in self.inputs(e):
            self.read(e, name, source, component, broadcast_to=size)

    def _GaussStimulus1D(self, e: CosElement) -> None:
        size = e.size()
        if size[0] != 1 or size[1] < 2:
            raise CosivinaImportError(f"{e.where()}: a 1-D stimulus needs size [1, N] with N > 1, not {list(size)}")
        self.add(e, self._gauss_input(e, [size[1]], [e.number("position")], [e.number("sigma")], [e.flag("circular")]))

    def _GaussStimulus2D(self, e: CosElement) -> None:
        size = e.size()
        if min(size) < 2:
            raise CosivinaImportError(f"{e.where()}: a 2-D stimulus needs both sizes > 1, not {list(size)}")
        letters = ("Y", "X")
        self.add(e, self._gauss_input(e, list(size), [e.number(f"position{a}") for a in letters], [e.number(f"sigma{a}") for a in letters], [e.flag(f"circular{a}") for a in letters]))

    def _gauss_input(self, e: CosElement, shape: list[int], positions: list[float], sigmas: list[float], cyclic: list[bool]) -> dict[str, Any]:
        centre = [(p - 1) % n if wrap and not 0 <= p - 1 < n else p - 1 for n, p, wrap in zip(shape, positions, cyclic)]  # 1-based in COSIVINA
        if 0 in sigmas:
            self.rows[e.label].notes.append("sigma 0 (one cell) written as sigma 0.001: exact at an integer position")
        sigmas = [s if s > 0 else 0.001 for s in sigmas]
        spec: dict[str, Any] = {
            "kind": "gauss_input", "shape": shape, "center": plain(centre if len(centre) > 1 else centre[0]),
            "sigma": plain(sigmas if len(set(sigmas)) > 1 else sigmas[0]), "amplitude": plain(e.number("amplitude")),
            "cyclic": cyclic if len(set(cyclic)) > 1 else cyclic[0],
        }
        return spec | ({"normalize": True} if e.flag("normalized") else {})

    def _BoostStimulus(self, e: CosElement) -> None:
        self.add(e, {"kind": "boost", "shape": [], "amplitude": plain(e.number("amplitude"))})

    def _CustomStimulus(self, e: CosElement) -> None:
        shape = dfc_shape(e.size())
        values = custom_pattern(e).reshape(shape)
        if np.all(values == values.flat[0]):
            self.add(e, {"kind": "boost", "shape": shape, "amplitude": plain(values.flat[0])})
            return
        impulse = self.names.add(f"{e.label} impulse")
        self.elements[impulse] = {"kind": "gauss_input", "shape": shape, "center": [0] * len(shape), "sigma": 0.001, "description": f"unit impulse at cell 0, for '{e.label}'"}
        self.rows[e.label].dfc.append(impulse)
        kernel = np.zeros([2 * n - 1 for n in shape])
        kernel[tuple(slice(n - 1, None) for n in shape)] = values  # offsets 0..n-1 hold the pattern
        name = self.add(e, {"kind": "convolution", "shape": shape, "kernel": [{"kind": "array", "values": plain(kernel)}]})
        self.reads.append(Read(e, name, (e.label, ""), internal=impulse))
        self.rows[e.label].notes.append("pattern written as an array kernel applied to a unit impulse (exact)")

    # -- kernels --------------------------------------------------------------------------------
    def _kernel(self, e: CosElement, parts: list[Part], cutoff: float, global_amplitude: float = 0.0) -> None:
        size = e.size()
        source, component = self.single_input(e, size)
        ops = render_parts(parts, cutoff)
        if global_amplitude:
            ndim = len(dfc_shape(size))
            ops.append({"projection": {"mapping": ["drop"] * ndim}, "gain": plain(global_amplitude)} if ndim else {"gain": plain(global_amplitude)})
        self.operation(e, ops, source, component)
        for extra in e.components()[1:]:
            if (e.label, extra) in self.used:
                self._sum_of(e, extra, source, component)

    def _axes_1d(self, e: CosElement, sigma: float, r: int) -> list[Axis]:
        """A 1-D kernel convolves along the columns of every row; rows of a (M, N) input stay apart."""
        rows, n = e.size()
        return ([Axis(0.0, 0, rows, True)] if rows > 1 else []) + ([Axis(sigma, r, n, e.flag("circular"))] if n > 1 else [])

    def _parts_of(self, e: CosElement) -> list[Part]:
        """The Gaussian parts of a kernel element, with COSIVINA's ranges (a part of amplitude 0 has none)."""
        cutoff, normalized = e.number("cutoffFactor"), e.flag("normalized")
        if e.cls == "GaussKernel1D":
            a, sigma = e.number("amplitude"), e.number("sigma")
            return [Part(a, self._axes_1d(e, sigma, math.ceil((a != 0) * sigma * cutoff)), normalized)]
        if e.cls.endswith("1D"):  # MexicanHatKernel1D, LateralInteractions1D: one range for both parts
            amps = {"Exc": e.number("amplitudeExc"), "Inh": -e.number("amplitudeInh")}
            sigmas = {k: e.number(f"sigma{k}") for k in amps}
            r = math.ceil(max((amps[k] != 0) * sigmas[k] for k in amps) * cutoff)
            parts = [Part(amps[k], self._axes_1d(e, sigmas[k], r), normalized) for k in amps]
        else:  # 2-D: every part and axis has its own range
            pairs = [("", e.number("amplitude"))] if e.cls == "GaussKernel2D" else [("Exc", e.number("amplitudeExc")), ("Inh", -e.number("amplitudeInh"))]
            parts = []
            for prefix, a in pairs:
                axes = [Axis(e.number(f"sigma{prefix}{y}"), math.ceil((a != 0) * e.number(f"sigma{prefix}{y}") * cutoff), n, e.flag(f"circular{y}")) for n, y in zip(e.size(), "YX") if n > 1]
                parts.append(Part(a, axes, normalized))
        return [p for p in parts if p.amplitude != 0] or parts[:1]

    def _GaussKernel1D(self, e: CosElement) -> None:
        self._kernel(e, self._parts_of(e), e.number("cutoffFactor"))

    _GaussKernel2D = _MexicanHatKernel1D = _MexicanHatKernel2D = _GaussKernel1D

    def _LateralInteractions1D(self, e: CosElement) -> None:
        self._kernel(e, self._parts_of(e), e.number("cutoffFactor"), e.number("amplitudeGlobal"))

    _LateralInteractions2D = _LateralInteractions1D

    def _KernelFFT(self, e: CosElement) -> None:
        long_axes = [n for n in e.size() if n > 1]
        if e.param["circular"] is not None and not all(e.numbers("circular")):
            raise CosivinaImportError(f"{e.where()}: KernelFFT convolves circularly only (COSIVINA refuses other settings)")
        sigmas = {}
        for k in ("Exc", "Inh"):
            if e.param[f"sigma{k}"] is None:
                raise CosivinaImportError(f"{e.where()}: needs `sigma{k}`")
            sigmas[k] = e.numbers(f"sigma{k}")
            if len(sigmas[k]) < len(long_axes):
                raise CosivinaImportError(f"{e.where()}: `sigma{k}` needs one value per dimension ({len(long_axes)})")
        # the FFT kernel spans the whole ring: take a limit no field size cuts short of that
        limit = float(max([math.ceil(n / s) for k in sigmas for s, n in zip(sigmas[k], long_axes) if s > 0], default=1))
        parts = []
        for k, a in (("Exc", e.number("amplitudeExc")), ("Inh", -e.number("amplitudeInh"))):
            parts.append(Part(a, [Axis(s, math.ceil(s * limit), n, True) for s, n in zip(sigmas[k], long_axes)], e.flag("normalized")))
        self._kernel(e, [p for p in parts if p.amplitude != 0] or parts[:1], limit, e.number("amplitudeGlobal"))

    # -- sums, scaling, reshaping ---------------------------------------------------------------
    def _sum_of(self, e: CosElement, component: str, source: CosElement, source_component: str) -> None:
        """A projection element summing the input over COSIVINA axes (the component's sum)."""
        in_size = source.component_size(source_component)
        mapping = _sum_mapping(in_size, _SUMS[component])
        name = self.add(e, {"kind": "projection", "shape": dfc_shape(e.component_size(component)), "mapping": mapping, "compression": "sum"}, component)
        self.read(e, name, source, source_component)

    def _SumAllDimensions(self, e: CosElement) -> None:
        source, component = self.single_input(e, e.size())
        wanted = [c for c in e.components() if (e.label, c) in self.used] or [e.components()[0]]
        for c in wanted:
            self._sum_of(e, c, source, component)

    def _SumDimension(self, e: CosElement) -> None:
        dims = sorted({int(d) for d in e.numbers("sumDimensions")})
        if dims not in ([1], [2], [1, 2]):
            raise CosivinaImportError(f"{e.where()}: `sumDimensions` must be [1], [2] or [1, 2], not {dims}")
        source, component = self.single_input(e)
        in_size, out = source.component_size(component), e.size()
        kept = [n for axis, n in enumerate(in_size) if axis + 1 not in dims]
        if math.prod(out) != math.prod(kept):
            raise CosivinaImportError(f"{e.where()}: summing input '{source.label}' {list(in_size)} over {dims} gives {math.prod(kept)} values; the size {list(out)} holds {math.prod(out)}")
        mapping = _sum_mapping(in_size, tuple(d - 1 for d in dims))
        name = self.add(e, {"kind": "projection", "shape": dfc_shape(out), "mapping": mapping, "compression": "sum"})
        amplitude = e.number("amplitude")
        self.read(e, name, source, component, ops={"gain": plain(amplitude)} if amplitude != 1 else {})

    def _ScaleInput(self, e: CosElement) -> None:
        source, component = self.single_input(e)
        name = self.add(e, {"kind": "gain", "shape": dfc_shape(e.size()), "factor": plain(e.number("amplitude"))})
        self.read(e, name, source, component, broadcast_to=e.size(), scalar_native=False)

    def _SumInputs(self, e: CosElement) -> None:
        name = self.add(e, {"kind": "sum", "shape": dfc_shape(e.size())})
        for source, component in self.inputs(e):
            self.read(e, name, source, component, broadcast_to=e.size())

    def _PointwiseProduct(self, e: CosElement) -> None:
        inputs = self.inputs(e)
        if len(inputs) < 2:
            raise CosivinaImportError(f"{e.where()}: multiplies two inputs but has {len(inputs)}")
        if len(inputs) > 2:
            self.rows[e.label].notes.append(f"only the first two of {len(inputs)} inputs are multiplied, as in COSIVINA")
        name = self.add(e, {"kind": "product", "shape": dfc_shape(e.size())})
        for source, component in inputs[:2]:
            self.read(e, name, source, component, broadcast_to=e.size())

    def _Transpose(self, e: CosElement) -> None:
        out = e.size()
        source, component = self.single_input(e, (out[1], out[0]))
        shape = dfc_shape(out)
        name = self.add(e, {"kind": "projection", "shape": shape, "mapping": [1, 0] if len(shape) == 2 else list(range(len(shape)))})
        self.read(e, name, source, component)

    def _ExpandDimension2D(self, e: CosElement) -> None:
        out, dim = e.size(), int(e.number("expandDimension"))
        if dim not in (1, 2):
            raise CosivinaImportError(f"{e.where()}: `expandDimension` must be 1 or 2, not {dim}")
        source, component = self.single_input(e)
        in_size = source.component_size(component)
        along = out[1] if dim == 1 else out[0]  # the input fills this axis and is copied along the other
        if math.prod(in_size) != along or 1 not in in_size:
            raise CosivinaImportError(f"{e.where()}: input '{source.label}' {list(in_size)} must be a vector of {along} values")
        shape = dfc_shape(out)
        mapping = [] if along == 1 else [1 if dim == 1 else 0] if len(shape) == 2 else [0]
        name = self.add(e, {"kind": "projection", "shape": shape, "mapping": mapping})
        self.read(e, name, source, component)

    # -- noise ------------------------------------------------------------------------------------
    def plan_noise(self) -> None:
        """Follow every NormalNoise through kernels, gains and sums; where it reaches a field, it becomes
        that field's noise. Chains of amplitude 0 are dropped (they add exact zeros)."""
        chain = {e.label: Noise(e.number("amplitude"), None, None, e.size()) for e in self.order if e.cls == "NormalNoise"}
        parent: dict[str, str] = {}
        changed = True
        while changed:
            changed = False
            for e in self.order:
                sources = [label for label, _ in e.inputs]
                if e.label in chain or e.cls not in _NOISE_CHAIN or not any(s in chain for s in sources):
                    continue
                if len(sources) != 1:
                    raise CosivinaImportError(f"{e.where()}: mixes noise with other inputs; dfc models noise only as the noise of a field")
                chain[e.label] = self._noise_step(e, chain[sources[0]])
                parent[e.label] = sources[0]
                changed = True
        self.chain = chain
        readers: dict[str, list[str]] = {}
        for e in self.order:
            for label, _ in e.inputs:
                readers.setdefault(label, []).append(e.label)
                if label in chain and chain[label].gain != 0 and e.label not in chain and e.cls != "NeuralField":
                    raise CosivinaImportError(f"{e.where()}: reads noise from '{label}'; dfc models noise only as the noise of a field")
        for e in self.order:
            feeds = [label for label, _ in e.inputs if label in chain and chain[label].gain != 0] if e.cls == "NeuralField" else []
            if len(feeds) > 1:
                raise CosivinaImportError(f"{e.where()}: receives noise from {len(feeds)} inputs ({', '.join(feeds)}); dfc has one noise term per field")
            if not feeds:
                continue
            n = chain[feeds[0]]
            if n.size != e.size():
                raise CosivinaImportError(f"{e.where()}: its noise input '{feeds[0]}' has size {list(n.size)}, the field {list(e.size())}")
            noise = {"strength": plain(n.gain)} | ({"kernel": n.kernel} if n.kernel else {})
            self.noise[e.label] = {"noise": noise} | ({"border": "cyclic"} if n.border == "cyclic" else {})
            label: Optional[str] = feeds[0]
            while label is not None:
                self.noise_targets.setdefault(label, []).append(e.label)
                label = parent.get(label)
        for label, n in chain.items():
            if label not in self.noise_targets:
                self.rows[label].notes.append("dropped: amplitude 0, adds exact zeros" if n.gain == 0 else "dropped: reaches no field")
            elif len(readers.get(label, [])) > 1:
                self.notes.append(f"noise '{label}' feeds {len(readers[label])} elements; in dfc each field draws its own independent noise")

    def _noise_step(self, e: CosElement, up: Noise) -> Noise:
        if e.cls == "SumInputs":
            return Noise(up.gain, up.kernel, up.border, e.size())
        if e.cls == "ScaleInput":
            return Noise(up.gain * e.number("amplitude"), up.kernel, up.border, e.size())
        if e.size() != up.size:
            raise CosivinaImportError(f"{e.where()}: the noise input has size {list(up.size)} but the kernel size {list(e.size())}")
        ops = render_parts(self._parts_of(e), e.number("cutoffFactor"))
        if set(ops[0]) == {"gain"}:
            return Noise(up.gain * ops[0]["gain"], up.kernel, up.border, up.size)
        if up.kernel is not None or len(ops) != 1 or "kernel" not in ops[0] or len(ops[0]["kernel"]) != 1:
            raise CosivinaImportError(f"{e.where()}: dfc field noise has one kernel with one border; this noise chain needs more")
        return Noise(up.gain, ops[0]["kernel"][0], ops[0]["border"], up.size)

    # -- couplings ----------------------------------------------------------------------------------
    def couplings(self) -> list[dict[str, Any]]:
        """One coupling per read, broadcasting made explicit. A step-1 silence sits on the element when
        every read of it is silent, else on the coupling. Two forms avoid what dfc would ignore (see
        docs/import-cosivina.md): a silent `sum` element is written as silent inputs (a sum of zeros is
        zero), and a silent coupling without a step gets the step `gain: 1`."""
        readers: dict[str, list[Read]] = {}
        for r in self.reads:
            readers.setdefault(self.signal(r).element, []).append(r)
        quiet_sums = set()
        for element, reads in readers.items():
            if all(r.silent for r in reads):
                for r in reads:
                    r.silent = False
                if self.elements[element]["kind"] == "sum":
                    for r in self.reads:
                        r.silent = r.silent or r.target == element
                    quiet_sums.add(element)
                    self.silent.append(f"{element} (written on its input couplings)")
                else:
                    self.elements[element]["starts_silent"] = True
                    self.silent.append(element)
        out = []
        for r in self.reads:
            sig = self.signal(r)
            coupling: dict[str, Any] = {"from": sig.element, "to": r.target}
            if sig.output:
                coupling["output"] = sig.output
            coupling.update(r.ops)
            if r.broadcast_to is not None:
                projection = _broadcast(sig.size, r.broadcast_to, r.scalar_native, f"{r.reader.where()}: input '{r.source[0]}'")
                if projection:
                    coupling["projection"] = projection
            if r.silent and r.target not in quiet_sums:
                self.silent.append(f"{sig.element} -> {r.target}")
            if self.elements[r.target]["kind"] == "product" and (r.silent or "projection" in coupling):
                out.extend(self._product_input(r, coupling))
                continue
            if r.silent:
                if not any(k in coupling for k in ("kernel", "projection", "gain", "pipeline")):
                    coupling["gain"] = 1
                coupling["starts_silent"] = True
            out.append(coupling)
        return out

    def _product_input(self, r: Read, coupling: dict[str, Any]) -> list[dict[str, Any]]:
        """A `product` must not receive a coupling with a step (the compiler mishandles it, see
        docs/import-cosivina.md): the projection or the silence goes into a helper element."""
        projection = coupling.pop("projection", None)
        spec: dict[str, Any] = {"kind": "projection", "shape": projection["shape"], "mapping": projection["mapping"]} if projection else {"kind": "gain", "factor": 1}
        helper = self.names.add(f"{r.target} input")
        self.elements[helper] = spec | {"description": f"input of {r.target} from {coupling['from']}"} | ({"starts_silent": True} if r.silent else {})
        self.rows[r.reader.label].dfc.append(helper)
        return [coupling | {"to": helper}, {"from": helper, "to": r.target}]

    def signal(self, r: Read) -> Signal:
        if r.internal is not None:
            return Signal(r.internal, None, r.reader.size())
        return self.signals[r.source]


def _sum_mapping(in_size: Size, axes: tuple[int, ...]) -> list[Any]:
    """The projection mapping (over the input's dfc dimensions) that sums the given COSIVINA axes."""
    mapping: list[Any] = []
    for axis in _dfc_axes(in_size):
        mapping.append("drop" if axis in axes else sum(1 for m in mapping if m != "drop"))
    return mapping


def _broadcast(size: Size, to: Size, scalar_native: bool, where: str) -> Optional[dict[str, Any]]:
    """numpy's broadcasting of a `size` array into a `to` array, as a dfc projection (None: not needed)."""
    if any(a not in (1, b) for a, b in zip(size, to)):
        raise CosivinaImportError(f"{where} has size {list(size)}, which does not fit size {list(to)}")
    src, dst = dfc_shape(size), dfc_shape(to)
    if src == dst or (not src and scalar_native):
        return None
    if not src:
        return {"mapping": [], "shape": dst}
    return {"mapping": [1 if size[0] == 1 else 0], "shape": dst}
