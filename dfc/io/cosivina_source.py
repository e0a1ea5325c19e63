"""The COSIVINA side of ``dfc import-cosivina``: the element classes of cosivina_python (constructor
defaults, components), reading a settings file into ``CosElement`` s, and sampling kernels exactly as
cosivina_python does (``auxiliary.computeKernelRange`` and ``gauss``), rendered as dfc kernel specs.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np

from dfc.io.jsontext import read_json
from dfc.lang.schema import MAX_CELLS

Size = tuple[int, int]


class CosivinaImportError(ValueError):
    """A COSIVINA file that cannot be imported; the message names the element and says why."""


# ----------------------------------------------------------------------------------------------
# The COSIVINA side: classes, constructor defaults, components

_DOG_1D = {"size": (1, 1), "sigmaExc": 1.0, "amplitudeExc": 0.0, "sigmaInh": 1.0, "amplitudeInh": 0.0, "circular": True, "normalized": True, "cutoffFactor": 5.0}
_DOG_2D = {
    "size": (1, 1), "sigmaExcY": 1.0, "sigmaExcX": 1.0, "amplitudeExc": 0.0, "sigmaInhY": 1.0, "sigmaInhX": 1.0,
    "amplitudeInh": 0.0, "circularY": True, "circularX": True, "normalized": True, "cutoffFactor": 5.0,
}
DEFAULTS: dict[str, dict[str, Any]] = {
    "NeuralField": {"size": (1, 1), "tau": 10.0, "h": -5.0, "beta": 4.0},
    "GaussStimulus1D": {"size": (1, 1), "sigma": 1.0, "amplitude": 0.0, "position": 1.0, "circular": True, "normalized": False},
    "GaussStimulus2D": {
        "size": (1, 1), "sigmaY": 1.0, "sigmaX": 1.0, "amplitude": 0.0, "positionY": 1.0, "positionX": 1.0,
        "circularY": True, "circularX": True, "normalized": False,
    },
    "BoostStimulus": {"amplitude": 0.0},
    "CustomStimulus": {"stimulusPattern": None},
    "NormalNoise": {"size": (1, 1), "amplitude": 0.0},
    "GaussKernel1D": {"size": (1, 1), "sigma": 1.0, "amplitude": 0.0, "circular": True, "normalized": True, "cutoffFactor": 5.0},
    "GaussKernel2D": {
        "size": (1, 1), "sigmaY": 1.0, "sigmaX": 1.0, "amplitude": 0.0, "circularY": True, "circularX": True,
        "normalized": True, "cutoffFactor": 5.0,
    },
    "MexicanHatKernel1D": _DOG_1D,
    "MexicanHatKernel2D": _DOG_2D,
    "LateralInteractions1D": {**_DOG_1D, "amplitudeGlobal": 0.0},
    "LateralInteractions2D": {**_DOG_2D, "amplitudeGlobal": 0.0},
    "KernelFFT": {
        "size": (1, 1), "sigmaExc": None, "amplitudeExc": 0.0, "sigmaInh": None, "amplitudeInh": 0.0,
        "amplitudeGlobal": 0.0, "circular": None, "normalized": True, "paddingFactor": 5.0,
    },
    "ScaleInput": {"size": (1, 1), "amplitude": 0.0},
    "SumInputs": {"size": (1, 1)},
    "SumDimension": {"sumDimensions": [1], "size": (1, 1), "amplitude": 1.0, "dimensionOrder": [1, 2]},
    "SumAllDimensions": {"size": (1, 1)},
    "ExpandDimension2D": {"expandDimension": 1, "size": (1, 1)},
    "Transpose": {"size": (1, 1)},
    "PointwiseProduct": {"size": (1, 1)},
}
"""cosivina_python's element classes with their constructor defaults (for parameters a file omits)."""

_COMPONENTS = {
    "NeuralField": ("output", "activation", "inputSum"),
    "SumAllDimensions": ("fullSum", "verticalSum", "horizontalSum"),
    "LateralInteractions1D": ("output", "fullSum"),
    "LateralInteractions2D": ("output", "verticalSum", "horizontalSum", "fullSum"),
    "KernelFFT": ("output", "kernelFFT"),
}
"""Components per class; the first is the default output. Other classes have only `output`."""

SOURCES = ("GaussStimulus1D", "GaussStimulus2D", "BoostStimulus", "CustomStimulus")


