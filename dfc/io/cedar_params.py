"""Typed access to a Cedar step's parameters, and the shared parameter objects: sigmoids and kernels.

Cedar stores every value as a string (``"100"``, ``"true"``); a vector is a list of strings and an empty
vector is ``""``. A missing key takes Cedar's constructor default. Every error names the element.
"""

from __future__ import annotations

import difflib
import functools
import math
from typing import Any, Optional

from dfc.io.cedar_json import CedarImportError, Obj, Step, items_of
from dfc.lang.schema import MAX_CELLS

UINT_MAX = 4294967295


class Params:
    """The parameters of one step, read with Cedar's defaults; errors name the step. It remembers which of the
    step's own keys were read and which were missing (so took their default), for ``check_defaults``."""

    def __init__(self, step: Step):
        self.step = step
        self.obj = step.params
        self.read: set[str] = set()
        self.defaulted: set[str] = set()

    def error(self, message: str) -> CedarImportError:
        return CedarImportError(f"`{self.step.path}` ({self.step.cls}): {message}")

    def _get(self, key: str, default: Any, obj: Optional[Obj] = None) -> Any:
        if obj is None or obj is self.obj:
            (self.read if key in self.obj else self.defaulted).add(key)
        return (obj or self.obj).get(key, default)

    def check_defaults(self) -> None:
        """A parameter that took Cedar's default while the step has an unread key of nearly its name (a typo, or
        Cedar's name from before its renaming: ``restingLevel`` for ``resting level``) stops the import: the file
        meant a value, and importing the default would change the numbers without a word."""
        unread = [k for k, _ in self.obj.items() if k not in self.read]
        for key in sorted(self.defaulted):
            close = [k for k in unread if _plain(k) == _plain(key)] or difflib.get_close_matches(key, unread, n=1, cutoff=0.8)
            if close:
                raise self.error(f"parameter `{close[0]}` is not one dfc reads, and `{key}` is missing, so Cedar's default "
                                 f"would be imported; if `{close[0]}` means `{key}`, rename it (a file from an older Cedar: "
                                 "open and save it with a current one)")

    def raw(self, key: str, default: Any = None) -> Any:
        return self._get(key, default)

    def num(self, key: str, default: Optional[float] = None, obj: Optional[Obj] = None) -> float:
        value = self._get(key, default, obj)
        if value is None:
            raise self.error(f"missing parameter `{key}`")
        try:
            result = float(value)
        except (TypeError, ValueError, OverflowError):
            raise self.error(f"parameter `{key}` = {_short(value)} is not a number") from None
        if not math.isfinite(result):
            raise self.error(f"parameter `{key}` = {_short(value)} is not finite")
        return result

    def count(self, key: str, default: int, obj: Optional[Obj] = None) -> int:
        value = self.num(key, default, obj)
        if value < 0 or not value.is_integer():
            raise self.error(f"parameter `{key}` = {value:g} is not a whole number >= 0")
        return int(value)

    def flag(self, key: str, default: bool, obj: Optional[Obj] = None) -> bool:
        value = self._get(key, default, obj)
        if isinstance(value, bool):
            return value
        text = str(value).strip().lower()
        if text not in ("true", "false"):
            raise self.error(f"parameter `{key}` = {value!r} is not `true` or `false`")
        return text == "true"

    def vector(self, key: str, default: list[float], obj: Optional[Obj] = None) -> list[float]:
        value = self._get(key, default, obj)
        if value == "" or value is None:
            return []
        items = value if isinstance(value, list) else [value]
        try:
            numbers = [float(x) for x in items]
        except (TypeError, ValueError, OverflowError):
            raise self.error(f"parameter `{key}` = {_short(value)} is not a list of numbers") from None
        if not all(math.isfinite(x) for x in numbers):
            raise self.error(f"parameter `{key}` = {_short(value)} holds a value that is not finite")
        return numbers

    def sizes(self, dim_key: str = "dimensionality", sizes_key: str = "sizes", default_dim: int = 2) -> list[int]:
        """The shape of a field-like step: ``sizes`` checked against ``dimensionality``; [] for 0-D."""
        dim = self.count(dim_key, default_dim)
        if dim > 3:
            raise self.error(f"dimensionality {dim} is not supported (dfc elements have at most 3 dimensions)")
        sizes = self.vector(sizes_key, [50.0] * dim)
        if dim == 0:
            return []
        if len(sizes) != dim or any(s < 1 or not s.is_integer() for s in sizes):
            raise self.error(f"`{sizes_key}` = {[_g(s) for s in sizes]} does not give {dim} whole sizes >= 1 for dimensionality {dim}")
        if math.prod(sizes) > MAX_CELLS:
            raise self.error(f"`{sizes_key}` = {[_g(s) for s in sizes]}: more than dfc's limit of {MAX_CELLS:,} cells per element")
        return [int(s) for s in sizes]

    def text(self, key: str, default: str, obj: Optional[Obj] = None) -> str:
        value = self._get(key, default, obj)
        if not isinstance(value, str):
            raise self.error(f"parameter `{key}` must be a string")
        return value


