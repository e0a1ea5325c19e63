"""The value types of the architecture file format: durations (normalised to ms), rates (per ms), per-dimension
lists, shapes, names and references, and ``Strict``, the base of every model (unknown keys are errors).
``dfc.lang.schema`` is the format; these are its building blocks."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Optional

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    GetJsonSchemaHandler,
    PlainSerializer,
    WithJsonSchema,
)
from pydantic_core import CoreSchema

from dfc.units import format_duration, format_rate, parse_duration_ms, parse_rate_per_ms

NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"
PATH_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$"
MAX_DIMENSIONS = 3
MAX_CELLS = 2**24  # cells of one element (a 4096 x 4096 field); more is a typo, not a model
MAX_KERNEL_CELLS = 10_000  # cells of a kernel window along one dimension
MAX_SIGMA = 1e6  # cells; sigma**2 must stay far from float overflow


class Strict(BaseModel):
    """Base of every model: unknown keys are errors (with a suggestion, see ``dfc.lang.errors``)."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True, validate_default=True, allow_inf_nan=False)


# ----------------------------------------------------------------------------------------------
# Value types


def _positive(value: float) -> float:
    if not value > 0:
        raise ValueError("must be greater than 0")
    return value


def _non_negative(value: float) -> float:
    if not value >= 0:
        raise ValueError("must be 0 or greater")
    return value


_DURATION_SCHEMA = WithJsonSchema(
    {
        "type": "string",
        "pattern": r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*(us|µs|ms|s|sec|min|h)\s*$",
        "examples": ["20 ms", "0.02 s", "4 s"],
        "description": "a duration with its unit: us, ms, s, min or h",
    }
)
_RATE_SCHEMA = WithJsonSchema(
    {
        "type": "string",
        "pattern": r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*/\s*(us|µs|ms|s|sec|min|h)\s*$",
        "examples": ["0.35 /s", "0.5 /ms"],
        "description": "a rate: an amount per unit of time",
    }
)

_AS_DURATION = PlainSerializer(format_duration, return_type=str)
_AS_RATE = PlainSerializer(format_rate, return_type=str)
Duration = Annotated[float, BeforeValidator(parse_duration_ms), _DURATION_SCHEMA, _AS_DURATION]
PositiveDuration = Annotated[float, BeforeValidator(parse_duration_ms), AfterValidator(_positive), _DURATION_SCHEMA, _AS_DURATION]
Rate = Annotated[float, BeforeValidator(parse_rate_per_ms), AfterValidator(_non_negative), _RATE_SCHEMA, _AS_RATE]
PositiveFloat = Annotated[float, AfterValidator(_positive)]
NonNegativeFloat = Annotated[float, AfterValidator(_non_negative)]
Probability = Annotated[float, Field(ge=0.0, le=1.0)]


def _as_list(value: Any) -> Any:
    return value if isinstance(value, (list, tuple)) else [value]


@dataclass(frozen=True)
class _Shorthand:
    """Adds a shorthand that a BeforeValidator expands to a type's JSON Schema: ``schema``, or (when not
    given) one item of a list written alone, as ``_as_list`` accepts it."""

    schema: Optional[dict[str, Any]] = None

    def __get_pydantic_json_schema__(self, core_schema: CoreSchema, handler: GetJsonSchemaHandler) -> dict[str, Any]:
        full = handler(core_schema)
        return {"anyOf": [self.schema if self.schema is not None else full["items"], full]}


def _per_dim_schema(item: dict[str, Any]) -> WithJsonSchema:
    return WithJsonSchema({"anyOf": [item, {"type": "array", "items": item, "minItems": 1, "maxItems": MAX_DIMENSIONS}]})


PerDimFloat = Annotated[
    list[float], BeforeValidator(_as_list), Field(min_length=1, max_length=MAX_DIMENSIONS), _per_dim_schema({"type": "number"})
]
PerDimPositive = Annotated[  # sigmas: positive, at most MAX_SIGMA cells
    list[Annotated[float, AfterValidator(_positive), Field(le=MAX_SIGMA)]],
    BeforeValidator(_as_list),
    Field(min_length=1, max_length=MAX_DIMENSIONS),
    _per_dim_schema({"type": "number", "exclusiveMinimum": 0}),
]
PerDimCount = Annotated[
    list[Annotated[int, Field(ge=1, le=MAX_KERNEL_CELLS)]],
    BeforeValidator(_as_list),
    Field(min_length=1, max_length=MAX_DIMENSIONS),
    _per_dim_schema({"type": "integer", "minimum": 1}),
]
PerDimBool = Annotated[
    list[bool], BeforeValidator(_as_list), Field(min_length=1, max_length=MAX_DIMENSIONS), _per_dim_schema({"type": "boolean"})
]

def _bounded_cells(shape: list[int]) -> list[int]:
    if math.prod(shape) > MAX_CELLS:
        raise ValueError(f"{' x '.join(map(str, shape))} cells exceed dfc's limit of {MAX_CELLS:,} cells per element")
    return shape


Shape = Annotated[
    list[Annotated[int, Field(ge=1, description="number of cells along this dimension")]],
    Field(max_length=MAX_DIMENSIONS, description="cells per dimension; [] is a 0-D node"),
    AfterValidator(_bounded_cells),
]
Border = Literal["zero", "cyclic", "reflect", "replicate"]
Name = Annotated[str, Field(pattern=NAME_PATTERN)]
Reference = Annotated[str, Field(pattern=PATH_PATTERN, description="an element, or `module.element` for a port of a module")]
