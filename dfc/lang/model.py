"""The resolved architecture: what the language stage hands to the graph stage.

Modules are flattened: every element has a dotted path (``habituation.visual_memory``), every kernel
reference is replaced by its definition, every coupling is a ``Connection`` from a source output to a
target slot through an ordered list of ``Step`` s. Each item keeps the ``Location`` it was written at, so
later stages can report errors in the right file and line.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Optional

import numpy as np
import yaml

from dfc.lang.diagnostics import Location
from dfc.units import format_duration
from dfc.lang.schema import (
    ArchitectureFile,
    Coupling,
    ElementSpec,
    KernelSpec,
    ModuleBody,
    ProjectionOp,
)
from dfc.lang.kinds import KINDS


@dataclass(frozen=True)
class Step:
    """One operation on a coupling: a gain, a convolution with kernel(s), or a projection."""

    op: Literal["gain", "kernel", "projection"]
    gain: float = 1.0
    kernels: tuple[KernelSpec, ...] = ()
    border: str = "zero"
    projection: Optional[ProjectionOp] = None
    kernel_locations: tuple[Location, ...] = field(default=(), compare=False)  # where each kernel is written

    def label(self) -> str:
        if self.op == "gain":
            return f"×{self.gain:g}"
        if self.op == "kernel":
            return " + ".join(kernel_label(k) for k in self.kernels) + ("" if self.border == "zero" else f" [{self.border}]")
        assert self.projection is not None
        mapping = ",".join(str(m) for m in self.projection.mapping)
        return f"project[{mapping}] {self.projection.compression}"


def kernel_label(kernel: KernelSpec) -> str:
    """A short description such as ``gauss σ=3 ×2`` or ``dog σ=2/9``."""
    if kernel.kind == "gauss":
        sig = "/".join(f"{s:g}" for s in kernel.sigma)
        return f"gauss σ={sig} ×{kernel.amplitude:g}"
    if kernel.kind in ("dog", "mexican_hat"):
        e, i = kernel.excitatory, kernel.inhibitory
        return f"dog {e.amplitude:g}σ{'/'.join(f'{s:g}' for s in e.sigma)} {i.amplitude:+g}σ{'/'.join(f'{s:g}' for s in i.sigma)}"
    if kernel.kind == "box":
        return f"box {'x'.join(str(w) for w in kernel.width)} ×{kernel.amplitude:g}"
    return "array kernel"


@dataclass
class Element:
    path: str
    spec: ElementSpec
    module: str
    location: Location
    initial_array: Optional[np.ndarray] = None
    kernel_locations: dict[str, tuple[Location, ...]] = field(default_factory=dict)  # "lateral", "noise.kernel", "kernel"

    @property
    def kind(self) -> str:
        return self.spec.kind

    @property
    def name(self) -> str:
        return self.path.rsplit(".", 1)[-1]

    @property
    def slots(self) -> tuple[str, ...]:
        return KINDS[self.kind].slots

    @property
    def outputs(self) -> tuple[str, ...]:
        return KINDS[self.kind].outputs


@dataclass
class Connection:
    source: str
    output: str
    target: str
    slot: str
    steps: tuple[Step, ...]
    location: Location
    module: str
    starts_silent: bool = False
    description: str = ""

    @property
    def label(self) -> str:
        src = self.source if self.output in ("sigmoid", "output", "activation", "to_pre") else f"{self.source}.{self.output}"
        dst = self.target if self.slot in ("input", "pre") else f"{self.target}[{self.slot}]"
        return f"{src} -> {dst}"

    def is_inhibitory(self) -> bool:
        """True when the coupling's net sign is negative (gains times kernel amplitudes)."""
        sign = 1.0
        for step in self.steps:
            if step.op == "gain":
                sign *= np.sign(step.gain) if step.gain else 0.0
            elif step.op == "kernel":
                sign *= np.sign(sum(_kernel_mass(k) for k in step.kernels))
        return sign < 0


def _kernel_mass(kernel: KernelSpec) -> float:
    if kernel.kind == "gauss":
        return kernel.amplitude
    if kernel.kind in ("dog", "mexican_hat"):
        return kernel.excitatory.amplitude + kernel.inhibitory.amplitude
    if kernel.kind == "box":
        return kernel.amplitude
    return float(np.sum(np.asarray(kernel.values, dtype=float)))


@dataclass
class Module:
    """A module instance: where it came from, its final parameter values, its ports."""

    path: str
    description: str
    file: str
    location: Location
    parameters: dict[str, Any] = field(default_factory=dict)
    body: Optional[ModuleBody] = None  # the validated body, parameters substituted (for `dfc show`)
    submodules: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.path.rsplit(".", 1)[-1] if self.path else ""