def _plain(key: str) -> str:
    """A key without case, spaces, dashes and underscores (``restingLevel`` and ``resting level`` alike)."""
    return "".join(ch for ch in key.lower() if ch.isalnum())


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _g(x: float) -> Any:
    return int(x) if float(x).is_integer() else x


def number(x: float) -> Any:
    """A float for YAML: whole numbers as ints (``100``, not ``100.0``), others exactly (``repr``)."""
    return int(x) if float(x).is_integer() and abs(x) < 2**53 else float(x)


# ----------------------------------------------------------------------------------------------
# Transfer functions


def sigmoid(p: Params, value: Any, default: dict[str, Any]) -> dict[str, Any]:
    """A Cedar ``sigmoid`` object -> a dfc sigmoid mapping (same equation, see docs/import-cedar.md)."""
    if not isinstance(value, Obj):
        return dict(default)
    kind = str(value.get("type", "")).rsplit(".", 1)[-1]
    if kind == "AbsSigmoid":
        return {"kind": "abs", "beta": number(p.num("beta", 100, value)), "threshold": number(p.num("threshold", 0, value))}
    if kind == "ExpSigmoid":
        return {"kind": "exp", "beta": number(p.num("beta", 100, value)), "threshold": number(p.num("threshold", 0, value))}
    if kind == "HeavisideSigmoid":
        return {"kind": "heaviside", "threshold": number(p.num("threshold", 0, value))}
    if kind == "SemiLinearTransferFunction":
        theta = p.num("threshold", 0, value)
        if theta != 0:
            raise p.error(
                f"SemiLinearTransferFunction with threshold {theta:g} is not supported: Cedar's matrix version is "
                "theta + beta*u above theta and theta below it, which no dfc sigmoid equals (threshold 0 maps to relu)"
            )
        return {"kind": "relu", "beta": number(p.num("beta", 1, value)), "threshold": 0}
    if kind == "LinearTransferFunction":
        return {"kind": "linear", "factor": number(p.num("factor", 1, value)), "offset": number(p.num("offset", 0, value))}
    raise p.error(f"transfer function `{value.get('type')}` is not supported (AbsSigmoid, ExpSigmoid, HeavisideSigmoid, SemiLinearTransferFunction, LinearTransferFunction are)")


FIELD_SIGMOID = {"kind": "abs", "beta": 100, "threshold": 0}
PRESHAPE_SIGMOID = {"kind": "abs", "beta": 1000, "threshold": 0.5}


# ----------------------------------------------------------------------------------------------
# Kernels

DEFAULT_GAUSS = Obj([])  # every key at its Cedar default: A 1, sigma 3, normalize, limit 5


