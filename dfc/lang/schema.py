"""The dfc architecture file format, as pydantic models.

One ``ArchitectureFile`` per YAML file. Element kinds form a discriminated union on ``kind``; every field
has a description, which ``dfc schema`` turns into editor hover text. Durations are normalised to
milliseconds on validation (``tau: 100 ms`` -> 100.0), rates to "per millisecond".

Each element's docstring states the equation it implements; ``docs/language.md`` is the reference. The value
types (durations, shapes, names) are in ``dfc.lang.values``, the transfer functions, kernels and noise in
``dfc.lang.functions``, each kind's slots and outputs in ``dfc.lang.kinds``; all are importable from here.
"""

from __future__ import annotations

from typing import Any, Literal, Optional, Union

from pydantic import (
    Field,
    model_validator,
)

from dfc.lang.functions import (
    AbsSigmoid,
    ArrayKernel,
    BoxKernel,
    DogKernel,
    ExpSigmoid,
    GaussKernel,
    GaussPart,
    HeavisideSigmoid,
    KernelList,
    KernelSpec,
    KernelUse,
    LinearSigmoid,
    NoiseSpec,
    ReluSigmoid,
    Sigmoid,
    default_field_sigmoid,
    default_trace_sigmoid,
)
from dfc.lang.elements import (  # noqa: F401 - the element kinds, importable from here
    ElementBase,
    _InitialState,
    FieldElement,
    MemoryTraceElement,
    SlowBoostElement,
    IterativeBoostElement,
    SpaceToRateCodeElement,
    BoostElement,
    _one_value_or_one_per_dimension,
    GaussInputElement,
    CellIndices,
    BoxInputElement,
    HebbianElement,
    InputPortElement,
    OutputPortElement,
    _Processing,
    GainElement,
    Mapping,
    ProjectionElement,
    ConvolutionElement,
    SumElement,
    ProductElement,
    ResizeElement,
    TransferFunctionElement,
    FlipElement,
    MatrixSliceElement,
    ThresholdElement,
    NormalizationElement,
    RemoveMeanElement,
    ConstVectorElement,
    SpatialTemplateElement,
    ScalarsToVectorElement,
    RateToSpaceCodeElement,
    ScalarDivisionElement,
    KernelConvolutionElement,
    NormElement,
    SineElement,
    SwitchElement,
    ElementSpec,
    DYNAMIC_KINDS,
    SOURCE_KINDS,
    PROCESSING_KINDS,
)
from dfc.lang.kinds import KINDS
from dfc.lang.values import (
    Border,
    Duration,
    MAX_CELLS,
    MAX_DIMENSIONS,
    MAX_KERNEL_CELLS,
    MAX_SIGMA,
    NAME_PATTERN,
    Name,
    NonNegativeFloat,
    PATH_PATTERN,
    PerDimBool,
    PerDimCount,
    PerDimFloat,
    PerDimPositive,
    PositiveDuration,
    PositiveFloat,
    Probability,
    Rate,
    Reference,
    Shape,
    Strict,
)


# ----------------------------------------------------------------------------------------------
# Couplings


class ProjectionOp(Strict):
    """A projection written on a coupling (see the `projection` element)."""

    mapping: Mapping
    compression: Literal["sum", "mean", "max", "min"] = Field("sum", description="how dropped dimensions are reduced")
    shape: Optional[Shape] = Field(None, description="output shape; needed only when new dimensions are created and the target does not tell")


class PipelineStep(Strict):
    """One step of an explicit coupling pipeline: exactly one of `gain`, `kernel`, `projection`."""

    gain: Optional[float] = Field(None, description="multiply by this; negative values inhibit")
    kernel: Optional[KernelList] = Field(None, description="convolve with these kernel(s)")
    border: Optional[Border] = Field(None, description="border treatment of `kernel` (default zero)")
    projection: Optional[ProjectionOp] = Field(None, description="change the dimensionality (see the `projection` element)")

    @model_validator(mode="after")
    def _exactly_one(self) -> "PipelineStep":
        given = [name for name in ("gain", "kernel", "projection") if getattr(self, name) is not None]
        if len(given) != 1:
            raise ValueError("a pipeline step has exactly one of `gain`, `kernel`, `projection`")
        if self.border is not None and self.kernel is None:
            raise ValueError("`border` belongs to a `kernel` step")
        return self


