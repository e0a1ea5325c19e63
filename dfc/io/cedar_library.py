"""Cedar's step library beyond mid.json's classes: what imports now, what becomes a port, what waits for a kind.

* ``LIBRARY``: classes whose Cedar semantics equal an existing dfc kind exactly (checked in
  tests/semantics and tests/io/test_cedar_steps.py against dfc.semantics.cedar): ComponentMultiply ->
  ``product``, Resize -> ``resize`` (LINEAR: linear, the other interpolations: opencv_*, 3-D: cedar_nd_linear), MatrixTypeConverter -> ``sum`` of
  its one input (a cast, the identity in float), TransferFunction (formerly Sigmoid) -> ``transfer_function``,
  Flip -> ``flip``, BoxInput -> ``box_input``, and the kinds made for Cedar's library (MatrixSlice, Threshold,
  Normalization, RemoveMean, ConstVector, ScalarsToVector, SpatialTemplate, SpaceToRateCode, RateMatrixToSpaceCode, ScalarDivision); ConstMatrix ->
  ``boost``; VectorToScalars -> a ``sum`` and one ``matrix_slice`` per connected output (``Class.per_output``).
* ``PORT_CLASSES``: steps that have no meaning off the robot (images, cameras, network, robot components):
  each becomes ports named after it, like the paper's plugins (``dfc.io.cedar_steps.PLUGINS``). Any class
  id outside Cedar's own namespaces (``cedar.proc.steps.RewardHebbTrace``: a plugin) does too.
* ``PENDING``: Cedar classes whose semantics are written (dfc/semantics/cedar) but whose dfc kind comes with
  the step-IR refactor; importing one is an error that says so.
"""

from __future__ import annotations

from dfc.io.cedar_classes import Built, Class, Context, Shape
from dfc.io.cedar_params import FIELD_SIGMOID, Params, number, sigmoid
from dfc.semantics.cedar.resize import OPENCV_METHODS
from dfc.semantics.cedar.slicing import ANCHORS, slice_range
from dfc.semantics.cedar.sources import box_input, const_vector
from dfc.units import UnitError, format_duration, parse_duration_ms

CEDAR_NAMESPACES = ("cedar.processing.", "cedar.dynamics.")


def _aliases(name: str) -> tuple[str, str]:
    """Cedar declares processing steps as ``cedar.processing.X``; files also carry ``cedar.processing.steps.X``."""
    return (f"cedar.processing.{name}", f"cedar.processing.steps.{name}")


# ----------------------------------------------------------------------------------------------
# Resize (cedar/processing/steps/Resize.cpp; semantics: dfc/semantics/cedar/resize.py)


def resize_size(p: Params, in_shape: Shape) -> Shape:
    """``output size``, one entry per input dimension (Cedar resizes the vector to the input's, padding with 1)."""
    if "output size" not in p.obj and "outputSize" in p.obj:
        raise p.error("`outputSize` is the parameter of Cedar's Resize before 2013, which passed the sizes to cv::resize as (width, height) the other way round; re-save the file with a current Cedar")
    sizes = [int(s) for s in p.vector("output size", [])]
    if any(s < 1 for s in sizes):
        raise p.error(f"`output size` {sizes} must be >= 1")
    ndim = len(in_shape)
    if ndim == 0:
        raise p.error("a 0-D input: Cedar's Resize has nothing to resize (its output size is then empty)")
    return tuple((sizes + [1] * ndim)[:ndim])


RESIZE_METHODS = {"LINEAR": "linear", **{cv: method for method, cv in OPENCV_METHODS.items()}}
"""Resize.cpp's ``interpolation`` (cv::resize's flags) -> dfc ``resize`` methods, for 1-D and 2-D inputs; dfc's
``linear`` is INTER_LINEAR, its ``nearest`` (centre-aligned) is not INTER_NEAREST, hence ``opencv_nearest``."""


def _resize(p: Params, ctx: Context) -> Built:
    interpolation = p.text("interpolation", "LINEAR")
    shape = resize_size(p, ctx.in_shape)
    if interpolation not in RESIZE_METHODS:
        raise p.error(f"`interpolation` {interpolation!r}: Cedar's Resize offers {', '.join(RESIZE_METHODS)}")
    if len(shape) > 3:
        raise p.error(f"a {len(shape)}-D input: dfc elements have at most 3 dimensions")
    if len(shape) == 3 and interpolation != "LINEAR":
        raise p.error(f"Resize {interpolation} of a 3-D input: Cedar resizes matrices of 3 or more dimensions with LINEAR only (Resize.cpp asserts so)")
    saved = [int(s) for s in p.vector("output size", [])]
    notes = [] if saved == list(shape) else [f"`output size` {saved} fitted to the input's {len(shape)} dimension(s) as Cedar does"]
    if len(shape) == 3:
        notes.append("3-D: Cedar's own linear mapping (s = t·n_in/n_out, the two samples' weights swapped), not cv::resize")
    method = "cedar_nd_linear" if len(shape) == 3 else RESIZE_METHODS[interpolation]
    return Built({"kind": "resize", "shape": list(shape), "method": method}, "; ".join(notes))