def kernels(p: Params, value: Any, ndim: int, what: str) -> list[dict[str, Any]]:
    """A Cedar kernel list (``{"cedar.aux.kernel.Gauss": {...}, ...}``, keys repeated) applied to data of
    ``ndim`` dimensions -> dfc kernel mappings. A 0-D element uses 1-D kernels (Cedar clamps a kernel's
    dimensionality to >= 1), which keep only their centre value."""
    out = []
    for index, (cls, params) in enumerate(items_of(value), start=1):
        label = f"{what} kernel {index} ({cls.rsplit('.', 1)[-1]})"
        if not isinstance(params, Obj):
            raise p.error(f"{label} is not an object")
        out.append(_valid_kernel(p, kernel(p, cls, params, max(ndim, 1), label), label))
    return out


@functools.cache
def _kernel_adapter() -> Any:
    from pydantic import TypeAdapter

    from dfc.lang.schema import KernelSpec

    return TypeAdapter(KernelSpec)


def _valid_kernel(p: Params, spec: dict[str, Any], label: str) -> dict[str, Any]:
    """``spec`` if dfc accepts it as a kernel, else an error naming the Cedar step (a huge sigma, ...)."""
    from pydantic import ValidationError

    try:
        _kernel_adapter().validate_python(spec)
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(str(x) for x in e['loc'][1:]) or 'kernel'}: {e['msg'].removeprefix('Value error, ')}" for e in exc.errors())
        raise p.error(f"{label}: {problems}") from None
    return spec


def kernel(p: Params, cls: str, params: Obj, dims: int, label: str) -> dict[str, Any]:
    kind = cls.rsplit(".", 1)[-1]
    anchor = p.vector("anchor", [0.0], params)
    if any(a != 0 for a in anchor):
        raise p.error(f"{label}: a non-zero `anchor` {[_g(a) for a in anchor]} is not supported (dfc kernels are centred)")
    amplitude = number(p.num("amplitude", 1, params))
    if kind == "Gauss":
        sigmas = p.vector("sigmas", [3.0] * dims, params)
        shifts = p.vector("shifts", [0.0] * dims, params) or [0.0] * dims
        if len(sigmas) != dims or len(shifts) != dims:
            raise p.error(f"{label}: {len(sigmas)} sigma(s) and {len(shifts)} shift(s) for data of {dims} dimension(s)")
        if any(s <= 0 for s in sigmas):
            raise p.error(f"{label}: sigmas must be > 0, got {[_g(s) for s in sigmas]}")
        spec = {"kind": "gauss", "amplitude": amplitude, "sigma": [number(s) for s in sigmas], "normalize": p.flag("normalize", True, params), "limit": number(p.num("limit", 5, params))}
        if any(shifts):
            spec["shift"] = [number(s) for s in shifts]
        return spec
    if kind == "Box":
        widths = p.vector("widths", [5.0] * dims, params)
        if len(widths) != dims or any(w < 1 or not w.is_integer() for w in widths):
            raise p.error(f"{label}: `widths` {[_g(w) for w in widths]} are not {dims} whole widths >= 1")
        if any(int(w) % 2 == 0 for w in widths):
            raise p.error(
                f"{label}: even Box widths {[_g(w) for w in widths]} are not supported: Cedar flips the kernel and then "
                "uses OpenCV's default anchor, which puts an even box one cell off dfc's centred box"
            )
        return {"kind": "box", "amplitude": amplitude, "width": [int(w) for w in widths]}
    raise p.error(f"{label}: kernel type `{cls}` is not supported (cedar.aux.kernel.Gauss and Box are)")


BORDERS = {"Zero": "zero", "Cyclic": "cyclic", "Reflect": "reflect", "Replicate": "replicate"}


def convolution_settings(p: Params, value: Any, what: str) -> str:
    """A Cedar ``convolution`` object -> the dfc border; only mode ``Same`` exists in dfc."""
    if not isinstance(value, Obj):
        return "zero"
    border = p.text("borderType", "Zero", value)
    mode = p.text("mode", "Same", value)
    if mode != "Same":
        raise p.error(f"{what}: convolution mode `{mode}` is not supported (dfc convolutions keep the input's size: mode Same)")
    if border not in BORDERS:
        raise p.error(f"{what}: border type `{border}` is not supported ({', '.join(BORDERS)} are)")
    return BORDERS[border]