class Coupling(Strict):
    """A connection from an element's output to an element's input slot.

    Written shorthands apply in a fixed order: kernel (in the source's space), then projection, then gain,
    as the common Cedar chain field -> Convolution -> Projection -> StaticGain. ``pipeline`` gives any order.
    """

    source: Reference = Field(alias="from", description="the source element (or `module.output_port`)")
    target: Reference = Field(alias="to", description="the target element (or `module.input_port`)")
    slot: Optional[Name] = Field(None, description="the target's input slot, e.g. `gate` of a memory trace (default: its main input)")
    output: Optional[Name] = Field(None, description="which output of the source: a field's `sigmoid` (default) or `activation`")
    kernel: Optional[KernelList] = Field(None, description="convolve with these kernel(s), in the source's space")
    border: Optional[Border] = Field(None, description="border treatment of `kernel` (default zero)")
    projection: Optional[ProjectionOp] = Field(None, description="change the dimensionality, after `kernel` (see the `projection` element)")
    gain: Optional[float] = Field(None, description="multiply by this; negative values inhibit")
    pipeline: Optional[list[PipelineStep]] = Field(None, description="explicit ordered steps instead of the shorthands")
    starts_silent: bool = Field(False, description="deliver 0 on the first step (COSIVINA import)")
    description: str = Field("", description="what this coupling stands for")

    @model_validator(mode="after")
    def _pipeline_or_shorthands(self) -> "Coupling":
        if self.pipeline is not None and any(v is not None for v in (self.kernel, self.projection, self.gain, self.border)):
            raise ValueError("use either `pipeline` or the shorthands `kernel`/`projection`/`gain`, not both")
        if self.border is not None and self.kernel is None:
            raise ValueError("`border` belongs to `kernel`")
        return self


# ----------------------------------------------------------------------------------------------
# Files and modules

ParameterValue = Union[bool, int, float, str, list[Any]]


class ModuleBody(Strict):
    description: str = Field("", description="what this architecture or module does")
    parameters: dict[Name, ParameterValue] = Field(default_factory=dict, description="named values, used anywhere in this file as ${name}")
    kernels: dict[Name, KernelSpec] = Field(default_factory=dict, description="named kernels, referenced by name")
    elements: dict[Name, ElementSpec] = Field(default_factory=dict, description="the elements, by name")
    couplings: list[Coupling] = Field(default_factory=list, description="connections between elements")
    modules: dict[Name, "ModuleInstance"] = Field(default_factory=dict, description="sub-architectures, addressed as `module.port`")
    templates: dict[Name, dict[str, Any]] = Field(default_factory=dict, description="module bodies instantiated by `template:` (not validated until used)")


class ModuleInstance(ModuleBody):
    """A module: a file (``file:``), a template of this file (``template:``) or an inline body."""

    file: Optional[str] = Field(None, description="a module file, relative to this file")
    template: Optional[Name] = Field(None, description="a template defined under `templates:`")

    @model_validator(mode="after")
    def _one_source(self) -> "ModuleInstance":
        inline = bool(self.elements or self.couplings or self.modules or self.kernels)
        chosen = [n for n, given in (("file", self.file is not None), ("template", self.template is not None), ("an inline body", inline)) if given]
        if len(chosen) > 1:
            raise ValueError(f"a module is either a `file`, a `template` or an inline body; this one has {' and '.join(chosen)}")
        if not chosen:
            raise ValueError("a module needs `file:`, `template:` or inline `elements:`")
        return self


class ArchitectureFile(ModuleBody):
    """An architecture (or module) file."""

    name: Optional[str] = Field(None, description="the architecture's name")
    dt: Optional[PositiveDuration] = Field(None, description="the Euler step, e.g. `20 ms` (required in the top-level file)")
    seed: Optional[int] = Field(None, ge=0, description="seed of the run (noise); `dfc run --seed` overrides it")
    dtype: Literal["float64", "float32"] = Field("float64", description="floating-point type of the state")


ModuleBody.model_rebuild()
ModuleInstance.model_rebuild()
ArchitectureFile.model_rebuild()


SLOTS: dict[str, tuple[str, ...]] = {name: kind.slots for name, kind in KINDS.items()}
"""Input slots per kind (from ``dfc.lang.kinds``); the first is the default slot of a coupling."""

OUTPUTS: dict[str, tuple[str, ...]] = {name: kind.outputs for name, kind in KINDS.items()}
"""Outputs per kind (from ``dfc.lang.kinds``); the first is the default output. ``weights`` is readable by probes only."""


# ----------------------------------------------------------------------------------------------
# JSON Schema