def _product(p: Params, ctx: Context) -> Built:
    return Built({"kind": "product"})


def _cast(p: Params, ctx: Context) -> Built:
    target = p.text("target type", "Float")
    return Built({"kind": "sum"}, f"a cast to {target}: the identity in float (a dfc `sum` of its one input)")


def _transfer_function(p: Params, ctx: Context) -> Built:
    """TransferFunction.cpp: out = f(input), ``function`` (``sigmoid`` in files of the class's old id Sigmoid)."""
    key = "function" if "function" in p.obj or "sigmoid" not in p.obj else "sigmoid"
    return Built({"kind": "transfer_function", "sigmoid": sigmoid(p, p.raw(key), FIELD_SIGMOID)})


def _flip(p: Params, ctx: Context) -> Built:
    """Flip.cpp: ``flipped dimensions`` (default [true, true]; the legacy ``flip first dimension`` / ``flip second
    dimension`` set entries 0 and 1), resized to the input's dimensionality (new entries true) on connection."""
    saved = p.raw("flipped dimensions", ["true", "true"])
    items = saved if isinstance(saved, list) else ([] if saved == "" else [saved])
    flags = [p.flag("flipped dimensions", False, {"flipped dimensions": v}) for v in items]
    for i, key in enumerate(("flip first dimension", "flip second dimension")):
        if key in p.obj:
            flags += [True] * (i + 1 - len(flags))
            flags[i] = p.flag(key, True)
    ndim = len(ctx.in_shape)
    if not 1 <= ndim <= 3:
        raise p.error(f"a {ndim}-D input: Cedar's Flip flips 1-D to 3-D inputs")
    fitted = (flags + [True] * ndim)[:ndim]
    note = "" if fitted == flags else f"`flipped dimensions` {flags} fitted to the input's {ndim} dimension(s) as Cedar does (new entries true)"
    return Built({"kind": "flip", "flipped": fitted}, note)


def _box_input(p: Params, ctx: Context) -> Built:
    """BoxInput.cpp / boxMatrix: ``amplitude`` on [left bound, left bound + width) per dimension, ``reference level``
    elsewhere; ``widths`` default 10, ``left bounds`` 0, one per dimension."""
    shape = p.sizes(default_dim=2)
    if not shape:
        raise p.error("a BoxInput needs dimensionality >= 1")
    box = {}
    for key, default in (("widths", 10.0), ("left bounds", 0.0)):
        values = p.vector(key, [default] * len(shape))
        if len(values) != len(shape) or any(v < 0 or not v.is_integer() for v in values):
            raise p.error(f"`{key}` = {values} does not give {len(shape)} whole numbers >= 0 for dimensionality {len(shape)}")
        box[key.replace(" ", "_")] = [int(v) for v in values]
    spec = {"kind": "box_input", "shape": shape, **box, "amplitude": number(p.num("amplitude", 1)), "reference": number(p.num("reference level", 0))}
    if not source_shape(p):  # one cell: Cedar's 1 x 1 matrix is 0-D (cedar/auxiliaries/math/tools.h getDimensionalityOf)
        value = box_input(shape, spec["amplitude"], spec["reference"], box["widths"], box["left_bounds"]).flat[0]
        return Built({"kind": "boost", "amplitude": number(value)}, "one cell: Cedar's 1 x 1 matrix is 0-D; a dfc `boost` of its value")
    return Built(spec)


def source_shape(p: Params) -> Shape:
    """A BoxInput's or GaussInput's sizes; one cell of 1-D or 2-D (a 1 x 1 matrix) is 0-D to every step it feeds, as in Cedar."""
    shape = tuple(p.sizes(default_dim=2))
    return () if len(shape) <= 2 and all(n == 1 for n in shape) else shape