@dataclass
class CosElement:
    """One element of the JSON, its parameters completed from the class defaults."""

    index: int
    label: str
    cls: str
    param: dict[str, Any]
    inputs: list[tuple[str, str]]  # (label, component) as written

    def where(self) -> str:
        return f"element '{self.label}' ({self.cls}, #{self.index + 1})"

    def components(self) -> tuple[str, ...]:
        return _COMPONENTS.get(self.cls, ("output",))

    def number(self, name: str) -> float:
        return _number(self.param[name], f"{self.where()}: `{name}`")

    def numbers(self, name: str) -> list[float]:
        value = self.param[name]
        flat = np.asarray(value, dtype=object).ravel().tolist() if isinstance(value, list) else [value]
        return [_number(v, f"{self.where()}: `{name}`") for v in flat]

    def flag(self, name: str) -> bool:
        return bool(self.number(name))

    def size(self) -> Size:
        if self.cls == "BoostStimulus":
            return (1, 1)
        if self.cls == "CustomStimulus":
            return custom_pattern(self).shape  # type: ignore[return-value]
        value = self.param.get("size")
        if isinstance(value, list) and len(value) == 1 and isinstance(value[0], list):
            value = value[0]
        ok = isinstance(value, (list, tuple)) and len(value) == 2
        if not ok or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and v >= 1 and float(v).is_integer() for v in value):
            raise CosivinaImportError(f"{self.where()}: `size` must be two positive integers [rows, columns], not {json.dumps(value)}")
        if value[0] * value[1] > MAX_CELLS:
            raise CosivinaImportError(f"{self.where()}: `size` {json.dumps(value)} holds more than dfc's limit of {MAX_CELLS:,} cells per element")
        return int(value[0]), int(value[1])

    def component_size(self, component: str) -> Size:
        size = self.size()
        if component == "fullSum":
            return (1, 1)
        return {"verticalSum": (1, size[1]), "horizontalSum": (1, size[0])}.get(component, size)


def _number(value: Any, what: str) -> float:
    while isinstance(value, list) and len(value) == 1:
        value = value[0]
    if isinstance(value, bool):
        return float(value)
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CosivinaImportError(f"{what} must be a finite number, not {json.dumps(value)}")
    return float(value)


def custom_pattern(e: CosElement) -> np.ndarray:
    pattern = e.param.get("stimulusPattern")
    if pattern is None:
        raise CosivinaImportError(f"{e.where()}: the file has no `stimulusPattern` (cosivina_python saves only the size of a CustomStimulus)")
    try:
        values = np.array(pattern, dtype=float)
    except (TypeError, ValueError):
        raise CosivinaImportError(f"{e.where()}: `stimulusPattern` must be a numeric array") from None
    values = values.reshape(1, -1) if values.ndim == 1 else values
    if values.ndim != 2 or values.size == 0 or not np.all(np.isfinite(values)):
        raise CosivinaImportError(f"{e.where()}: `stimulusPattern` must be a non-empty 1-D or 2-D array of finite numbers")
    return values


def read_simulator(path: Path) -> tuple[float, float, list[CosElement]]:
    """(deltaT, tZero, elements) of a COSIVINA JSON file; every structural problem is an error."""
    document = read_json(Path(path), CosivinaImportError)
    sim = document.get("simulator") if isinstance(document, dict) else None
    if not isinstance(sim, dict):
        raise CosivinaImportError(f"{path}: no `simulator` object at the top level (is this a COSIVINA settings file?)")
    delta_t = _number(sim.get("deltaT", 1.0), "simulator `deltaT`")
    t_zero = _number(sim.get("tZero", 0.0), "simulator `tZero`")
    if delta_t <= 0:
        raise CosivinaImportError(f"simulator `deltaT` must be positive, not {delta_t:g}")
    raw = sim.get("elements")
    raw = [raw] if isinstance(raw, dict) else raw
    if not isinstance(raw, list):
        raise CosivinaImportError(f"{path}: `simulator.elements` must be a list of elements")
    if sim.get("nElements") is not None and sim["nElements"] != len(raw):
        raise CosivinaImportError(f"{path}: `nElements` says {sim['nElements']} elements but {len(raw)} are listed (truncated file?)")
    elements = [_read_element(index, item) for index, item in enumerate(raw)]
    seen: dict[str, CosElement] = {}
    for e in elements:
        if e.label in seen:
            raise CosivinaImportError(f"{e.where()}: the label is already used by element #{seen[e.label].index + 1}")
        seen[e.label] = e
    return delta_t, t_zero, elements


def _read_element(index: int, item: Any) -> CosElement:
    if not isinstance(item, dict) or not isinstance(item.get("label"), str) or not item["label"]:
        raise CosivinaImportError(f"element #{index + 1}: needs a non-empty `label`")
    label, cls = item["label"], item.get("class")
    if not isinstance(cls, str) or cls not in DEFAULTS:
        raise CosivinaImportError(f"element '{label}' (#{index + 1}): unknown COSIVINA class {json.dumps(cls)}; supported: {', '.join(sorted(DEFAULTS))}")
    given = item.get("param") or {}
    if not isinstance(given, dict):
        raise CosivinaImportError(f"element '{label}' ({cls}): `param` must be an object")
    raw_inputs = item.get("input") or []
    if not isinstance(raw_inputs, (dict, list)):
        raise CosivinaImportError(f"element '{label}' ({cls}): `input` must be a list of {{\"label\": ..., \"component\": ...}} objects, not {json.dumps(raw_inputs)}")
    inputs = []
    for spec in [raw_inputs] if isinstance(raw_inputs, dict) else raw_inputs:
        if not isinstance(spec, dict) or not isinstance(spec.get("label"), str):
            raise CosivinaImportError(f"element '{label}' ({cls}): every input needs a `label`")
        component = spec.get("component") or ""
        if not isinstance(component, str):
            raise CosivinaImportError(f"element '{label}' ({cls}): the `component` of input '{spec['label']}' must be a name such as \"output\", not {json.dumps(component)}")
        inputs.append((spec["label"], component))
    return CosElement(index, label, cls, {**DEFAULTS[cls], **given}, inputs)


