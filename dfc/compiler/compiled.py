"""A compiled architecture: the generated step function bound to its preallocated buffers.

    compiled = dfc.compile(architecture, dtype="float32", batch=4)
    compiled.reset(seeds=[1, 2, 3, 4]); compiled.step(); compiled.read("u")  # (4, 100)

``CompiledArchitecture`` and ``dfc.reference.ReferenceInterpreter`` share this interface (``Stepper``),
so the simulator, the tests and the benchmarks drive either one.
"""

from __future__ import annotations

import os
import time
import warnings
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from dfc.compiler.cbuild import BackgroundBuild, NativeUnavailable, build_in_background, cached_library, check_compiler, compiler, library_path
from dfc.compiler.codegen import ConvChoice, Generated, generate
from dfc.compiler.convolution import Strided
from dfc.compiler.native import NativePlan, NativeStep, noise_bindings, translate_plan
from dfc.compiler.sigmoid import sigmoid_form
from dfc.graph.network import Network
from dfc.graph.state import initial_value
from dfc.ir.views import numpy_view
from dfc.lang.kinds import KINDS, default_output
from dfc.semantics.noise import DEFAULT as NOISE_DEFAULT
from dfc.semantics.noise import NoiseSource, seeds_for


class CompiledArchitecture:
    """The generated step function of a network, with its buffers."""

    live_views = True
    """``read()`` returns views of the step's own buffers: they stay valid and change in place as it steps."""

    def __init__(self, network: Network, generated: Generated, batch: int, dtype: np.dtype, noise: str, seeds: Sequence[int], compile_seconds: float, native: Optional[bool] = None):
        self.network = network
        self.generated = generated
        self.batch = batch
        self.dtype = np.dtype(dtype)
        self.noise_method = noise
        self.compile_seconds = compile_seconds
        self.sigmoid_form = ""  # the logistic's form, set by compile_network (dfc/compiler/sigmoid.py)
        self.source = generated.source
        self.step_index = 0
        self.ns: dict[str, Any] = {}
        for name, buf in generated.buffers.items():
            dtype_ = np.bool_ if buf.boolean else self.dtype
            self.ns[name] = np.zeros(buf.shape, dtype_) if buf.zeroed else np.empty(buf.shape, dtype_)
        for name, (base, index) in generated.views.items():
            self.ns[name] = numpy_view(self.ns[base], index)
        for name, value in generated.constants.items():
            if not isinstance(value, Strided):
                self.ns[name] = value.astype(self.dtype) if isinstance(value, np.ndarray) and value.dtype.kind == "f" else value
        for name in generated.aliases:
            self.ns[name] = self._resolve_alias(name)
        for name, value in generated.constants.items():
            if isinstance(value, Strided):
                self.ns[name] = value.build(self.ns)
        self.noise = NoiseSource(seeds, self.dtype, noise)
        for request in generated.noise:
            if request.members:
                self.ns[request.name] = self.noise.scalar_group([p for p, _ in request.members], [q for _, q in request.members])
            else:
                self.ns[request.name] = self.noise.adder(request.path, request.shape, request.scale)
        self._step, self._outputs = self._bind(generated.source, "")
        self.native: Optional[NativeStep] = None
        self._building: Optional[tuple[NativePlan, BackgroundBuild]] = None
        if native_wanted(native):
            self._accelerate(required=bool(native))
        self._ports = {n.id: n for n in network.nodes.values() if n.kind == "input_port" and n.element is not None and not n.element.module}
        self._port_arrays: dict[str, np.ndarray] = {}
        self._port_values: dict[str, np.ndarray] = {}  # port -> the read-only array it last copied
        self.reset(seeds)

    def _bind(self, source: str, kind: str) -> tuple[Any, Any]:
        name = self.network.architecture.name
        module: dict[str, Any] = {"__name__": f"dfc_generated_{name}"}
        exec(compile(source, f"<dfc {kind}step of {name}>", "exec"), module)  # noqa: S102 - dfc's own step source
        return module["bind"](self.ns)

    def _accelerate(self, required: bool) -> None:
        """Translate the step into kernels. A cached library is used at once; otherwise ``required`` builds
        it now, and the default builds it on a thread while the NumPy step runs (``_poll_native``)."""
        try:
            plan = self.native_plan()
            library = cached_library(plan.c_source)
            if library is None:
                check_compiler()  # a missing or broken compiler is known now, not after the run has started
                if not required:
                    self._building = (plan, build_in_background(plan.c_source))
                    return
                library = library_path(plan.c_source)
            self._use(plan.bind(library, self.ns))
        except NativeUnavailable as exc:
            if required:
                raise
            _native_off(exc, stacklevel=5)

    def native_plan(self) -> NativePlan:
        """The C backend's kernels of this step and the Python step calling them (no compiler, no build): the
        plan's operations translated on their symbolic views, with this step's noise adders."""
        keep = set(self.generated.reads.values()) | set(self.state_names())
        return translate_plan(self.generated.plan, noise_bindings(self.generated.plan, self.ns), self.network.architecture.name, keep)

    def _use(self, native: NativeStep) -> None:
        """Step with the kernels from now on: the same buffers, and results bit-identical to the NumPy step's."""
        self.native = native
        self.ns.update(native.namespace)
        self._step, self._outputs = self._bind(native.python_source, "native ")

    def _poll_native(self) -> None:
        plan, build = self._building  # type: ignore[misc]
        if not build.done():
            return
        self._building = None
        try:
            self._use(plan.bind(build.result(), self.ns))
        except (NativeUnavailable, OSError, AttributeError) as exc:  # the build failed, or its library will not load
            _native_off(exc, stacklevel=4)

    @property
    def native_building(self) -> bool:
        """The kernels' library is being built; the NumPy step runs until it is ready (between two steps)."""
        return self._building is not None

    def wait_native(self, timeout: Optional[float] = None) -> bool:
        """Wait for a library being built and step with it from now on; True when the kernels are on."""
        if self._building is not None:
            try:
                self._building[1].result(timeout)
            except (NativeUnavailable, TimeoutError):
                pass  # a failed build warns in _poll_native; an unfinished one stays pending
            self._poll_native()
        return self.native is not None

    def _resolve_alias(self, name: str) -> np.ndarray:
        seen = set()
        while name in self.generated.aliases and name not in seen:
            seen.add(name)
            name = self.generated.aliases[name]
        return self.ns[name]

    # ------------------------------------------------------------------------------------------
    @property
    def convolutions(self) -> list[ConvChoice]:
        return self.generated.convolutions

    def state_names(self) -> list[str]:
        return [n for n, b in self.generated.buffers.items() if b.role in ("state", "port")]

    def reset(self, seeds: Optional[Sequence[int]] = None) -> None:
        """Back to the initial state; with ``seeds``, the noise restarts from those seeds."""
        self._port_values = {}
        for name, buf in self.generated.buffers.items():
            if buf.role != "constant":
                self.ns[name][...] = 0
        for node in self.network.nodes.values():
            if node.kind in KINDS and "activation" in KINDS[node.kind].state:
                self.read(node.id, "activation")[...] = initial_value(node)
        for name, value in self.generated.initial.items():
            self.ns[name][...] = value
        if seeds is not None:
            self.noise.reseed(list(seeds))
        else:
            self.noise.reseed(self.noise.seeds)
        self.step_index = 0
        self._outputs()

    def refresh_outputs(self) -> None:
        """Recompute the fields' outputs f(u) (and what the step knows of the Hebbian weights) after writing a
        state buffer directly (``read(x, "activation")``, ``read(w, "weights")``)."""
        self._count_rows()
        self._outputs()

    def _count_rows(self) -> None:
        """The bound on every Hebbian W's nonzero rows (its readout multiplies the rows below it), from W."""
        for bound, weights, rows in self.generated.row_bounds.values():
            W = self.ns[weights].reshape(self.batch, rows, -1)
            nonzero = np.flatnonzero(W.any(axis=(0, 2)))
            self.ns[bound][...] = nonzero[-1] + 1 if nonzero.size else 0

    def step(self) -> None:
        if self._building is not None:
            self._poll_native()
        first = self.step_index == 0
        if first:  # a state written before the first step (reset, load, a test) is current
            self._count_rows()
        self._step(first)
        self.step_index += 1

    def run(self, steps: int) -> None:
        while self._building is not None and steps > 0:
            self.step()
            steps -= 1
        fn = self._step
        if self.step_index == 0 and steps:
            self._count_rows()
            fn(True)
            self.step_index += 1
            steps -= 1
        for _ in range(steps):
            fn(False)
        self.step_index += steps

    # ------------------------------------------------------------------------------------------
    def location(self, element: str, output: Optional[str] = None) -> str:
        node = self.network.nodes.get(element)
        if node is None:
            raise KeyError(f"no element `{element}`")
        if output is None:
            output = default_output(node.kind) if node.kind in KINDS else "output"
        key = (element, output)
        if key not in self.generated.reads:
            options = sorted(o for (e, o) in self.generated.reads if e == element)
            raise KeyError(f"`{element}` has no output `{output}`; it has {', '.join(options)}")
        name = self.generated.reads[key]
        if name not in self.ns:
            raise KeyError(f"`{element}`.{output} is not computed by this architecture (nothing reads it)")
        return name

    def read(self, element: str, output: Optional[str] = None) -> np.ndarray:
        """The live (B, *shape) array of an element's output (a view: copy it to keep it). After writing a state
        through it (an activation, Hebbian weights) call ``refresh_outputs()``, unless the next step is the first.
        A port written through it is overwritten by the next ``set_input`` of a new value (see ``set_input``)."""
        self._port_values.pop(element, None)  # a port's live array may be written through this view
        return self.ns[self.location(element, output)]

    def set_input(self, port: str, value: Any) -> None:
        """Write a port's value: (B, *shape), or anything broadcasting to it (a scalar, one instance).

        A read-only array that owns its data is taken as immutable: given again (the same object), it is not
        copied again. Do not make such an array writeable again and change it."""
        target = self._port_arrays.get(port)
        if target is None:  # a world sets every port every step: resolve each once
            if port not in self._ports:
                raise KeyError(f"`{port}` is not a top-level input port; ports: {', '.join(sorted(self._ports)) or 'none'}")
            target = self._port_arrays[port] = self.read(port, "output")
        if value is self._port_values.get(port):
            return  # the same read-only array as last time (a world's unchanged sensor): already there
        np.copyto(target, value, casting="unsafe")
        if isinstance(value, np.ndarray) and not value.flags.writeable and value.base is None:
            self._port_values[port] = value
        else:
            self._port_values.pop(port, None)

    @property
    def input_ports(self) -> Mapping[str, Any]:
        return self._ports

    def state_dict(self) -> dict[str, Any]:
        """Everything a resumed run needs to continue bit-identically."""
        state = {name: self.ns[name].copy() for name in self.state_names()}
        return {"buffers": state, "noise": self.noise.state(), "step_index": self.step_index, "seeds": list(self.noise.seeds)}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self._port_values = {}
        for name, value in state["buffers"].items():
            if name not in self.ns:
                raise KeyError(f"the checkpoint has a buffer `{name}` this architecture does not have")
            np.copyto(self.ns[name], value)
        self.noise.reseed(state["seeds"])
        self.noise.set_state(state["noise"])
        self.step_index = int(state["step_index"])
        self._count_rows()
        self._outputs()