def _flags(p: Params, key: str, default: list[str]) -> list[bool]:
    """A BoolVectorParameter (a list of "true"/"false", one string, or "" for none)."""
    saved = p.raw(key, default)
    items = saved if isinstance(saved, list) else ([] if saved == "" else [saved])
    return [p.flag(key, False, {key: v}) for v in items]


def _whole(p: Params, key: str, default: list[float]) -> list[int]:
    values = p.vector(key, default)
    if any(v < 0 or not v.is_integer() for v in values):
        raise p.error(f"`{key}` = {values} must hold whole numbers >= 0")
    return [int(v) for v in values]


def _slice_ranges(p: Params, ndim: int) -> tuple[list[int], list[int], str, str]:
    """MatrixSlice.cpp: ``range lower`` / ``range upper`` resized to the input's dimensionality on connection
    (new entries: lower 0, upper 1, the parameters' defaults), ``anchor type`` Absolute (default) or Center."""
    anchor = p.text("anchor type", "Absolute")
    if anchor not in ANCHORS:
        raise p.error(f"`anchor type` {anchor!r}: Cedar's MatrixSlice has {', '.join(ANCHORS)}")
    lower, upper = _whole(p, "range lower", [0]), _whole(p, "range upper", [1])
    fitted = ((lower + [0] * ndim)[:ndim], (upper + [1] * ndim)[:ndim])
    note = "" if fitted == (lower, upper) else f"`range lower` {lower} / `range upper` {upper} fitted to the input's {ndim} dimension(s) as Cedar does"
    return fitted[0], fitted[1], anchor, note


def _matrix_slice(p: Params, ctx: Context) -> Built:
    ndim = len(ctx.in_shape)
    if not 1 <= ndim <= 3:
        raise p.error(f"a {ndim}-D input: dfc's matrix_slice cuts 1-D to 3-D inputs (Cedar's MatrixSlice needs at least 1-D)")
    lower, upper, anchor, note = _slice_ranges(p, ndim)
    if any(end <= start for start, end in (slice_range(n, lo, up, anchor) for n, lo, up in zip(ctx.in_shape, lower, upper))):
        raise p.error(f"the ranges {lower} .. {upper} cut no cells out of the input of shape {list(ctx.in_shape)} (Cedar's slice would be empty)")
    spec = {"kind": "matrix_slice", "lower": lower, "upper": upper, "anchor": anchor.lower()}
    if ndim <= 2 and 1 in slice_shape(p, ctx.in_shape, squeeze=False):
        spec["squeeze"] = True  # Cedar's 1 x 1 matrix is 0-D, its 1 x N and N x 1 are 1-D
    return Built(spec, note)


def slice_shape(p: Params, in_shape: Shape, squeeze: bool = True) -> Shape:
    """The slice's shape as Cedar sees it: one-cell dimensions of a 1-D or 2-D slice dropped (1 x 1 is 0-D)."""
    lower, upper, anchor, _ = _slice_ranges(p, len(in_shape))
    sizes = tuple(end - start for start, end in (slice_range(n, lo, up, anchor) for n, lo, up in zip(in_shape, lower, upper)))
    return tuple(n for n in sizes if n != 1) if squeeze and len(in_shape) <= 2 else sizes


def slice_needs(p: Params) -> Shape:
    """The smallest input a MatrixSlice cuts exactly as written (no clamping), for an input whose size nothing
    else gives (a port): per dimension the least n with the range inside [0, n]."""
    lower, upper = _whole(p, "range lower", [0]), _whole(p, "range upper", [1])
    anchor = p.text("anchor type", "Absolute")
    sizes = []
    for lo, up in zip(lower, upper):
        n = next((n for n in range(1, 4 * (lo + up) + 8) if _unclamped(n, lo, up, anchor)), max(lo, up) + 1)
        sizes.append(n)
    return tuple(sizes)


def _unclamped(n: int, lower: int, upper: int, anchor: str) -> bool:
    if anchor == "Center":
        lower, upper = n // 2 - (upper - upper // 2) + lower, n // 2 + upper // 2
    lower, upper = min(lower, upper), max(lower, upper)
    if lower == upper:
        upper += 1
    return 0 <= lower and upper <= n


def _threshold(p: Params, ctx: Context) -> Built:
    """Threshold.cpp (float input, max value 1): [x > lower] if applied, [x <= upper] if applied, their product."""
    if len(ctx.in_shape) > 2:
        raise p.error(f"a {len(ctx.in_shape)}-D input: Cedar's Threshold takes 0-D to 2-D inputs")
    lower = number(p.num("lower threshold", 0)) if p.flag("apply lower threshold", True) else None
    upper = number(p.num("upper threshold", 255)) if p.flag("apply upper threshold", True) else None
    return Built({"kind": "threshold", "lower": lower, "upper": upper})


