"""Cedar step classes -> dfc element kinds, with Cedar's numerics (see docs/import-cedar.md).

``CLASSES`` lists what each importable class becomes: its input slots (Cedar slot -> dfc slot), output
slots (Cedar slot -> dfc output), its shape rule and the builder of its dfc element. ``PLUGINS`` lists
the paper's ROS-side plugins, which become ports; any other class id without a dot is taken to be a
plugin too (its ports come from its connections). A dotted class id not listed is an error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from pydantic import TypeAdapter

from dfc.semantics.kernels import centre_value, kernel_terms
from dfc.io.cedar_classes import Built, Class, Context, Shape
from dfc.io.cedar_json import Obj, Step
from dfc.io.cedar_library import LIBRARY, is_port_class, source_shape
from dfc.io.cedar_params import (
    DEFAULT_GAUSS,
    FIELD_SIGMOID,
    PRESHAPE_SIGMOID,
    UINT_MAX,
    Params,
    convolution_settings,
    kernel,
    kernels,
    number,
    sigmoid,
)
from dfc.ir.lower.sources import gauss_input_value
from dfc.lang.schema import GaussInputElement, KernelSpec
from dfc.units import format_duration

_KERNEL = TypeAdapter(KernelSpec)


def _ms(value: float) -> str:
    return format_duration(float(value))


def _field_shape(p: Params) -> Shape:
    return tuple(p.sizes())


def _field(p: Params, ctx: Context) -> Built:
    shape = p.sizes()
    for key in ("multiplicative noise (input)", "multiplicative noise (activation)"):
        if p.flag(key, False):
            raise p.error(f"`{key}` is not supported (dfc's field noise is additive)")
    noise_kernel = p.raw("noise correlation kernel")
    if noise_kernel is not None and p.num("amplitude", 1, noise_kernel) != 0:
        raise p.error("a `noise correlation kernel` with non-zero amplitude is not supported (Cedar adds it to the sigmoid's argument)")
    lateral = (
        kernels(p, p.raw("lateral kernels"), len(shape), "lateral")
        if "lateral kernels" in p.obj
        else [kernel(p, "cedar.aux.kernel.Gauss", DEFAULT_GAUSS, max(len(shape), 1), "default lateral kernel")]
    )
    border = convolution_settings(p, p.raw("lateral kernel convolution"), "lateral kernel convolution")
    spec: dict[str, Any] = {
        "kind": "field",
        "shape": shape,
        "tau": _ms(p.num("time scale", 100)),
        "resting_level": number(p.num("resting level", -5)),
        "sigmoid": sigmoid(p, p.raw("sigmoid"), FIELD_SIGMOID),
        "lateral": lateral,
    }
    if border != "zero":
        spec["border"] = border
    spec["global_inhibition"] = number(p.num("global inhibition", -0.01))
    spec["noise"] = number(p.num("input noise gain", 0.1))
    note = ""
    if not shape and lateral:
        c = sum(centre_value(kernel_terms(_KERNEL.validate_python(k), (), border), border) for k in lateral)
        note = f"0-D node: self-excitation {c:.4g}·f(u) from its lateral kernel"
    return Built(spec, note)


def _preshape(custom: bool) -> Callable[[Params, Context], Built]:
    def build(p: Params, ctx: Context) -> Built:
        spec: dict[str, Any] = {
            "kind": "memory_trace",
            "shape": p.sizes(),
            "tau_build": _ms(p.num("time scale build up", 100)),
            "tau_decay": _ms(p.num("time scale decay", 1000)),
            "sigmoid": sigmoid(p, p.raw("sigmoid"), PRESHAPE_SIGMOID),
        }
        if not custom:
            return Built(spec)
        choice = p.count("choice", 0)
        if choice != 1:
            raise p.error(f"`choice` {choice} of the custom Preshape is not supported (choice 1 is; choice 0 decays with f instead of 1 - f, choice >= 2 uses a matrix product)")
        spec["gate_threshold"] = 0.1
        return Built(spec, "custom Preshape, choice 1: frozen while the peak detector is <= 0.1")

    return build


def _boost(p: Params, ctx: Context) -> Built:
    active = p.flag("active", False)
    note = "saved inactive: outputs 0" if not active else ""
    if p.flag("deactivate on reset", False):
        note = (note + "; " if note else "") + "`deactivate on reset` has no dfc counterpart"
    return Built({"kind": "boost", "amplitude": number(p.num("strength", 1)), "active": active}, note)


def _gauss_input(p: Params, ctx: Context) -> Built:
    shape = p.sizes(default_dim=2)
    if not shape:
        raise p.error("a GaussInput needs dimensionality >= 1")
    centers = p.vector("centers", [24.0] * len(shape))
    sigmas = p.vector("sigma", [3.0] * len(shape))
    for key, values in (("centers", centers), ("sigma", sigmas)):
        if len(values) not in (1, len(shape)):
            raise p.error(f"`{key}` has {len(values)} values for dimensionality {len(shape)}")
    if any(s <= 0 for s in sigmas):
        raise p.error("`sigma` must be > 0")
    spec = {
        "kind": "gauss_input",
        "shape": shape,
        "center": [number(c) for c in centers],
        "sigma": [number(s) for s in sigmas],
        "amplitude": number(p.num("amplitude", 1)),
        "cyclic": p.flag("cyclic", False),
    }
    if not source_shape(p):  # one cell: Cedar's 1 x 1 matrix is 0-D (cedar/auxiliaries/math/tools.h getDimensionalityOf)
        value = gauss_input_value(GaussInputElement(**spec)).flat[0]
        return Built({"kind": "boost", "amplitude": number(float(value))}, "one cell: Cedar's 1 x 1 matrix is 0-D; a dfc `boost` of its value")
    return Built(spec)


def _gain(p: Params, ctx: Context) -> Built:
    return Built({"kind": "gain", "factor": number(p.num("gain factor", 1))})


COMPRESSIONS = {"SUM": "sum", "AVERAGE": "mean", "MAXIMUM": "max", "MINIMUM": "min"}


def projection_mapping(p: Params) -> list[Any]:
    """``dimension mapping`` {"0": "4294967295", "1": "0"} -> ["drop", 0] (UINT_MAX drops a dimension)."""
    pairs = p.raw("dimension mapping")
    items = list(pairs.items()) if hasattr(pairs, "items") else []
    try:
        indexed = sorted((int(k), int(float(v))) for k, v in items)
    except (TypeError, ValueError):
        raise p.error(f"`dimension mapping` {dict(items)} is not a map of dimension indices") from None
    if [i for i, _ in indexed] != list(range(len(indexed))):
        raise p.error(f"`dimension mapping` keys {[i for i, _ in indexed]} are not 0..n-1")
    return ["drop" if m == UINT_MAX else m for _, m in indexed]


def projection_shape(p: Params, in_shape: Shape) -> Shape:
    """Cedar's output shape: mapped dimensions keep the input's size, new ones take `output dimension sizes`."""
    mapping = projection_mapping(p)
    out_dims = p.count("output dimensionality", 1)
    if len(mapping) != len(in_shape):
        raise p.error(f"`dimension mapping` has {len(mapping)} entries but the input has {len(in_shape)} dimension(s)")
    if out_dims > 3:
        raise p.error(f"output dimensionality {out_dims} is not supported (at most 3)")
    targets = [m for m in mapping if m != "drop"]
    if any(m >= out_dims for m in targets) or len(set(targets)) != len(targets):
        raise p.error(f"`dimension mapping` {mapping} does not fit output dimensionality {out_dims} (each output dimension at most once)")
    defaults = p.vector("output dimension sizes", [])
    shape: list[int] = []
    for d in range(out_dims):
        if d in targets:
            shape.append(in_shape[mapping.index(d)])
        elif d < len(defaults) and defaults[d] >= 1 and float(defaults[d]).is_integer():
            shape.append(int(defaults[d]))
        else:
            raise p.error(f"output dimension {d} is created by the projection but `output dimension sizes` gives it no size")
    return tuple(shape)


def _projection(p: Params, ctx: Context) -> Built:
    mapping = projection_mapping(p)
    compression = p.text("compression type", "SUM")
    if compression not in COMPRESSIONS:
        raise p.error(f"compression type `{compression}` is not supported ({', '.join(COMPRESSIONS)} are)")
    shape = projection_shape(p, ctx.in_shape)
    note = ""
    if compression == "MAXIMUM" and len(ctx.in_shape) >= 3 and "drop" in mapping and not shape:
        note = "Cedar's 3-D max starts from DBL_MIN (all-negative input gives ~0); dfc takes the true max"
    return Built({"kind": "projection", "mapping": mapping, "compression": COMPRESSIONS[compression], "shape": list(shape)}, note)


def _convolution(p: Params, ctx: Context) -> Built:
    border = convolution_settings(p, p.raw("convolution"), "convolution")
    if "kernel" in ctx.slots:  # Convolution.cpp: a connected `kernel` input takes precedence over the kernel list
        kernel = ctx.slots["kernel"][0]
        if not kernel:
            return Built({"kind": "kernel_convolution", "kernel_shape": []}, "its `kernel` input is 0-D (a 1 x 1 matrix): the convolution is matrix times kernel")
        if len(kernel) != len(ctx.in_shape) or not 1 <= len(kernel) <= 2:
            raise p.error(
                f"a kernel input of {list(kernel)} for a `matrix` of {list(ctx.in_shape)}: dfc convolves by a computed kernel of the matrix's"
                " dimensionality, 1-D or 2-D (Cedar's OpenCV engine convolves at most 2-D)"
            )
        settings = p.raw("convolution")
        alternate = p.flag("alternate even kernel center", False, settings) if isinstance(settings, Obj) else False
        spec = {"kind": "kernel_convolution", "kernel_shape": list(kernel), "border": border, "alternate_even_centre": alternate}
        return Built(spec, f"convolution by its `kernel` input ({list(kernel)}), which takes precedence over the kernel list")
    kernel_list = kernels(p, p.raw("kernels"), len(ctx.in_shape), "convolution")
    if not kernel_list:
        return Built({"kind": "sum"}, "no kernels: Cedar copies the input (a dfc `sum` of one input)")
    spec: dict[str, Any] = {"kind": "convolution", "kernel": kernel_list}
    if border != "zero":
        spec["border"] = border
    return Built(spec)


def _sum(p: Params, ctx: Context) -> Built:
    return Built({"kind": "sum"})


def _iterative_boost(p: Params, ctx: Context) -> Built:
    step, limit = p.num("Boost Step", 0.005), p.num("Boost Limit", 1.0)
    rate = step / (ctx.tick_ms / 1000.0)
    spec = {"kind": "iterative_boost", "rate": f"{rate:.17g} /s", "limit": number(limit)}
    return Built(spec, f"Boost Step {step:g} per {format_duration(ctx.tick_ms)} tick = {rate:.6g} /s")


_PRESHAPE_IGNORED = {"inhibition": "the custom Preshape plugin accepts `inhibition` but its code ignores it (the summation is commented out)"}

CLASSES: dict[str, Class] = {
    "cedar.dynamics.NeuralField": Class("field", {"input": "input"}, ("sigmoided activation",), _field, _field_shape, multi=("input",), looped=True),
    "cedar.dynamics.Preshape": Class("memory_trace", {"input": "input", "peak detector": "gate"}, ("activation",), _preshape(False), _field_shape, looped=True),
    "Preshape": Class(
        "memory_trace", {"input": "input", "peak detector": "gate", "inhibition": None}, ("activation",), _preshape(True), _field_shape, looped=True, ignored=_PRESHAPE_IGNORED
    ),
    "cedar.processing.sources.Boost": Class("boost", {}, ("boost",), _boost, lambda p: ()),
    "cedar.processing.sources.GaussInput": Class("gauss_input", {}, ("Gauss input",), _gauss_input, source_shape),
    "cedar.processing.StaticGain": Class("gain", {"input": "input"}, ("output",), _gain),
    "cedar.processing.Projection": Class("projection", {"input": "input"}, ("output",), _projection, out_shape=projection_shape),
    "cedar.processing.steps.Convolution": Class("convolution", {"matrix": "input", "kernel": "kernel"}, ("result",), _convolution, shape_slot="matrix"),
    "cedar.processing.steps.Sum": Class("sum", {"terms": "input"}, ("sum",), _sum, multi=("terms",)),
    "IterativeBoost": Class("iterative_boost", {"peak stop": "stop", "ready": "ready"}, ("boost",), _iterative_boost, lambda p: (), looped=True),
}
CLASSES["cedar.processing.steps.StaticGain"] = CLASSES["cedar.processing.StaticGain"]
CLASSES["cedar.processing.steps.Projection"] = CLASSES["cedar.processing.Projection"]
CLASSES.update(LIBRARY)


def field_outputs(p: Params) -> tuple[str, ...]:
    """A NeuralField's connectable output slots: `activation` (u) only with `activation as output`."""
    if p.flag("activation as output", False):
        return ("sigmoided activation", "activation")
    return ("sigmoided activation",)


