"""Element and coupling specs after validation: kernel names replaced by their definitions (``resolve_kernels``)
and ``element.attribute=value`` overrides applied and validated again (``overridden``)."""

from __future__ import annotations

from typing import Any, Optional

from pydantic import TypeAdapter, ValidationError

from dfc.lang.couplings import Kernels
from dfc.lang.diagnostics import Diagnostics, Location, did_you_mean
from dfc.lang.errors import validation_diagnostics
from dfc.lang.overrides import Override
from dfc.lang.schema import ElementSpec
from dfc.lang.yamlsource import SourceMap

ELEMENT = TypeAdapter(ElementSpec)


def resolve_kernels(kernels: dict, elements: dict, couplings: dict, source: SourceMap, prefix: tuple, diag: Diagnostics) -> tuple[dict, dict]:
    """Replace kernel names by their definitions, in place. Returns where each kernel is used: per
    element {attribute: locations}, and per coupling step {(coupling index, pipeline index or None): kernels}."""

    referenced: set[str] = set()

    def resolve(items: list, path: tuple) -> Kernels:
        out = []
        for i, item in enumerate(items):
            where = source.value(prefix + path + (i,))
            if isinstance(item, str):
                referenced.add(item)
                if item not in kernels:
                    hint = did_you_mean(item, kernels) or (f"defined kernels: {', '.join(kernels)}" if kernels else "define it under `kernels:`")
                    diag.error(f"unknown kernel `{item}`", where, hint=hint, code="reference")
                    continue
                if kernels[item] is None:
                    continue  # its definition's error was reported
                item = kernels[item]
            out.append((item, where))
        return out

    element_kernels: dict[str, dict[str, tuple[Location, ...]]] = {}
    for name, spec in elements.items():
        base = ("elements", name)
        used: dict[str, Kernels] = {}
        if spec is not None and spec.kind == "field":
            used["lateral"] = resolve(spec.lateral, base + ("lateral",))
            spec.__dict__["lateral"] = [k for k, _ in used["lateral"]]
            if spec.noise.kernel is not None:
                used["noise.kernel"] = resolve([spec.noise.kernel], base + ("noise", "kernel"))
                spec.noise.__dict__["kernel"] = used["noise.kernel"][0][0] if used["noise.kernel"] else None
        elif spec is not None and spec.kind == "convolution":
            used["kernel"] = resolve(spec.kernel, base + ("kernel",))
            spec.__dict__["kernel"] = [k for k, _ in used["kernel"]]
        element_kernels[name] = {attribute: tuple(where for _, where in found) for attribute, found in used.items()}
    coupling_kernels: dict[tuple[int, Optional[int]], Kernels] = {}
    for index, coupling in couplings.items():
        if coupling is None:
            continue
        base = ("couplings", index)
        if coupling.kernel is not None:
            coupling_kernels[(index, None)] = resolve(coupling.kernel, base + ("kernel",))
        for j, step in enumerate(coupling.pipeline or []):
            if step.kernel is not None:
                coupling_kernels[(index, j)] = resolve(step.kernel, base + ("pipeline", j, "kernel"))
    complete = all(spec is not None for spec in elements.values()) and all(c is not None for c in couplings.values())
    for name in kernels if complete else ():  # an invalid element or coupling may have named any of them
        if name not in referenced:
            diag.warning(f"kernel `{name}` is not used", source.key(prefix + ("kernels", name)),
                              hint="name it in a field's `lateral`, a convolution's or a coupling's `kernel`, or remove it", code="unused")
    return element_kernels, coupling_kernels


def overridden(path: str, spec: Any, changes: list[tuple[list[str], Override]], diag: Diagnostics) -> Any:
    """``spec`` with the attribute ``changes`` applied and validated again; None (reported) if invalid.
    Errors point at the override they concern (else at the last one). A changed nested `kind` (say,
    of the sigmoid) drops the old attributes of that mapping."""
    base = ("elements", path)
    data = spec.model_dump(by_alias=True)
    located = SourceMap(changes[-1][1].location.file)
    located.values[base] = changes[-1][1].location
    for keys, ov in sorted(changes, key=lambda change: change[0][-1] != "kind"):  # kinds first
        if keys == ["kind"] and ov.value != spec.kind:
            diag.error(f"element `{path}`: `-p {ov.key}` cannot change the kind of an element", ov.location, hint="an element's kind decides its attributes; change it in the file", code="override")
            return None
        target: Any = data
        for depth, part in enumerate(keys):
            last = depth == len(keys) - 1
            if isinstance(target, list):  # e.g. -p u.lateral.1.sigma=5: an item by its index
                where = ".".join(keys[:depth])
                if not (part.isdigit() and int(part) < len(target)):
                    diag.error(f"element `{path}`: `{where}` is a list of {len(target)} item(s); `{part}` is not one of its indices",
                                    ov.location, hint=f"name an item by its index, e.g. -p {path}.{where}.0{''.join('.' + k for k in keys[depth:] if not k.isdigit())}=...", code="override")
                    return None
                if last:
                    target[int(part)] = ov.value
                    break
                if not isinstance(target[int(part)], dict):
                    diag.error(f"element `{path}`: item {part} of `{where}` is `{target[int(part)]}`, not a mapping",
                                    ov.location, hint=f"a named kernel changes under `kernels:` in its file; or replace the item: -p {path}.{where}.{part}={{kind: gauss, sigma: 3}}", code="override")
                    return None
                target = target[int(part)]
            elif last:
                if part == "kind" and ov.value != target.get("kind"):
                    target.clear()  # e.g. a new sigmoid kind starts from its own defaults
                target[part] = ov.value
            else:
                if not isinstance(target.get(part), (dict, list)):
                    target[part] = {}
                target = target[part]
        located.values[base + tuple(keys)] = ov.location
    try:
        return ELEMENT.validate_python(data)
    except ValidationError as exc:
        validation_diagnostics(exc, data, located, diag, ELEMENT._type, base)  # type: ignore[attr-defined]
        return None