_NORMS = {"L1Norm": "l1", "L2Norm": "l2", "InfinityNorm": "inf"}


def _normalization(p: Params, ctx: Context) -> Built:
    """Normalization.cpp: ``normalized dimensions`` resized to the input's dimensionality (new entries true); as
    many flags set as the input has dimensions: the whole input; one flag of a 3-D input: each line along it."""
    kind = p.text("normalization type", "L2Norm")
    if kind == "None":
        return Built({"kind": "sum"}, "normalization type None: Cedar copies the input (a dfc `sum` of its one input)")
    if kind not in _NORMS:
        raise p.error(f"`normalization type` {kind!r}: one of None, {', '.join(_NORMS)}")
    ndim = len(ctx.in_shape)
    flags = _flags(p, "normalized dimensions", [])
    fitted = (flags + [True] * ndim)[:ndim] if ndim <= 3 else flags
    note = "" if fitted == flags else f"`normalized dimensions` {flags} fitted to the input's {ndim} dimension(s) as Cedar does (new entries true)"
    spec: dict = {"kind": "normalization", "norm": _NORMS[kind]}
    if ndim > sum(fitted):
        if sum(fitted) != 1 or ndim != 3:
            raise p.error(f"normalizing {sum(fitted)} of the {ndim} dimensions: Cedar does not implement it (it throws); it normalises all dimensions, or one of a 3-D input")
        spec["along"] = fitted.index(True)
    return Built(spec, note)


def _remove_mean(p: Params, ctx: Context) -> Built:
    return Built({"kind": "remove_mean"})


def _const_vector(p: Params, ctx: Context) -> Built:
    """ConstVector.cpp: the N x 1 column of ``entries`` (N = ``number of vector entries``; missing entries 0)."""
    values = const_vector(_vector_size(p), p.vector("entries", []))
    if len(values) == 1:  # a 1 x 1 matrix: Cedar's 0-D
        return Built({"kind": "boost", "amplitude": number(values[0])}, "one entry: a 0-D constant (a dfc `boost`)")
    return Built({"kind": "const_vector", "values": [number(v) for v in values]})


def _vector_size(p: Params, default: int = 1) -> int:
    n = p.count("number of vector entries", default)
    if not 1 <= n <= 255:
        raise p.error(f"`number of vector entries` {n}: Cedar takes 1 to 255")
    return n


def _const_matrix(p: Params, ctx: Context) -> Built:
    """ConstMatrix.cpp: ``value`` everywhere, ``sizes`` rows x cols (default 50 x 50): a dfc boost of that shape."""
    shape = _const_matrix_shape(p)
    return Built({"kind": "boost", "shape": list(shape), "amplitude": number(p.num("value", 1))}, "a constant matrix: a dfc `boost` of that shape")


def _const_matrix_shape(p: Params) -> Shape:
    """rows x cols; a 1-column or 1-row matrix is Cedar's 1-D, 1 x 1 its 0-D."""
    sizes = _whole(p, "sizes", [50, 50])
    if len(sizes) < 2 or any(s < 1 for s in sizes[:2]):
        raise p.error(f"`sizes` {sizes}: Cedar's ConstMatrix reads two sizes >= 1")
    return tuple(s for s in sizes[:2] if s > 1) if 1 in sizes[:2] else tuple(sizes[:2])


_TEMPLATE_KEYS = {"size x": 50, "size y": 50, "mu th": 0.0, "sigma th hor": 0.25, "mu r": 15.0, "sigma r": 100.0}
_OLD_TEMPLATE_KEYS = {"size x": 10, "size y": 10, "sigma th hor": 0.25, "mu r": 15.0, "sigma r": 100.0, "sigma sigmoid fw": 0.475}
_OLD_TEMPLATE_FLAGS = ("invert sides", "horizontal pattern")
_OLD_ONLY = {"invert sides", "horizontal pattern", "sigma sigmoid fw", "sigmoid"}