REFERENCE_SCHEMA: dict[str, Any] = {
    "type": "string",
    "pattern": r"\$\{[^}]*\}",
    "description": "a text with a ${...} parameter reference; the loader substitutes it before validation",
}
_REFERENCE = {"$ref": "#/$defs/Reference"}
_SCHEMA_MAPS = ("properties", "patternProperties", "$defs")
_SCHEMA_LISTS = ("anyOf", "oneOf", "allOf", "prefixItems")
_SCHEMA_ITEMS = ("items", "additionalProperties")
_HOVER_KEYS = ("title", "description", "default", "examples")


def _takes_reference(schema: dict[str, Any]) -> bool:
    """A ${...} text can stand for a number, boolean or list, and for a constrained text (a duration,
    a name, one of a set of words). Free texts accept it anyway; mappings and `kind` cannot be one."""
    return schema.get("type") in ("number", "integer", "boolean", "array") or "enum" in schema or "const" in schema or "pattern" in schema


def _with_references(schema: dict[str, Any], name: str = "") -> dict[str, Any]:
    """``schema`` with every value that a parameter reference can give also accepting a ${...} text."""
    out = dict(schema)
    for key in _SCHEMA_MAPS:
        if key in out:
            out[key] = {n: _with_references(sub, n) for n, sub in out[key].items()}
    for key in _SCHEMA_LISTS:
        if key in out:
            out[key] = [_with_references(sub) for sub in out[key]]
    if "anyOf" in out:  # one reference alternative for the whole union
        members = [m for sub in out["anyOf"] for m in (sub["anyOf"] if set(sub) == {"anyOf"} and _REFERENCE in sub["anyOf"] else [sub])]
        out["anyOf"] = [m for m in members if m != _REFERENCE] + ([_REFERENCE] if _REFERENCE in members else [])
    for key in _SCHEMA_ITEMS:
        if isinstance(out.get(key), dict):
            out[key] = _with_references(out[key])
    if name == "kind" or not _takes_reference(out):
        return out
    hover = {k: out.pop(k) for k in _HOVER_KEYS if k in out}
    return {**hover, "anyOf": [out, _REFERENCE]}


def json_schema() -> dict[str, Any]:
    """The JSON Schema of an architecture file (for YAML language servers), shorthands and ${...} included."""
    schema = _with_references(ArchitectureFile.model_json_schema())
    schema["$defs"]["Reference"] = REFERENCE_SCHEMA
    return schema


__all__ = [  # the format, with the value types and functions it is built from (dfc.lang.values, dfc.lang.functions)
    "AbsSigmoid", "ArchitectureFile", "ArrayKernel", "BoostElement", "Border", "BoxInputElement", "BoxKernel", "ConstVectorElement", "ConvolutionElement",
    "Coupling", "DYNAMIC_KINDS", "DogKernel", "Duration", "ElementBase", "ElementSpec", "ExpSigmoid",
    "FieldElement", "FlipElement", "GainElement", "GaussInputElement", "GaussKernel", "GaussPart", "HeavisideSigmoid",
    "HebbianElement", "InputPortElement", "IterativeBoostElement", "KernelList", "KernelSpec", "KernelUse",
    "LinearSigmoid", "MAX_CELLS", "MAX_DIMENSIONS", "MAX_KERNEL_CELLS", "MAX_SIGMA", "Mapping",
    "MatrixSliceElement", "MemoryTraceElement", "ModuleBody", "ModuleInstance", "NAME_PATTERN", "Name", "NoiseSpec", "NonNegativeFloat", "NormElement", "NormalizationElement",
    "OUTPUTS", "OutputPortElement", "PATH_PATTERN", "PROCESSING_KINDS", "ParameterValue", "PerDimBool",
    "PerDimCount", "PerDimFloat", "PerDimPositive", "PipelineStep", "PositiveDuration", "PositiveFloat",
    "Probability", "ProductElement", "ProjectionElement", "ProjectionOp", "REFERENCE_SCHEMA", "Rate", "RateToSpaceCodeElement", "Reference",
    "KernelConvolutionElement", "ReluSigmoid", "RemoveMeanElement", "ResizeElement", "SLOTS", "ScalarDivisionElement", "ScalarsToVectorElement", "SineElement", "SOURCE_KINDS", "Shape", "Sigmoid", "SlowBoostElement", "SpaceToRateCodeElement", "SpatialTemplateElement", "Strict", "SwitchElement",
    "SumElement", "ThresholdElement", "TransferFunctionElement", "default_field_sigmoid", "default_trace_sigmoid", "json_schema",
]