# ----------------------------------------------------------------------------------------------
# Kernels, sampled as cosivina_python samples them (auxiliary.computeKernelRange and gauss)


def kernel_range(sigma: float, cutoff: float, n: int, circular: bool) -> tuple[int, int]:
    """COSIVINA's half-ranges (right, left): the kernel covers offsets -left .. right on n cells."""
    r = math.ceil(sigma * cutoff)
    if circular:
        half = (n - 1) / 2
        return min(r, math.floor(half)), min(r, math.ceil(half))
    r = min(r, n - 1)
    return r, r


def gauss_taps(offsets: np.ndarray, sigma: float, normalized: bool) -> np.ndarray:
    """exp(-x^2 / (2 sigma^2)) at integer offsets (a unit impulse for sigma 0), optionally summing to 1."""
    g = (offsets == 0).astype(float) if sigma == 0 else np.exp(-(offsets.astype(float) ** 2) / (2 * sigma**2))
    return g / g.sum() if normalized and g.any() else g


@dataclass
class Axis:
    """One dfc axis of a kernel part: width sigma, uncapped half-range r (0: no convolution), n cells."""

    sigma: float
    r: int
    n: int
    circular: bool

    def taps(self, normalized: bool) -> np.ndarray:
        right, left = kernel_range(1.0, self.r, self.n, self.circular)
        return gauss_taps(np.arange(-left, right + 1), self.sigma, normalized)


@dataclass
class Part:
    """One separable Gaussian part of a COSIVINA kernel: amplitude times the product of the axes' taps."""

    amplitude: float
    axes: list[Axis]
    normalized: bool


def _limit_for(axes: list[Axis], cutoff: float) -> Optional[float]:
    """A gauss ``limit`` with ceil(sigma * limit) == r on every axis (dfc's cosivina rule), or None."""
    candidates = [cutoff] + ([axes[0].r / axes[0].sigma] if len(axes) == 1 else [])
    for limit in candidates:
        for _ in range(4):
            got = [math.ceil(a.sigma * limit) for a in axes]
            if got == [a.r for a in axes]:
                return limit
            if len(axes) != 1:
                break
            limit = math.nextafter(limit, 0.0 if got[0] > axes[0].r else math.inf)
    return None


def render_parts(parts: list[Part], cutoff: float) -> list[dict[str, Any]]:
    """Coupling operations ({kernel, border}, {pipeline} or {gain}) whose sum is the parts' convolution.

    Parts whose convolving axes share one border go into one kernel list (gauss specs where a limit
    reproduces COSIVINA's range, exact arrays otherwise); mixed borders become a pipeline of one array
    kernel per axis, each with its own border."""
    if all(a.r == 0 for p in parts for a in p.axes):
        return [{"gain": plain(sum(p.amplitude for p in parts))}]
    grouped: dict[str, list[dict[str, Any]]] = {}
    pipelines: list[dict[str, Any]] = []
    for part in parts:
        borders = {"cyclic" if a.circular else "zero" for a in part.axes if a.r > 0} or {"zero"}
        if len(borders) == 1:
            grouped.setdefault(borders.pop(), []).append(_kernel_spec(part, cutoff))
            continue
        steps = []
        for k, axis in enumerate(part.axes):
            taps = axis.taps(part.normalized) * (part.amplitude if k == 0 else 1.0)
            shape = [1] * len(part.axes)
            shape[k] = len(taps)
            steps.append({"kernel": [{"kind": "array", "values": plain(taps.reshape(shape))}], "border": "cyclic" if axis.circular else "zero"})
        pipelines.append({"pipeline": steps})
    return [{"kernel": kernels, "border": border} for border, kernels in grouped.items()] + pipelines


def _kernel_spec(part: Part, cutoff: float) -> dict[str, Any]:
    limit = _limit_for(part.axes, cutoff) if all(a.sigma > 0 and a.r > 0 for a in part.axes) else None
    if limit is None:
        dense = np.array(part.amplitude)
        for axis in part.axes:
            dense = np.multiply.outer(dense, axis.taps(part.normalized))
        return {"kind": "array", "values": plain(dense)}
    sigma = [a.sigma for a in part.axes]
    spec: dict[str, Any] = {"kind": "gauss", "amplitude": plain(part.amplitude), "sigma": plain(sigma[0] if len(set(sigma)) == 1 else sigma), "limit": plain(limit)}
    if not part.normalized:
        spec["normalize"] = False
    spec["discretization"] = "cosivina"
    return spec


def plain(value: Any) -> Any:
    """Numbers as int when integral (readable YAML), else the exact float; arrays as nested lists."""
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    number = float(value)
    return int(number) if number.is_integer() and abs(number) < 2**53 else number


