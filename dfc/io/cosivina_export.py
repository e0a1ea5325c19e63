"""Export a dfc architecture as a cosivina_python settings file (the JSON ``Simulator(file=...)`` loads).

    exported = export_network(dfc.network("detection.yaml", ["u.sigmoid={kind: exp, beta: 4}"]))
    Path("detection.json").write_text(exported.json)   # DiagnosticError: what COSIVINA cannot express

The inverse of ``dfc import-cosivina``; docs/import-cosivina.md ("Export") has the table. In short:

* Time: one COSIVINA time unit is 1 ms (the importer's rule): ``deltaT`` = dt / 1 ms, ``tau`` = tau / 1 ms,
  so dt/tau, and with it every Euler step and the noise scaling q sqrt(dt)/tau, are unchanged.
* Elements: each dfc element and each step of a coupling becomes one COSIVINA element (the COSIVINA
  label is the dfc path, a coupling step is labelled ``from -> to``); a field's lateral kernels, global
  inhibition and noise become elements of their own (``u -> u``, ``u global``, ``u noise``).
* Kernels: one COSIVINA Gauss kernel per Gaussian part, on the window dfc samples: dfc's Cedar window
  (ceil(limit sigma) cells, made odd) is COSIVINA's half-range ceil(sigma cutoffFactor) for the
  cutoffFactor written; where COSIVINA would cap the window at the field, ``normalized`` is off and the
  amplitude divided by dfc's sum. Every kernel written is checked tap by tap against dfc's.
* Step order (COSIVINA steps elements in file order, each reading its inputs' current values): sources
  and every processing element first (in dfc's evaluation order; they read the fields before the fields
  are stepped, as dfc does), then the fields, then the elements that ``starts_silent`` (they read the
  stepped fields, so their value reaches the fields one step later, and is 0 on step 1).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any, Optional

from dfc.semantics.kernels import centre_value, kernel_terms
from dfc.graph.network import Network, Node, Signal
from dfc.io import cosivina_export_kernels as kx
from dfc.io.cosivina_source import plain
from dfc.lang.diagnostics import Diagnostics, Location
from dfc.lang.model import Step
from dfc.lang.schema import ExpSigmoid

Size = tuple[int, int]
PRE, FIELDS, LATE = 0, 1, 2  # phases of the COSIVINA step order


@dataclass(frozen=True)
class Out:
    """A COSIVINA component: element label, component, size (rows, columns)."""

    label: str
    component: str
    size: Size


@dataclass
class Written:
    """One COSIVINA element of the file."""

    label: str
    cls: str
    param: dict[str, Any]
    inputs: list[Out]
    rank: tuple[int, int, int]  # (phase, position in dfc's order, creation)
    dependent: bool  # its value depends on a field (not only on stimuli)
    location: Location


@dataclass
class Exported:
    """The JSON text, and what became of each dfc element and coupling step."""

    json: str
    rows: list[tuple[str, list[str]]]
    notes: list[str]
    element_count: int


def export_network(net: Network) -> Exported:
    """COSIVINA's JSON for ``net``; raises ``DiagnosticError`` naming everything COSIVINA cannot express."""
    ex = _Exporter(net)
    ex.run()
    ex.diag.raise_if_errors()
    written = sorted(ex.elements, key=lambda w: w.rank)
    elements = [{"label": w.label, "class": w.cls, "param": _matlab(w.param), "nInputs": len(w.inputs), "input": _inputs(w.inputs)} for w in written]
    head = {"deltaT": plain(net.dt_ms), "tZero": 0, "nElements": len(elements), "elementLabels": [w.label for w in written]}
    lines = ",\n".join(f"  {json.dumps(e)}" for e in elements)  # one element per line
    text = '{"simulator": ' + json.dumps(head)[:-1] + ', "elements": [\n' + lines + "\n]}}"
    return Exported(text, [(k, v) for k, v in ex.rows.items()], ex.notes, len(elements))


