"""dfc: a declarative language and compiler for Dynamic Field Theory architectures.

    import dfc
    arch = dfc.load("examples/detection.yaml", overrides=["u.tau=50 ms"])
    sim = dfc.Simulator(dfc.compile(arch, dtype="float32"))
    sim.run(duration="2 s")

The pipeline flows one way: YAML -> ``dfc.lang`` (parsed, validated model) -> ``dfc.graph`` (resolved
graph with shapes) -> ``dfc.compiler`` (plan and generated step function) -> ``dfc.runtime``
(simulator, recordings) -> ``dfc.adapters`` (worlds).
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

from dfc.version import __version__
from dfc.lang.diagnostics import Diagnostic, DiagnosticError, Diagnostics
from dfc.lang.loader import load
from dfc.lang.model import Architecture


def network(source: Union[str, Architecture], overrides: Optional[list[str]] = None, presets: Optional[list[str]] = None):
    """The resolved graph of an architecture (a path or an ``Architecture``)."""
    from dfc.graph.network import build_network

    arch = load(source, overrides, presets) if isinstance(source, str) or hasattr(source, "__fspath__") else source
    return build_network(arch)


def compile(  # noqa: A001 - the natural name for a compiler entry point
    architecture: Any,
    dtype: Any = None,
    batch: int = 1,
    seed: Optional[int] = None,
    seeds: Optional[Sequence[int]] = None,
    noise: str = "philox",
    convolution: Optional[str] = None,
    native: Optional[bool] = None,
):
    """Compile an architecture (path, ``Architecture`` or network) into a ``CompiledArchitecture``.

    ``native``: run the element-wise statements as C kernels (dfc/compiler/native.py; bit-identical to
    the NumPy step). None (default) uses them when a C compiler works and ``$DFC_NATIVE`` is not 0;
    True requires them; False runs the NumPy step alone."""
    from dfc.compiler.compiled import compile_network
    from dfc.graph.network import Network

    net = architecture if isinstance(architecture, Network) else network(architecture)
    return compile_network(net, dtype=dtype, batch=batch, seed=seed, seeds=seeds, noise=noise, convolution=convolution, native=native)


def __getattr__(name: str) -> Any:
    if name == "Simulator":
        from dfc.runtime.simulator import Simulator

        return Simulator
    if name == "ReferenceInterpreter":
        from dfc.reference import ReferenceInterpreter

        return ReferenceInterpreter
    raise AttributeError(name)


__all__ = ["Architecture", "Diagnostic", "DiagnosticError", "Diagnostics", "compile", "load", "network", "__version__"]