@dataclass
class Architecture:
    """A fully resolved architecture (modules flattened, parameters substituted, kernels inlined)."""

    name: str
    description: str
    dt_ms: float
    seed: Optional[int]
    dtype: str
    file: str
    elements: dict[str, Element]
    connections: list[Connection]
    modules: dict[str, Module]
    parameters: dict[str, Any]
    root: Optional[ArchitectureFile] = None

    def inputs_of(self, path: str, slot: Optional[str] = None) -> list[Connection]:
        return [c for c in self.connections if c.target == path and (slot is None or c.slot == slot)]

    def outputs_of(self, path: str) -> list[Connection]:
        return [c for c in self.connections if c.source == path]

    def input_ports(self) -> dict[str, Element]:
        """Top-level input ports: the values an adapter or a schedule provides."""
        return {p: e for p, e in self.elements.items() if e.kind == "input_port" and not e.module}

    def output_ports(self) -> dict[str, Element]:
        return {p: e for p, e in self.elements.items() if e.kind == "output_port" and not e.module}

    # ------------------------------------------------------------------------------------------
    def canonical(self) -> dict[str, Any]:
        """A plain, location-free description; two loads of the same architecture compare equal."""
        elements = {}
        for path, el in sorted(self.elements.items()):
            spec = el.spec.model_dump(mode="json", by_alias=True, exclude={"initial_file", "description"})
            if el.initial_array is not None:
                spec["initial_sha256"] = hashlib.sha256(np.ascontiguousarray(el.initial_array).tobytes()).hexdigest()
            elements[path] = spec
        connections = sorted(
            (
                c.source,
                c.output,
                c.target,
                c.slot,
                c.starts_silent,
                repr([(s.op, s.gain, [k.model_dump(mode="json") for k in s.kernels], s.border, s.projection.model_dump(mode="json") if s.projection else None) for s in c.steps]),
            )
            for c in self.connections
        )
        return {
            "name": self.name,
            "dt_ms": self.dt_ms,
            "seed": self.seed,
            "dtype": self.dtype,
            "elements": elements,
            "connections": connections,
            "modules": sorted(self.modules),
            "parameters": {k: self.parameters[k] for k in sorted(self.parameters)},
        }

    def to_yaml(self) -> str:
        """The resolved architecture as one self-contained YAML file (like ``docker compose config``)."""
        return yaml.dump(self.to_document(), Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=110)

    def to_document(self) -> dict[str, Any]:
        """The resolved architecture as YAML-ready data; a literal ``${`` in a text is written ``$${``
        again, so that the document loads back to the same architecture."""
        root = self.modules[""]
        doc: dict[str, Any] = {"name": self.name}
        if self.description:
            doc["description"] = self.description
        doc["dt"] = format_duration(self.dt_ms)
        if self.seed is not None:
            doc["seed"] = self.seed
        if self.dtype != "float64":
            doc["dtype"] = self.dtype
        doc.update(self._module_document(root))
        return _escape_references(doc)

    def _module_document(self, module: Module) -> dict[str, Any]:
        assert module.body is not None
        body = module.body
        out: dict[str, Any] = {}
        if module.path and body.description:
            out["description"] = body.description
        if module.parameters:
            out["parameters"] = dict(module.parameters)
        if body.kernels:
            out["kernels"] = {n: k.model_dump(mode="json", by_alias=True, exclude_defaults=True) for n, k in body.kernels.items()}
        if body.elements:
            prefix = f"{module.path}." if module.path else ""
            elements = {}
            for name, spec in body.elements.items():
                dumped = spec.model_dump(mode="json", by_alias=True, exclude_defaults=True)
                el = self.elements.get(prefix + name)
                if el is not None and getattr(spec, "initial_file", None) and el.initial_array is not None:
                    dumped["initial_file"] = str(_absolute(module.file, spec.initial_file))
                elements[name] = dumped
            out["elements"] = elements
        if body.couplings:
            out["couplings"] = [c.model_dump(mode="json", by_alias=True, exclude_defaults=True) for c in body.couplings]
        if module.submodules:
            out["modules"] = {self.modules[p].name: self._module_document(self.modules[p]) for p in module.submodules}
        return out


def _escape_references(data: Any) -> Any:
    """``data`` with every ``${`` in its texts written ``$${`` (values are resolved: none is a reference)."""
    if isinstance(data, dict):
        return {key: _escape_references(value) for key, value in data.items()}
    if isinstance(data, list):
        return [_escape_references(value) for value in data]
    if isinstance(data, str):
        return data.replace("${", "$${")
    return data


class _Dumper(yaml.SafeDumper):
    """Short lists of numbers in flow style (``shape: [100, 100]``)."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = len(data) <= 8 and all(isinstance(x, (int, float, str, bool)) and not isinstance(x, str) or isinstance(x, str) and len(x) < 12 for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


def _absolute(file: str, relative: str) -> str:
    path = Path(relative)
    return str(path if path.is_absolute() else (Path(file).resolve().parent / path))


__all__ = [
    "Architecture",
    "Connection",
    "Coupling",
    "Element",
    "Module",
    "Step",
    "kernel_label",
]