def _spatial_template(p: Params, ctx: Context) -> Built:
    """SpatialTemplate.cpp: the current parameter set (``size x``, ``size y``, ``mu th``, ``sigma th hor``, ``mu r``,
    ``sigma r``; commits c505d9d, 0acb2f8) or the older one (``invert sides``, ``horizontal pattern``, the sizes,
    ``sigma th hor``, ``mu r``, ``sigma r``, ``sigma sigmoid fw``, ``sigmoid``; commit 58e892d) -> ``variant: gaussian_sigmoid``."""
    saved = {k for k, _ in p.obj.items() if k not in ("name", "comments", "ui")}
    old = bool(saved & _OLD_ONLY)
    keys = {**_OLD_TEMPLATE_KEYS, **dict.fromkeys(_OLD_TEMPLATE_FLAGS)} if old else _TEMPLATE_KEYS
    other = sorted(saved - set(keys) - ({"sigmoid"} if old else set()))
    if other:
        raise p.error(
            f"parameters {other}: neither parameter set of Cedar's SpatialTemplate (current: size x/y, mu th, sigma th hor, mu r, sigma r;"
            " older: invert sides, horizontal pattern, size x/y, sigma th hor, mu r, sigma r, sigma sigmoid fw, sigmoid)"
        )
    values = {k: p.num(k, d) for k, d in (_OLD_TEMPLATE_KEYS if old else _TEMPLATE_KEYS).items()}
    if values["sigma th hor"] <= 0 or values["sigma r"] <= 0:
        raise p.error("`sigma th hor` and `sigma r` must be > 0 (Cedar divides by them)")
    spec = {"kind": "spatial_template", "shape": list(_template_shape(p)), "sigma_theta": number(values["sigma th hor"]),
            "mu_r": number(values["mu r"]), "sigma_r": number(values["sigma r"])}
    if not old:
        return Built(spec | {"mu_theta": number(values["mu th"])})
    if not 0 <= values["sigma sigmoid fw"] <= 1:
        raise p.error(f"`sigma sigmoid fw` = {values['sigma sigmoid fw']:g}: Cedar limits it to [0, 1]")
    spec |= {"variant": "gaussian_sigmoid", "invert_sides": p.flag("invert sides", False), "horizontal": p.flag("horizontal pattern", False),
             "sigmoid_weight": number(values["sigma sigmoid fw"]), "sigmoid": sigmoid(p, p.raw("sigmoid"), FIELD_SIGMOID)}
    return Built(spec, "the older SpatialTemplate's parameters (invert sides, horizontal pattern, sigma sigmoid fw, sigmoid): variant gaussian_sigmoid")


def _template_shape(p: Params) -> Shape:
    default = 10 if {k for k, _ in p.obj.items()} & _OLD_ONLY else 50  # the older SpatialTemplate's sizes default to 10
    shape = (p.count("size x", default), p.count("size y", default))
    if min(shape) < 2:
        raise p.error(f"`size x` x `size y` = {shape[0]} x {shape[1]}: dfc's spatial_template is 2-D (both sizes >= 2)")
    return shape


def _space_to_rate_code(p: Params, ctx: Context) -> Built:
    """SpaceToRateCode.cpp: ``tau`` (a time, 100 ms; a plain number in files of a Cedar before time units: ms, as
    the fields' time scale), ``lowerLimit`` (0), ``upperLimit`` (1), ``jump to fixed point``; 1-D input only."""
    if len(ctx.in_shape) != 1 or ctx.in_shape[0] < 2:
        raise p.error(f"a {len(ctx.in_shape)}-D input of {list(ctx.in_shape)}: Cedar's SpaceToRateCode reads a 1-D input (at least 2 cells)")
    if p.flag("use cyclic mean", False):
        raise p.error("`use cyclic mean` true (the cyclic mean of Cedar's cyclicMean, a Taylor-series approximation) is not supported yet")
    text, note = str(p.raw("tau", "100 ms")), ""
    try:
        tau = parse_duration_ms(text)
    except UnitError:
        tau = p.num("tau", 100)
        note = f"`tau` {text!r} has no unit (a Cedar before time units): milliseconds, as the fields' time scale"
    if tau <= 0:
        raise p.error(f"`tau` {text!r} must be > 0")
    spec = {"kind": "space_to_rate_code", "size": ctx.in_shape[0], "tau": format_duration(tau), "lower": number(p.num("lowerLimit", 0)),
            "upper": number(p.num("upperLimit", 1))}
    if p.flag("jump to fixed point", False):
        spec["jump"] = True
    return Built(spec, note)


def _scalars_to_vector(p: Params, ctx: Context) -> Built:
    """ScalarsToVector.cpp: the N x 1 column of its 0-D inputs ``scalar 0`` .. ``scalar N-1`` (0 where unconnected)."""
    return Built({"kind": "scalars_to_vector", "size": _vector_size(p)})


