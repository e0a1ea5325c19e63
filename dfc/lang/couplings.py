"""Couplings resolved: each `from`/`to` found from the module that writes it, its slot and output checked against
the kinds (``dfc.lang.kinds``), its shorthands or pipeline turned into ``Step``s (kernel, projection, gain)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Optional

from dfc.lang.diagnostics import Diagnostics, Location, did_you_mean
from dfc.lang.kinds import KINDS
from dfc.lang.model import Connection, Element, Step
from dfc.lang.schema import Coupling, KernelSpec
from dfc.lang.yamlsource import SourceMap

Kernels = list[tuple[KernelSpec, Location]]  # resolved kernels and where each is written


@dataclass
class Endpoints:
    """What a coupling's ends are looked up in: the elements so far, those whose spec was invalid and the modules
    that could not be instantiated (no cascade errors about them)."""

    elements: Mapping[str, Element]
    invalid: set[str]
    failed_modules: set[str]
    diag: Diagnostics

    def find(self, ref: str, role: str, module_path: str, where: Location) -> Optional[Element]:
        """The element a coupling's `from` (role "source") or `to` ("target") names, seen from ``module_path``;
        None, with an error, when there is none or the name reaches inside a module past its ports."""
        dotted = f"{module_path}." if module_path else ""
        full = dotted + ref
        if full in self.invalid:
            return None
        parts = ref.split(".")
        if len(parts) > 1 and f"{dotted}{parts[0]}" in self.failed_modules:
            return None  # the module's own error was reported
        if len(parts) > 2:
            self.diag.error(
                f"`{ref}` reaches through more than one module",
                where,
                hint=f"couple to a port of `{parts[0]}`; it can pass the value on to `{'.'.join(parts[1:])}`",
                code="reference",
            )
            return None
        element = self.elements.get(full)
        if element is None:
            local = [p[len(dotted):] for p, e in self.elements.items() if p.startswith(dotted) and (e.module == module_path or (e.module.count(".") == module_path.count(".") + (1 if module_path else 0) and e.kind.endswith("_port")))]
            local += [p[len(dotted):] for p in self.invalid if p.startswith(dotted)]
            scope = f" in module `{module_path}`" if module_path else ""
            hint = did_you_mean(ref, local) or "check the name; ports of a module are written `module.port`"
            self.diag.error(f"unknown element `{ref}`{scope}", where, hint=hint, code="reference")
            return None
        if len(parts) == 2:
            wanted = "output_port" if role == "source" else "input_port"
            if element.kind != wanted:
                ports = [p.rsplit(".", 1)[-1] for p, e in self.elements.items() if e.module == f"{dotted}{parts[0]}" and e.kind == wanted]
                self.diag.error(
                    f"`{ref}` is internal to module `{dotted}{parts[0]}`; a coupling {'from' if role == 'source' else 'into'} a module must use one of its {wanted}s",
                    where,
                    hint=f"its {wanted}s: {', '.join(ports)}" if ports else f"add an `{wanted}` to the module",
                    code="encapsulation",
                )
                return None
        return element


def resolve_coupling(coupling: Coupling, index: int, source: SourceMap, prefix: tuple, module_path: str,
                     kernels: dict[tuple[int, Optional[int]], Kernels], endpoints: Endpoints) -> Optional[Connection]:
    """Coupling ``index`` of the module at ``module_path`` as a ``Connection``; None, with errors, when it cannot be."""
    base = prefix + ("couplings", index)
    src = endpoints.find(coupling.source, "source", module_path, source.value(base + ("from",)))
    dst = endpoints.find(coupling.target, "target", module_path, source.value(base + ("to",)))
    if src is None or dst is None:
        return
    slots = KINDS[dst.kind].slots
    slot = coupling.slot or (slots[0] if slots else "")
    if not slots:
        endpoints.diag.error(f"`{coupling.target}` ({dst.kind}) takes no inputs", source.value(base + ("to",)), code="slot")
        return
    if slot not in slots:
        hint = did_you_mean(slot, slots) or f"slots of a {dst.kind}: {', '.join(slots)}"
        endpoints.diag.error(f"a {dst.kind} has no input slot `{slot}`", source.value(base + ("slot",)), hint=hint, code="slot")
        return
    if dst.kind == "input_port" and dst.module == module_path:
        endpoints.diag.error(
            f"`{coupling.target}` is an input port of this module; only the including file can feed it",
            source.value(base + ("to",)),
            hint="couple to the elements the port feeds instead",
            code="slot",
        )
        return
    outputs = KINDS[src.kind].coupling_outputs
    output = coupling.output or outputs[0]
    if output not in outputs:
        hint = did_you_mean(output, outputs) or f"outputs of a {src.kind}: {', '.join(outputs)}"
        endpoints.diag.error(f"a {src.kind} has no output `{output}`", source.value(base + ("output",)), hint=hint, code="output")
        return
    steps: list[Step] = []
    if coupling.pipeline is not None:
        for j, item in enumerate(coupling.pipeline):
            if item.gain is not None:
                steps.append(Step("gain", gain=item.gain))
            elif item.kernel is not None:
                steps.append(kernel_step(kernels[(index, j)], item.border))
            else:
                steps.append(Step("projection", projection=item.projection))
    else:
        if coupling.kernel is not None:
            steps.append(kernel_step(kernels[(index, None)], coupling.border))
        if coupling.projection is not None:
            steps.append(Step("projection", projection=coupling.projection))
        if coupling.gain is not None:
            steps.append(Step("gain", gain=coupling.gain))
    return Connection(
        source=src.path,
        output=output,
        target=dst.path,
        slot=slot,
        steps=tuple(s for s in steps if not (s.op == "kernel" and not s.kernels)),
        location=source.value(base),
        module=module_path,
        starts_silent=coupling.starts_silent,
        description=coupling.description,
    )




def kernel_step(kernels: Kernels, border: Optional[str]) -> Step:
    return Step("kernel", kernels=tuple(k for k, _ in kernels), border=border or "zero", kernel_locations=tuple(where for _, where in kernels))