def _native_off(exc: Exception, stacklevel: int) -> None:
    warnings.warn(f"dfc: the native kernels are off ({exc}); running the NumPy step", RuntimeWarning, stacklevel=stacklevel)


def native_wanted(native: Optional[bool]) -> bool:
    """``native``: True (required), False (off) or None (on unless ``$DFC_NATIVE`` is 0)."""
    return bool(native) or (native is None and os.environ.get("DFC_NATIVE", "1") != "0")


def compile_network(network: Network, dtype: Any = None, batch: int = 1, seed: Optional[int] = None, seeds: Optional[Sequence[int]] = None, noise: str = NOISE_DEFAULT, convolution: Optional[str] = None, native: Optional[bool] = None, sigmoid: Optional[str] = None) -> CompiledArchitecture:
    """``sigmoid``: "exp" (the default) or "tanh", the two forms of the logistic, which round differently
    (dfc/compiler/sigmoid.py); None: ``$DFC_SIGMOID`` or the default."""
    start = time.perf_counter()
    form = sigmoid_form(sigmoid)
    dtype_ = np.dtype(dtype or network.architecture.dtype)
    # a step that will run native kernels may use the `taps` convolution (slow as NumPy, fast as C)
    taps = native_wanted(native) and compiler() is not None
    generated = generate(network, batch=batch, dtype=dtype_, convolution=convolution, native=taps, sigmoid=form)
    run_seeds = seeds_for(network.architecture.seed if seed is None else seed, batch, seeds)
    compiled = CompiledArchitecture(network, generated, batch, dtype_, noise, run_seeds, 0.0, native)
    if taps and compiled.native is None and not compiled.native_building:  # no working compiler (warned): plan again for NumPy alone
        generated = generate(network, batch=batch, dtype=dtype_, convolution=convolution, native=False, sigmoid=form)
        compiled = CompiledArchitecture(network, generated, batch, dtype_, noise, run_seeds, 0.0, False)
    compiled.compile_seconds = time.perf_counter() - start
    compiled.sigmoid_form = form
    return compiled