def _v2s_size(p: Params) -> int:
    return _vector_size(p, 3)  # VectorToScalars' default


def _vector_to_scalars(p: Params, ctx: Context) -> Built:
    """VectorToScalars.cpp: output ``scalar i`` = entry i of the N x 1 ``input vector`` (N = ``number of vector
    entries``, default 3). dfc: the step is a `sum` of its input, each connected output a one-cell `matrix_slice`
    of it with `squeeze` (0-D)."""
    n = _v2s_size(p)
    shape = (n,) if n > 1 else ()
    if "input vector" in ctx.slots and ctx.in_shape != shape:
        raise p.error(f"its input gives {list(ctx.in_shape)}, but `number of vector entries` is {n}: Cedar's VectorToScalars needs an input of {n} entries")
    entries = {f"scalar {i}": {"kind": "matrix_slice", "lower": [i], "upper": [i + 1], "squeeze": True} if n > 1 else {"kind": "sum"} for i in range(n)}
    return Built({"kind": "sum", "shape": list(shape)}, "each output `scalar i` is an element of its own: a one-cell matrix_slice of this one", entries)


def _rate_to_space_code(p: Params, ctx: Context) -> Built:
    """RateMatrixToSpaceCode.cpp: ``lower limit`` (0), ``upper limit`` (1; reset to lower + 0.1 when equal, as Cedar
    does), ``number of bins`` (10); the ``bin map`` 1-D or 2-D, ``values`` of its size."""
    if not 1 <= len(ctx.in_shape) <= 2:
        raise p.error(f"a bin map of {list(ctx.in_shape)}: Cedar's RateMatrixToSpaceCode takes a 1-D or 2-D bin map")
    values = ctx.slots.get("values", [])
    if values and values[0] != ctx.in_shape:
        raise p.error(f"`values` of {list(values[0])} for a bin map of {list(ctx.in_shape)}: Cedar needs the same size (its input check)")
    lower, upper, note = p.num("lower limit", 0), p.num("upper limit", 1), ""
    if lower == upper:
        upper, note = lower + 0.1, f"`upper limit` equal to `lower limit`: reset to {lower + 0.1:g}, as Cedar does"
    return Built({"kind": "rate_to_space_code", "bins": _bins(p), "lower": number(lower), "upper": number(upper)}, note)


def _bins(p: Params) -> int:
    bins = p.count("number of bins", 10)
    if bins < 1:
        raise p.error("`number of bins` must be >= 1")
    return bins


def _scalar_division(p: Params, ctx: Context) -> Built:
    """ScalarDivision.cpp: ``treat division by zero`` (true), ``zero divisor replacement`` (1e-6)."""
    spec: dict = {"kind": "scalar_division", "replacement": number(p.num("zero divisor replacement", 1e-6))}
    if not p.flag("treat division by zero", True):
        spec["treat_zero"] = False
    elif spec["replacement"] == 0:
        raise p.error("`zero divisor replacement` 0 divides by zero")
    return Built(spec)


def _switch(p: Params, ctx: Context) -> Built:
    """Switch.cpp: ``make binary`` (false): the factor's sign."""
    return Built({"kind": "switch", **({"binary": True} if p.flag("make binary", False) else {})})


def _linear_dynamics(p: Params, ctx: Context) -> Built:
    """LinearDynamics.cpp: -lambda (s - fixed point) = a linear transfer function, factor -lambda, offset lambda s_des."""
    lam, fixed = p.num("lambda", 0.0), p.num("fixed point", 0.0)
    sigmoid = {"kind": "linear", "factor": number(-lam), "offset": number(lam * fixed)}
    return Built({"kind": "transfer_function", "sigmoid": sigmoid}, "Cedar LinearDynamics: -lambda (s - fixed point)")


def _sinus_dynamics(p: Params, ctx: Context) -> Built:
    """SinusDynamics.cpp: -lambda sin(phi); the ``fixed point`` some files carry is not read by Cedar (commit 0a961ae)."""
    p.raw("fixed point")  # read, so that it is not reported as an unknown parameter; Cedar ignores it
    return Built({"kind": "sine", "factor": number(-p.num("lambda", 0.0))}, "Cedar SinusDynamics: -lambda sin(angle)")


LIBRARY: dict[str, Class] = {}
for _name in _aliases("Norm"):
    LIBRARY[_name] = Class("norm", {"input": "input"}, ("output",), lambda p, ctx: Built({"kind": "norm"}), out_shape=lambda p, shape: ())