def _matlab(param: dict[str, Any]) -> dict[str, Any]:
    """Flags as 0/1, as COSIVINA's Matlab saveSettings writes them (the presets; cosivina_python reads both)."""
    return {k: int(v) if isinstance(v, bool) else v for k, v in param.items()}


def _inputs(inputs: list[Out]) -> Any:
    """None, one object, or a list, as in the presets (Matlab's JSON of a struct array)."""
    items = [{"label": i.label, "component": i.component} for i in inputs]
    return None if not items else items[0] if len(items) == 1 else items


def cos_size(shape: tuple[int, ...]) -> Size:
    """dfc [] -> (1, 1), [N] -> (1, N) (a row, as COSIVINA's 1-D fields), [M, N] -> (M, N)."""
    return (1, 1) if not shape else (1, shape[0]) if len(shape) == 1 else (shape[0], shape[1])


class _Exporter:
    def __init__(self, net: Network):
        self.net = net
        self.diag = Diagnostics()
        self.elements: list[Written] = []
        self.by_label: dict[str, Written] = {}
        self.signals: dict[str, Out] = {}  # processing/source node -> its COSIVINA output
        self.rows: dict[str, list[str]] = {}
        self.notes: list[str] = []
        self.topo = {nid: i for i, nid in enumerate(net.order)}
        self.fields = [n for n in net.nodes.values() if n.kind == "field"]
        self.late = self._late_nodes()
        self.dependent = self._dependent_nodes()
        self.node: Optional[Node] = None
        self.rank = (PRE, 0)
        self.seq = 0

    # -- bookkeeping ---------------------------------------------------------------------------
    def error(self, message: str, location: Optional[Location] = None, hint: str = "") -> None:
        node = self.node
        where = location or (node.location if node else Location(self.net.architecture.file))
        who = f"`{node.label}` ({node.kind}): " if node is not None else ""
        self.diag.error(f"{who}{message}", where, hint=hint, code="cosivina-export")

    def add(self, label: str, cls: str, param: dict[str, Any], inputs: list[Out], size: Size, component: str = "output") -> Out:
        base, n = label, 2
        while label in self.by_label:
            label, n = f"{base} ({n})", n + 1
        node = self.node
        dependent = node is not None and (node.kind == "field" or node.id in self.dependent)
        self.seq += 1
        w = Written(label, cls, param, list(inputs), (*self.rank, self.seq), dependent, node.location if node else Location(""))
        self.elements.append(w)
        self.by_label[label] = w
        if node is not None:
            self.rows.setdefault(node.label, []).append(label)
        return Out(label, component, size)

    def scale(self, label: str, source: Out, size: Size, amplitude: float) -> Out:
        return self.add(label, "ScaleInput", {"size": list(size), "amplitude": plain(amplitude)}, [source], size)

    def sized(self, source: Out, size: Size, label: str) -> Out:
        """``source`` at exactly ``size``: a (1, 1) value is copied to every cell (numpy broadcasting)."""
        if source.size == size:
            return source
        return self.scale(f"{label} (broadcast)", source, size, 1.0)

    def signal(self, sig: Signal) -> Out:
        src = self.net.nodes[sig.node]
        if src.kind == "field":
            return Out(src.id, "activation" if sig.output == "activation" else "output", cos_size(src.shape))
        return self.signals.get(sig.node, Out(f"<{sig.node}>", "output", cos_size(src.output_shape(sig.output))))

    def input_of(self, node: Node, label: str) -> Optional[Out]:
        """The summed input slot of a processing node (dfc sums every coupling into a slot)."""
        sigs = [self.signal(s) for s in node.inputs.get("input", [])]
        if not sigs:
            self.error("has no input; COSIVINA's connective elements read their first input in every step", hint="couple something into it or remove it")
            return None
        if len(sigs) == 1:
            return sigs[0]
        size = cos_size(node.shape)
        return self.add(f"{label} input", "SumInputs", {"size": list(size)}, sigs, size)

    # -- the step order ------------------------------------------------------------------------
    def _late_nodes(self) -> set[str]:
        """Nodes that start silent, and upstream processing nodes read only by such nodes."""
        late = {n.id for n in self.net.nodes.values() if n.starts_silent}
        readers: dict[str, set[str]] = {}
        for n in self.net.nodes.values():
            for sigs in n.inputs.values():
                for s in sigs:
                    readers.setdefault(s.node, set()).add(n.id)
        changed = True
        while changed:
            changed = False
            for nid in self.net.order:
                node = self.net.nodes[nid]
                if nid not in late and node.kind not in ("gauss_input", "boost", "input_port") and readers.get(nid) and readers[nid] <= late:
                    late.add(nid)
                    changed = True
        return late

    def _dependent_nodes(self) -> set[str]:
        dependent: set[str] = set()
        for nid in self.net.order:
            node = self.net.nodes[nid]
            if any(self.net.nodes[s.node].dynamic or s.node in dependent for sigs in node.inputs.values() for s in sigs):
                dependent.add(nid)
        return dependent

    def check_order(self) -> None:
        """A late element must not read a field-dependent value computed before the fields are stepped:
        that value would reach the fields two steps late."""
        for w in self.elements:
            if w.rank[0] != LATE:
                continue
            for i in w.inputs:
                src = self.by_label.get(i.label)
                if src is not None and src.rank[0] == PRE and src.dependent:
                    self.diag.error(
                        f"COSIVINA element '{w.label}' starts silent (it is stepped after the fields) but reads '{src.label}', "
                        "which the fields read in the same step; COSIVINA's step order cannot give both the delay of dfc",
                        w.location, hint="put `starts_silent` on the coupling into the field instead, or on every reader of the shared value", code="cosivina-export",
                    )

    # -- the walk --------------------------------------------------------------------------------
    def run(self) -> None:
        for i, f in enumerate(self.fields):
            self.node, self.rank = f, (FIELDS, i)
            self.field_element(f)
        for n in self.net.nodes.values():
            if n.dynamic and n.kind != "field":
                self.node = n
                self.error(f"COSIVINA has no element for `{n.kind}`", hint="the exportable kinds: field, gauss_input, boost, gain, projection, convolution, sum, product, ports")
        for nid in self.net.order:
            node = self.net.nodes[nid]
            if node.dynamic:
                continue  # a hebbian: refused above
            self.node, self.rank = node, (LATE if nid in self.late else PRE, self.topo[nid])
            out = self.element(node)
            if out is not None:
                self.signals[nid] = out
        for i, f in enumerate(self.fields):
            self.node = f
            self.field_inputs(f, i)
        self.node = None
        self.check_order()

    def label_of(self, node: Node) -> str:
        """The dfc path; a coupling step: ``from -> to``, with the step's operation if it has several."""
        match = re.fullmatch(r"(.*)#(\d*)'*", node.id) if isinstance(node.spec, Step) else None
        if match is None:
            return node.id
        return match[1] if not match[2] else f"{match[1]} ({node.spec.op})"

    def element(self, node: Node) -> Optional[Out]:
        kind = node.kind if not isinstance(node.spec, Step) else node.spec.op
        label = self.label_of(node)
        if len(node.shape) > 2:
            self.error(f"has {len(node.shape)} dimensions; COSIVINA's arrays have at most 2")
            return None
        handler = getattr(self, f"_{kind}", None)
        if handler is None:
            hint = "make the two sizes equal, or resample outside dfc" if kind == "resize" else ""
            self.error(f"COSIVINA has no element for `{kind}`", hint=hint)
            return None
        out = handler(node, label)
        if out is not None and node.starts_silent and out.label not in self.rows.get(node.label, []):
            out = self.scale(label, out, out.size, 1.0)  # an identity: COSIVINA needs an element to hold the silence
        return out

    # -- sources ------------------------------------------------------------------------------
    def _gauss_input(self, node: Node, label: str) -> Optional[Out]:
        s, shape = node.spec, node.shape
        per = lambda v: list(v) * len(shape) if len(v) == 1 else list(v)  # noqa: E731
        centre, sigma, cyclic = per(s.center), per(s.sigma), per(s.cyclic)
        size = cos_size(shape)
        if len(shape) == 1:
            param = {"size": list(size), "sigma": plain(sigma[0]), "amplitude": plain(s.amplitude), "position": plain(centre[0] + 1),
                     "circular": bool(cyclic[0]), "normalized": bool(s.normalize)}
            return self.add(label, "GaussStimulus1D", param, [], size)
        param = {"size": list(size), "sigmaY": plain(sigma[0]), "sigmaX": plain(sigma[1]), "amplitude": plain(s.amplitude),
                 "positionY": plain(centre[0] + 1), "positionX": plain(centre[1] + 1), "circularY": bool(cyclic[0]), "circularX": bool(cyclic[1]),
                 "normalized": bool(s.normalize)}
        return self.add(label, "GaussStimulus2D", param, [], size)

    def _boost(self, node: Node, label: str) -> Optional[Out]:
        if node.inputs.get("switch"):
            self.error("has a `switch` input; COSIVINA's BoostStimulus is a constant", hint="multiply by the switching value with a `product` element instead (COSIVINA's PointwiseProduct)")
            return None
        amplitude = node.spec.amplitude if node.spec.active else 0.0
        if not node.spec.active:
            self.notes.append(f"boost '{node.id}' is inactive: written with amplitude 0")
        return self.add(label, "BoostStimulus", {"amplitude": plain(amplitude)}, [], (1, 1))  # broadcast by its readers

    def _input_port(self, node: Node, label: str) -> Optional[Out]:
        if node.inputs.get("input"):
            return self.input_of(node, label)
        if node.element is None or not node.element.module:
            self.error("is set from outside (a world or an input schedule); COSIVINA has no element for an external value",
                       hint="replace it by a `boost` or a `gauss_input` with the value to export")
            return None
        return self.add(label, "BoostStimulus", {"amplitude": plain(node.spec.default)}, [], (1, 1))

    def _output_port(self, node: Node, label: str) -> Optional[Out]:
        return self.input_of(node, label)

    # -- processing -----------------------------------------------------------------------------
    def _gain(self, node: Node, label: str) -> Optional[Out]:
        source = self.input_of(node, label)
        factor = node.spec.gain if isinstance(node.spec, Step) else node.spec.factor
        return None if source is None else self.scale(label, source, cos_size(node.shape), factor)

    def _sum(self, node: Node, label: str) -> Optional[Out]:
        sigs = [self.signal(s) for s in node.inputs.get("input", [])]
        size = cos_size(node.shape)
        return self.add(label, "SumInputs", {"size": list(size)}, sigs, size)

    def _product(self, node: Node, label: str) -> Optional[Out]:
        sigs = [self.signal(s) for s in node.inputs.get("input", [])]
        size = cos_size(node.shape)
        if len(sigs) < 2:
            return self.input_of(node, label)
        out = sigs[0]
        for k, other in enumerate(sigs[1:], start=1):  # COSIVINA multiplies two inputs: a chain for more
            out = self.add(label if k == len(sigs) - 1 else f"{label} {k}", "PointwiseProduct", {"size": list(size)}, [out, other], size)
        return out

    def _kernel(self, node: Node, label: str) -> Optional[Out]:
        source = self.input_of(node, label)
        if source is None:
            return None
        spec = node.spec
        if isinstance(spec, Step):
            kernels, border, where = spec.kernels, spec.border, spec.kernel_locations
        else:
            kernels, border, where = spec.kernel, spec.border, node.element.kernel_locations.get("kernel", ()) if node.element else ()
        return self.convolve(source, list(kernels), border, node.shape, label, where)

    _convolution = _kernel

    def _projection(self, node: Node, label: str) -> Optional[Out]:
        source = self.input_of(node, label)
        if source is None:
            return None
        op = node.spec.projection if isinstance(node.spec, Step) else node.spec
        sig = node.inputs["input"][0]  # a projection has one input (checked by dfc)
        in_shape = self.net.nodes[sig.node].output_shape(sig.output)
        return self.project(source, in_shape, list(op.mapping), op.compression, node.shape, label)

    def project(self, source: Out, in_shape: tuple[int, ...], mapping: list, compression: str, out_shape: tuple[int, ...], label: str) -> Optional[Out]:
        """A dfc projection: reduce the dropped dimensions (SumDimension), then place the kept ones
        (Transpose, ExpandDimension2D, or a broadcast of a scalar)."""
        if len(in_shape) > 2 or len(out_shape) > 2:
            self.error("COSIVINA's arrays have at most 2 dimensions")
            return None
        dropped = [i for i, m in enumerate(mapping) if m == "drop"]
        kept = [m for m in mapping if m != "drop"]
        out = self.sized(source, cos_size(in_shape), label)
        if dropped:
            if compression not in ("sum", "mean"):
                self.error(f"compresses with `{compression}`; COSIVINA sums dimensions only (SumDimension)", hint="use `compression: sum` or `mean`")
                return None
            count = math.prod(in_shape[i] for i in dropped)
            dims = [1, 2] if len(dropped) == len(in_shape) else [1] if dropped == [0] else [2]
            size = (1, 1) if not kept else (1, in_shape[1 - dropped[0]])
            steps = len(kept) == 2 or (kept and len(out_shape) == 2) or (not kept and out_shape)
            param = {"sumDimensions": dims, "size": list(size), "amplitude": plain(1.0 / count if compression == "mean" else 1.0), "dimensionOrder": [1, 2]}
            out = self.add(f"{label} sum" if steps else label, "SumDimension", param, [out], size)
        target = cos_size(out_shape)
        if not kept and out_shape:
            return self.scale(label, out, target, 1.0)
        if len(kept) == 1 and len(out_shape) == 2:
            return self.add(label, "ExpandDimension2D", {"expandDimension": 1 if kept[0] == 1 else 2, "size": list(target)}, [out], target)
        if kept == [1, 0]:
            return self.add(label, "Transpose", {"size": list(target)}, [out], target)
        return out

    # -- kernels ---------------------------------------------------------------------------------
    def convolve(self, source: Out, kernels: list, border: str, shape: tuple[int, ...], label: str, locations: tuple = ()) -> Optional[Out]:
        """Σ_k (w_k * source) as one COSIVINA element (a SumInputs of several where needed)."""
        outs = self.kernel_outputs(source, kernels, border, shape, label, locations)
        if not outs:
            return None
        size = cos_size(shape)
        return outs[0] if len(outs) == 1 else self.add(label, "SumInputs", {"size": list(size)}, outs, size)

    def kernel_outputs(self, source: Out, kernels: list, border: str, shape: tuple[int, ...], label: str, locations: tuple = (), global_amplitude: float = 0.0) -> Optional[list[Out]]:
        """Elements whose outputs sum to Σ_k (w_k * source) + g Σ_cells source (``cosivina_export_kernels``
        chooses them: KernelFFT, LateralInteractions or one Gauss kernel per part). On a 0-D value a
        kernel is dfc's centre value (or whole sum), a ScaleInput."""
        size = cos_size(shape)
        outs: list[Out] = []
        if not shape:
            if kernels:
                outs.append(self.scale(label, source, size, sum(centre_value(kernel_terms(k, [], border), border) for k in kernels)))
            return outs + self.global_term(source, global_amplitude, label)
        if border not in ("zero", "cyclic"):
            self.error(f"convolves with the border `{border}`; COSIVINA's kernels are circular or zero-padded", hint="use `border: zero` or `cyclic`")
            return None
        circular, parts, ok = border == "cyclic", [], True
        for k, spec in enumerate(kernels):
            try:
                parts += kx.gauss_parts([spec], shape, circular)
            except kx.Unexpressible as exc:
                self.error(str(exc), locations[k] if k < len(locations) else None, exc.hint)
                ok = False
        if not ok:
            return None
        source = self.sized(source, size, label)
        whole = kx.kernel_fft(parts, shape, circular, global_amplitude) if parts else None
        whole = whole or (kx.lateral_interactions(parts, shape, circular, global_amplitude) if parts and global_amplitude else None)
        if whole is not None:
            return [self.add(label, whole[0], whole[1], [source], size)]
        for k, part in enumerate(parts):
            try:
                cls, param = kx.gauss_kernel(part, shape, circular)
            except kx.Unexpressible as exc:
                self.error(str(exc), hint=exc.hint)
                return None
            outs.append(self.add(label if len(parts) == 1 else f"{label} ({k + 1}{part.name})", cls, param, [source], size))
        return outs + self.global_term(source, global_amplitude, label)

    def global_term(self, source: Out, amplitude: float, label: str) -> list[Out]:
        """g Σ_cells source as a SumDimension to (1, 1), which its reader broadcasts."""
        if not amplitude:
            return []
        param = {"sumDimensions": [1, 2], "size": [1, 1], "amplitude": plain(amplitude), "dimensionOrder": [1, 2]}
        return [self.add(label.split(" -> ")[0] + " global", "SumDimension", param, [source], (1, 1))]

    # -- fields ----------------------------------------------------------------------------------
    def field_element(self, node: Node) -> None:
        s, shape = node.spec, node.shape
        if len(shape) > 2:
            self.error(f"has {len(shape)} dimensions; COSIVINA's NeuralField has at most 2")
            return
        if not isinstance(s.sigmoid, ExpSigmoid) or s.sigmoid.threshold != 0:
            what = f"the `{s.sigmoid.kind}` sigmoid" if not isinstance(s.sigmoid, ExpSigmoid) else f"a sigmoid threshold of {s.sigmoid.threshold:g}"
            self.error(f"has {what}; COSIVINA's NeuralField has the logistic 1/(1 + exp(-beta u)) only",
                       hint=f"write `sigmoid: {{kind: exp, beta: 4}}` (on the command line: -p \"{node.id}.sigmoid={{kind: exp, beta: 4}}\")")
        if s.initial_file is not None or (s.initial is not None and s.initial != s.resting_level):
            self.error("has an initial activation other than its resting level; COSIVINA's fields start at h", hint="remove `initial`/`initial_file`")
        param = {"size": list(cos_size(shape)), "tau": plain(s.tau), "h": plain(s.resting_level), "beta": plain(getattr(s.sigmoid, "beta", 4.0))}
        self.add(node.id, "NeuralField", param, [], cos_size(shape))

    def field_inputs(self, node: Node, index: int) -> None:
        """The field's couplings, then its lateral kernels, global inhibition and noise (stepped before it)."""
        w = self.by_label.get(node.id)
        if w is None:
            return
        s, size, shape = node.spec, cos_size(node.shape), node.shape
        self.rank = (PRE, len(self.net.order) + index)
        for sig in node.inputs.get("input", []):
            out = self.signal(sig)
            src = self.by_label.get(out.label)
            if src is not None and src.cls == "NeuralField" and src.rank[1] < index:
                # a field stepped earlier would already hold this step's value: read it through an identity
                out = self.scale(f"{out.label} -> {node.id}", out, out.size, 1.0)
            w.inputs.append(out)
        own = Out(node.id, "output", size)
        lateral_at = node.element.kernel_locations.get("lateral", ()) if node.element else ()
        w.inputs += self.kernel_outputs(own, list(s.lateral), s.border, shape, f"{node.id} -> {node.id}", lateral_at, s.global_inhibition) or []
        if s.noise.strength:
            noise = self.add(f"{node.id} noise", "NormalNoise", {"size": list(size), "amplitude": plain(s.noise.strength)}, [], size)
            if s.noise.kernel is not None:
                noise = self.convolve(noise, [s.noise.kernel], s.border, shape, f"{node.id} noise kernel", node.element.kernel_locations.get("noise.kernel", ()) if node.element else ())
            if noise is not None:
                w.inputs.append(noise)
            self.notes.append(f"noise of '{node.id}': NormalNoise of amplitude {s.noise.strength:g} (the same variance, other random numbers)")