# ----------------------------------------------------------------------------------------------
# Plugins of the paper (ROS side): they become ports.


def _size(key: str, count: int) -> Callable[[Params], Shape]:
    return lambda p: (p.count(key, 100),) * count


@dataclass(frozen=True)
class Plugin:
    """A plugin's input slots (become output ports) and outputs with their shapes (become input ports)."""

    inputs: tuple[str, ...]
    outputs: dict[str, Callable[[Params], Shape]]
    role: str


PLUGINS: dict[str, Plugin] = {
    "RosFloat": Plugin((), {"Value": lambda p: ()}, "the last std_msgs/Float64 on `Topic name`"),
    "RosBool": Plugin((), {"Value": lambda p: ()}, "the last std_msgs/Bool on `Topic name` (1 or 0)"),
    "ErrorSubscriber": Plugin((), {"ObjectGoal": _size("Size Field ", 2)}, "a Gauss (sigma 3) of height `value` at (goal, object) of the last ErrorOG"),
    "RosGoalSubscriber": Plugin((), {"ObjectGoal": _size("Size Field ", 2)}, "Gauss bumps at (goal, object) of the last ListGoals"),
    "RosScene": Plugin((), {"Objects": _size("Size Field ", 1)}, "accumulated Gauss bumps at each object colour seen"),
    "PosToField": Plugin(
        ("1D",), {"Objects": lambda p: (p.count("Size Field Y", 100), p.count("Size Field X", 100))}, "the selected object's position as a Gauss on the workspace field"
    ),
    "MotorTwoDim": Plugin(("motor_cmd", "exploit"), {}, "publishes the motor peak as an end-effector target (explore or exploit topic)"),
    "RosFloatPublisher": Plugin(("value",), {}, "publishes its 0-D input on `Topic name`"),
    "RosDatas": Plugin(("goals",), {}, "publishes its input field as an image (data recording)"),
    "RosGoalPublisher": Plugin(("perception",), {}, "publishes the arg-max cell > 0.8 when it moved by >= 2 cells"),
    "RosGoalContPub": Plugin(("perception",), {}, "publishes the arg-max cell > 0.8 every tick"),
    "RosHebbian": Plugin(("goal", "explore", "exploit"), {}, "sends the goal field and explore/exploit to the Hebbian server"),
}


def is_plugin(cls: str) -> bool:
    """A class that becomes ports: one of the paper's plugins, any class id without a dot (plugins use bare
    class names), a Cedar I/O step with no meaning off the robot, or a dotted plugin id outside Cedar's own
    namespaces (``dfc.io.cedar_library.is_port_class``)."""
    return cls in PLUGINS or (cls not in CLASSES and ("." not in cls or is_port_class(cls)))


def plugin_settings(step: Step) -> str:
    """The plugin's parameters (topics, sizes) as text, for the port's description."""
    items = [(k.strip(), v) for k, v in step.params.items() if k not in ("name", "comments", "ui") and isinstance(v, str)]
    return ", ".join(f"{k}={v}" for k, v in items)