for _name in _aliases("Switch"):
    LIBRARY[_name] = Class("switch", {"input 1": "input", "input 2": "other", "factor": "factor"}, ("mixture",), _switch)
for _name in _aliases("LinearDynamics"):
    LIBRARY[_name] = Class("transfer_function", {"speed": "input"}, ("acceleration",), _linear_dynamics)
for _name in _aliases("SinusDynamics"):
    LIBRARY[_name] = Class("sine", {"angle": "input"}, ("angle change",), _sinus_dynamics)
for _name in _aliases("ScalarDivision"):
    LIBRARY[_name] = Class("scalar_division", {"matrix": "input", "divisor": "divisor"}, ("result",), _scalar_division)
LIBRARY["cedar.dynamics.RateMatrixToSpaceCode"] = Class("rate_to_space_code", {"bin map": "input", "values": "values"}, ("output",), _rate_to_space_code,
                                                        out_shape=lambda p, s: tuple(s) + (_bins(p),))
for _name in _aliases("VectorToScalars"):
    LIBRARY[_name] = Class("sum", {"input vector": "input"}, tuple(f"scalar {i}" for i in range(255)), _vector_to_scalars, out_shape=lambda p, s: (),
                           per_output=True, input_shape=lambda p: (_v2s_size(p),) if _v2s_size(p) > 1 else ())
for _name in _aliases("ScalarsToVector"):
    LIBRARY[_name] = Class("scalars_to_vector", {f"scalar {i}": f"scalar_{i}" for i in range(255)}, ("vector",), _scalars_to_vector,
                           lambda p: (_vector_size(p),) if _vector_size(p) > 1 else ())
LIBRARY["cedar.dynamics.SpaceToRateCode"] = Class("space_to_rate_code", {"input": "input"}, ("output",), _space_to_rate_code, lambda p: (), looped=True)
for _name in ("cedar.processing.sources.SpatialTemplate", "cedar.processing.source.SpatialTemplate"):
    LIBRARY[_name] = Class("spatial_template", {}, ("spatial pattern",), _spatial_template, _template_shape)
for _name in _aliases("MatrixSlice"):
    LIBRARY[_name] = Class("matrix_slice", {"matrix": "input"}, ("slice",), _matrix_slice, out_shape=slice_shape)
for _name in _aliases("Threshold"):
    LIBRARY[_name] = Class("threshold", {"input": "input"}, ("thresholded input",), _threshold)
for _name in _aliases("Normalization"):
    LIBRARY[_name] = Class("normalization", {"input": "input"}, ("normalized input",), _normalization)
for _name in _aliases("RemoveMean"):
    LIBRARY[_name] = Class("remove_mean", {"matrix": "input"}, ("mean-free matrix",), _remove_mean)
for _name in _aliases("ConstVector"):
    LIBRARY[_name] = Class("const_vector", {}, ("vector",), _const_vector, lambda p: (_vector_size(p),) if _vector_size(p) > 1 else ())
for _name in ("cedar.processing.sources.ConstMatrix", "cedar.processing.source.ConstMatrix"):  # the second: Cedar's deprecated id
    LIBRARY[_name] = Class("boost", {}, ("matrix",), _const_matrix, _const_matrix_shape)
for _name in ("cedar.processing.sources.BoxInput", "cedar.processing.source.BoxInput"):  # the second: Cedar's deprecated id
    LIBRARY[_name] = Class("box_input", {}, ("box input",), _box_input, source_shape)
for _name in (*_aliases("TransferFunction"), *_aliases("Sigmoid")):
    LIBRARY[_name] = Class("transfer_function", {"input": "input"}, ("sigmoided output",), _transfer_function)
for _name in _aliases("Flip"):
    LIBRARY[_name] = Class("flip", {"input": "input"}, ("output",), _flip)
for _name in _aliases("Resize"):
    LIBRARY[_name] = Class("resize", {"input": "input"}, ("output",), _resize, out_shape=resize_size)
for _name in _aliases("ComponentMultiply"):
    LIBRARY[_name] = Class("product", {"operands": "input"}, ("product",), _product, multi=("operands",))
for _name in _aliases("MatrixTypeConverter"):
    LIBRARY[_name] = Class("sum", {"matrix": "input"}, ("converted matrix",), _cast)


# ----------------------------------------------------------------------------------------------
# Steps with no meaning off the robot -> ports (role, Cedar source)

_IO = {
    "sources.Picture": ("an image read from a file (`PictureGrabber` filename)", "cedar/processing/sources/Picture.cpp"),
    "sources.Camera": ("camera frames", "cedar/processing/sources/Camera.cpp"),
    "sources.CameraStream": ("camera frames from a stream", "cedar/processing/sources/CameraStream.cpp"),
    "sources.VirtualCamera": ("frames of a simulated camera", "cedar/processing/sources/VirtualCamera.cpp"),
    "sources.RealSense": ("RealSense depth frames", "cedar/processing/sources/RealSense.cpp"),
    "sources.Video": ("video frames", "cedar/processing/sources/Video.cpp"),
    "sources.TCPReader": ("a matrix received over TCP", "cedar/processing/sources/TCPReader.cpp"),
    "sources.NetReader": ("a matrix received over the network (YARP)", "cedar/processing/sources/NetReader.cpp"),
    "sinks.TCPWriter": ("sends its input over TCP", "cedar/processing/sinks/TCPWriter.cpp"),
    "sources.LocalReader": ("a matrix shared by another process on this machine", "cedar/processing/sources/LocalReader.cpp"),
    "sinks.NetWriter": ("sends its input over the network (YARP)", "cedar/processing/sinks/NetWriter.cpp"),
    "sinks.LocalWriter": ("shares its input with another process on this machine", "cedar/processing/sinks/LocalWriter.cpp"),
    "sinks.VideoSink": ("writes its input to a video file", "cedar/processing/sinks/VideoSink.cpp"),
    "steps.NetWriter": ("sends its input over the network (YARP)", "cedar/processing/steps/NetWriter.cpp"),
    "steps.ChannelSplit": ("splits a colour image into its channels", "cedar/processing/steps/ChannelSplit.cpp"),
    "steps.ChannelMerge": ("merges channels into a colour image", "cedar/processing/steps/ChannelMerge.cpp"),
    "steps.ColorConversion": ("converts a colour image (`source type` -> `target type`)", "cedar/processing/steps/ColorConversion.cpp"),
    "steps.Component": ("reads or drives a robot component (joint angles, velocities)", "cedar/processing/steps/Component.cpp"),
    "steps.ForwardKinematics": ("the end effector's pose from a robot arm's kinematic chain", "cedar/processing/steps/ForwardKinematics.cpp"),
    "steps.PseudoInverseKinematics": ("joint velocities from a robot arm's Jacobian", "cedar/processing/steps/PseudoInverseKinematics.cpp"),
    "steps.RotationOnPlane": ("the end effector's heading towards a target, from a robot arm's kinematic chain", "cedar/processing/steps/RotationOnPlane.cpp"),
}
PORT_CLASSES: dict[str, tuple[str, str]] = {}
for _key, _value in _IO.items():
    PORT_CLASSES[f"cedar.processing.{_key}"] = _value
    if _key.startswith("steps."):
        PORT_CLASSES[f"cedar.processing.{_key[6:]}"] = _value


def is_port_class(cls: str) -> bool:
    """An I/O step of Cedar's, a device step, or a plugin with a dotted id outside Cedar's own namespaces."""
    return cls in PORT_CLASSES or cls.startswith("cedar.dev.") or ("." in cls and not cls.startswith(CEDAR_NAMESPACES))


def port_role(cls: str) -> str:
    if cls in PORT_CLASSES:
        role, source = PORT_CLASSES[cls]
        return f": {role} (Cedar {source}); it has no meaning off the robot"
    return " (a plugin dfc does not know: its shape is inferred from its connections)"


# ----------------------------------------------------------------------------------------------
# Semantics written, dfc kind pending (the step-IR refactor)

_PENDING: dict[tuple[str, ...], tuple[str, str]] = {}
_PENDING_SOURCES: dict[str, tuple[str, str]] = {}
_PENDING_DYNAMICS: dict[str, tuple[str, str]] = {}
PENDING: dict[str, tuple[str, str]] = {}
for _names, _value in _PENDING.items():
    for _name in _names:
        for _alias in _aliases(_name):
            PENDING[_alias] = _value
for _name, _value in _PENDING_SOURCES.items():
    PENDING[f"cedar.processing.sources.{_name}"] = _value
    PENDING[f"cedar.processing.source.{_name}"] = _value  # Cedar's deprecated ids
for _name, _value in _PENDING_DYNAMICS.items():
    PENDING[f"cedar.dynamics.{_name}"] = _value


def pending_message(cls: str) -> str:
    function, source = PENDING[cls]
    return f"`{cls}` is not importable yet: its semantics are written (dfc.semantics.cedar.{function}, read from Cedar's {source}) but its dfc kind comes with the step-IR refactor"
