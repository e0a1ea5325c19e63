"""Load an architecture: read YAML files, instantiate modules, substitute parameters, validate, flatten.

    load(path, overrides, presets) -> Architecture

Each module instance is processed top-down: its parameter scope is built (declared defaults, then the
values its parent gives, then presets and ``-p`` overrides), ``${...}`` references are substituted, and
each kernel, element and coupling is validated on its own so that one mistake does not hide the others.
Endpoints are resolved to full dotted paths; crossing into a module must go through its ports.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np
from pydantic import TypeAdapter, ValidationError

from dfc.lang.diagnostics import DiagnosticError, Diagnostics, Location, did_you_mean
from dfc.lang.errors import validation_diagnostics
from dfc.lang.model import Architecture, Connection, Element, Module
from dfc.lang.couplings import Endpoints, resolve_coupling
from dfc.lang.overrides import Override, parse_assignment, read_preset
from dfc.lang.params import Scope, substitute_tree
from dfc.lang.specs import ELEMENT as _ELEMENT, overridden, resolve_kernels
from dfc.lang.schema import (
    ArchitectureFile,
    Coupling,
    KernelSpec,
    ModuleBody,
    ModuleInstance,
)
from dfc.lang.yamlsource import SourceMap, read_yaml_file

_KERNEL = TypeAdapter(KernelSpec)
_TOP_KEYS = ("name", "description", "dt", "seed", "dtype")
_RUN_KEYS = ("dt", "seed", "dtype")  # only the top-level file sets these
_BODY_KEYS = ("parameters", "kernels", "elements", "couplings", "modules", "templates")
_ALL_KEYS = _TOP_KEYS + _BODY_KEYS
_INSTANCE_KEYS = ("file", "template", "parameters", "description")
MAX_MODULES = 10_000  # module instances: the paper's architecture has 15; 9 levels of 9 instances would be 4e8
MAX_ELEMENTS = 50_000  # elements of an architecture (a 2 MB file holds ~30,000)
MAX_VALUES = 2_000_000  # values of one module body once its `${...}` are substituted (a 2 MB file holds ~500,000)


def _expanded_size(value: Any, sizes: Optional[dict[int, int]] = None) -> int:
    """Number of values in nested lists and mappings, a list met again (one parameter, many `${...}`)
    counted from its first count: O(distinct values), however often one is referred to."""
    sizes = {} if sizes is None else sizes
    if not isinstance(value, (list, dict)):
        return 1
    if id(value) not in sizes:
        items = value.values() if isinstance(value, dict) else value
        sizes[id(value)] = 1 + sum(_expanded_size(v, sizes) for v in items)
    return sizes[id(value)]


@dataclass
class _Given:
    value: Any
    location: Location


class _Loader:
    def __init__(self, diagnostics: Diagnostics, overrides: list[Override]):
        self.diag = diagnostics
        self.overrides = overrides
        self.elements: dict[str, Element] = {}
        self.invalid: set[str] = set()
        self.connections: list[Connection] = []
        self.modules: dict[str, Module] = {}
        self.parameters: dict[str, Any] = {}
        self.header: Optional[ArchitectureFile] = None
        self._unresolved: set[tuple] = set()  # values whose ${...} failed: no cascade errors there
        self.failed_modules: set[str] = set()  # module paths that could not be instantiated
        self._attribute_overrides: dict[tuple[str, str], list[tuple[list[str], Override]]] = {}
        self._files: dict[Path, tuple[Any, SourceMap]] = {}
        self._unreadable: set[Path] = set()  # files whose reading reported an error and gave nothing
        self._too_large = False  # MAX_MODULES or MAX_ELEMENTS reached (reported once)
        self.endpoints = Endpoints(self.elements, self.invalid, self.failed_modules, diagnostics)

    # ------------------------------------------------------------------------------------------
    def read(self, path: Path) -> tuple[Any, SourceMap]:
        key = path.resolve()
        if key not in self._files:
            errors = len(self.diag.errors)
            self._files[key] = read_yaml_file(path, self.diag, display=_display(path))
            if self._files[key][0] is None and len(self.diag.errors) > errors:
                self._unreadable.add(key)
        return self._files[key]

    def instantiate(
        self,
        raw: Any,
        source: SourceMap,
        file: Path,
        prefix: tuple,
        module_path: str,
        given: dict[str, _Given],
        stack: tuple[Path, ...],
        location: Location,
        description: str = "",
    ) -> Optional[ModuleBody]:
        """Instantiate one module body found at ``prefix`` of ``source``; register what it defines."""
        where = source.value(prefix)
        if not isinstance(raw, dict):
            self.diag.error("an architecture or module must be a mapping (keys such as `elements:` and `couplings:`)", where)
            return None
        raw = copy.deepcopy(raw)
        allowed = _ALL_KEYS if not module_path and not prefix else _ALL_KEYS + _INSTANCE_KEYS
        for key in raw:
            if key not in allowed:
                hint = did_you_mean(str(key), allowed) or f"allowed keys: {', '.join(allowed)}"
                self.diag.error(f"unknown key `{key}`", source.key(prefix + (key,)), hint=hint, code="extra_forbidden")
            elif module_path and key in _RUN_KEYS:
                self.diag.warning(
                    f"module `{module_path}`: `{key}` is ignored in a module",
                    source.key(prefix + (key,)),
                    hint=f"the top-level file's `{key}` applies to the whole architecture; remove it here",
                    code="ignored",
                )

        declared = raw.get("parameters") or {}
        if not isinstance(declared, dict):
            self.diag.error("`parameters` must be a mapping of names to values", source.value(prefix + ("parameters",)))
            declared = {}
        values = dict(declared)
        locations = {k: source.value(prefix + ("parameters", k)) for k in declared}
        scope_name = module_path or ""
        for name, item in given.items():
            if name not in declared:
                hint = did_you_mean(name, declared) or (f"it declares: {', '.join(declared)}" if declared else "it declares no parameters")
                self.diag.error(f"module `{module_path}` has no parameter `{name}`", item.location, hint=hint, code="parameter")
                continue
            values[name], locations[name] = item.value, item.location
        self._apply_overrides(raw, source, prefix, module_path, values, locations, declared)

        scope = Scope(values, locations, scope_name)
        resolved_params = scope.resolved(self.diag, where)
        for name, value in resolved_params.items():
            if isinstance(value, float) and not math.isfinite(value):
                self.diag.error(f"parameter `{name}` is {value}, not a finite number", locations.get(name, where),
                                hint="NaN and infinity are not values dfc can compute with; write a number", code="finite_number")
            self.parameters[f"{module_path}.{name}" if module_path else name] = value

        inline_modules = {
            name for name, inst in (raw.get("modules") or {}).items() if isinstance(inst, dict) and not ({"file", "template"} & set(inst))
        } if isinstance(raw.get("modules"), dict) else set()

        def skip(path: tuple) -> bool:
            if not path:
                return False
            if path[0] in ("templates", "parameters"):
                return True
            return path[0] == "modules" and len(path) >= 3 and path[1] in inline_modules and path[2] != "parameters"

        def bad_reference(path: tuple, message: str) -> None:
            self.diag.error(message, source.value(prefix + path), code="parameter")
            self._unresolved.add(prefix + path)

        body = substitute_tree(raw, scope, bad_reference, skip)
        body["parameters"] = resolved_params
        if _expanded_size(body) > MAX_VALUES:
            largest = max(resolved_params, key=lambda n: _expanded_size(resolved_params[n]), default="")
            self.diag.error(
                f"{f'module `{module_path}`: ' if module_path else ''}parameters expand to more than {MAX_VALUES:,} values (dfc's limit)"
                + (f"; the largest is `{largest}` ({_expanded_size(resolved_params[largest]):,} values)" if largest else ""),
                locations.get(largest, where),
                hint="a list parameter is copied wherever `${...}` names it; name it less often or make it shorter",
            )
            return None
        for name in scope.unused():
            self.diag.warning(
                f"parameter `{name}`{f' of module `{module_path}`' if module_path else ''} is not used",
                source.key(prefix + ("parameters", name)),
                hint=f"refer to it as `${{{name}}}`, or remove it",
                code="unused",
            )

        checked_from = len(self.diag.items)  # the errors of validation, below, at values a ${...} gave
        header = {k: body[k] for k in _TOP_KEYS if k in body}
        try:
            top = ArchitectureFile.model_validate(header)
        except ValidationError as exc:
            validation_diagnostics(exc, header, source, self.diag, ArchitectureFile, prefix, self._unresolved)
            top = None
        if not module_path:
            self.header = top

        kernels = self._validate_map(body, "kernels", _KERNEL, source, prefix)
        elements = self._validate_map(body, "elements", _ELEMENT, source, prefix)
        self._override_attributes(elements, module_path)
        couplings = self._validate_couplings(body, source, prefix)
        element_kernels, coupling_kernels = resolve_kernels(kernels, elements, couplings, source, prefix, self.diag)
        scope.explain(self.diag, checked_from, lambda path: source.value(prefix + path))

        module = Module(
            path=module_path,
            description=description or (top.description if top else ""),
            file=str(file),
            location=location,
            parameters=resolved_params,
        )
        self.modules[module_path] = module
        dotted = f"{module_path}." if module_path else ""
        for name, spec in elements.items():
            if spec is None:
                self.invalid.add(dotted + name)
                continue
            el_loc = source.key(prefix + ("elements", name))
            initial = self._initial_array(spec, file, source, prefix + ("elements", name))
            self.elements[dotted + name] = Element(dotted + name, spec, module_path, el_loc, initial, element_kernels.get(name, {}))

        templates = body.get("templates") or {}
        if not isinstance(templates, dict):
            self.diag.error("`templates` must be a mapping of names to module bodies", source.value(prefix + ("templates",)), hint="e.g. templates: {memory: {elements: ...}}")
            templates = None
        instances = body.get("modules") or {}
        if not isinstance(instances, dict):
            self.diag.error("`modules` must be a mapping of names to module instances", source.value(prefix + ("modules",)))
            instances = {}
        for name, instance in instances.items():
            self._instantiate_child(name, instance, templates, source, file, prefix, dotted, stack)
            if f"{dotted}{name}" in self.modules:
                module.submodules.append(f"{dotted}{name}")
            else:
                self.failed_modules.add(f"{dotted}{name}")

        for index, coupling in couplings.items():
            if coupling is not None:
                connection = resolve_coupling(coupling, index, source, prefix, module_path, coupling_kernels, self.endpoints)
                if connection is not None:
                    self.connections.append(connection)

        if top is None:
            return None
        try:
            module.body = ModuleBody.model_validate(
                {
                    "description": module.description,
                    "kernels": {k: v for k, v in kernels.items() if v is not None},
                    "elements": {k: v for k, v in elements.items() if v is not None},
                    "couplings": [c for c in couplings.values() if c is not None],
                }
            )
        except ValidationError:  # parts already reported
            module.body = None
        return module.body

    # ------------------------------------------------------------------------------------------
    def _apply_overrides(self, raw: dict, source: SourceMap, prefix: tuple, module_path: str, values: dict, locations: dict, declared: dict) -> None:
        depth = len(module_path.split(".")) if module_path else 0
        submodules = raw.get("modules") if isinstance(raw.get("modules"), dict) else {}
        elements = raw.get("elements") if isinstance(raw.get("elements"), dict) else {}
        for ov in self.overrides:
            parts = ov.parts
            if ov.claimed or parts[:depth] != (module_path.split(".") if module_path else []):
                continue
            rest = parts[depth:]
            if not rest:
                continue
            head = rest[0]
            if len(rest) == 1 and head in declared:
                values[head], locations[head] = ov.value, ov.location
                ov.claimed = True
            elif head in submodules and len(rest) > 1:
                continue  # the submodule claims it
            elif head in elements and len(rest) > 1:
                self._attribute_overrides.setdefault((module_path, head), []).append((rest[1:], ov))
                ov.claimed = True
            else:
                self._misdirected_override(ov, head, module_path, declared, submodules, elements)
                ov.claimed = True

    def _misdirected_override(self, ov: Override, head: str, module_path: str, declared: dict, submodules: dict, elements: dict) -> None:
        """Report an override that names a module or an element as if it were a parameter, or nothing."""
        dotted = f"{module_path}." if module_path else ""
        name = dotted + head
        if head in submodules:
            message, hint = f"`{name}` is a module, not a parameter", f"set one of its parameters: -p {name}.<parameter>=value"
        elif head in elements:
            message, hint = f"`{name}` is an element, not a parameter", f"set one of its attributes: -p {name}.<attribute>=value"
        elif head in declared:
            message, hint = f"`{ov.key}`: the parameter `{name}` has no parts", f"set it as a whole: -p {name}=value"
        else:
            scope = f"module `{module_path}`" if module_path else "the architecture"
            names = list(declared) + list(submodules) + list(elements)
            message = f"`{ov.key}` names no parameter, module or element of {scope}"
            hint = did_you_mean(head, names) or f"{scope} has parameters: {', '.join(declared) or 'none'}"
        self.diag.error(message, ov.location, hint=hint, code="override")

    def _override_attributes(self, elements: dict[str, Any], module_path: str) -> None:
        """Apply ``element.attribute=value`` overrides on top of the validated element (defaults included)."""
        dotted = f"{module_path}." if module_path else ""
        for name, spec in elements.items():
            changes = self._attribute_overrides.get((module_path, name))
            if changes and spec is not None:
                elements[name] = overridden(dotted + name, spec, changes, self.diag)

    def _validate_map(self, body: dict, key: str, adapter: TypeAdapter, source: SourceMap, prefix: tuple) -> dict[str, Any]:
        raw = body.get(key) or {}
        if not isinstance(raw, dict):
            self.diag.error(f"`{key}` must be a mapping of names to definitions", source.value(prefix + (key,)))
            return {}
        out: dict[str, Any] = {}
        for name, item in raw.items():
            path = prefix + (key, name)
            if not isinstance(name, str) or not name.isidentifier() or "." in name:
                self.diag.error(f"`{name}` is not a valid name", source.key(path), hint="names are letters, digits and `_`, not starting with a digit")
                out[str(name)] = None
                continue
            try:
                out[name] = adapter.validate_python(item)
            except ValidationError as exc:
                validation_diagnostics(exc, item, source, self.diag, adapter._type, path, self._unresolved)  # type: ignore[attr-defined]
                out[name] = None
        return out

    def _validate_couplings(self, body: dict, source: SourceMap, prefix: tuple) -> dict[int, Optional[Coupling]]:
        raw = body.get("couplings") or []
        if not isinstance(raw, list):
            self.diag.error("`couplings` must be a list of {from, to, ...} mappings", source.value(prefix + ("couplings",)))
            return {}
        out: dict[int, Optional[Coupling]] = {}
        for i, item in enumerate(raw):
            try:
                out[i] = Coupling.model_validate(item)
            except ValidationError as exc:
                validation_diagnostics(exc, item, source, self.diag, Coupling, prefix + ("couplings", i), self._unresolved)
                out[i] = None
        return out

    def _initial_array(self, spec: Any, file: Path, source: SourceMap, path: tuple) -> Optional[np.ndarray]:
        name = getattr(spec, "initial_file", None)
        if not name:
            return None
        where = source.value(path + ("initial_file",))
        target = Path(name) if Path(name).is_absolute() else file.parent / name
        try:
            array = np.load(target, allow_pickle=False, mmap_mode="r")  # mapped: a header's shape allocates nothing
        except (OSError, ValueError, EOFError) as exc:
            self.diag.error(f"cannot read initial state `{name}`: {exc}", where, hint="give a .npy file relative to this YAML file")
            return None
        if not isinstance(array, np.ndarray):
            if hasattr(array, "close"):
                array.close()
            self.diag.error(f"initial state `{name}` is not a .npy array (an .npz archive?)", where, hint="save one array with np.save(path, array)")
            return None
        if array.dtype.kind not in "biuf":
            self.diag.error(f"initial state `{name}` holds {array.dtype} values, not numbers", where, hint="save an array of numbers, e.g. np.save(path, np.zeros(shape))")
            return None
        shape = tuple(spec.shape)
        if array.shape != shape:
            self.diag.error(f"initial state `{name}` has shape {list(array.shape)}, the element has shape {list(shape)}", where)
            return None
        values = np.array(array, dtype=np.float64)
        if not np.all(np.isfinite(values)):
            self.diag.error(f"initial state `{name}` holds NaN or infinity", where, hint="an initial state must be finite numbers")
            return None
        return values

    def _instantiate_child(self, name: str, instance: Any, templates: Optional[dict], source: SourceMap, file: Path, prefix: tuple, dotted: str, stack: tuple) -> Optional[ModuleBody]:
        path = prefix + ("modules", name)
        where = source.key(path)
        if not isinstance(instance, dict):
            self.diag.error(f"module `{name}` must be a mapping with `file:`, `template:` or an inline body", where)
            return None
        if len(self.modules) >= MAX_MODULES or len(self.elements) >= MAX_ELEMENTS:
            if not self._too_large:
                self._too_large = True
                self.diag.error(
                    f"the architecture grows past {MAX_MODULES:,} module instances or {MAX_ELEMENTS:,} elements (dfc's limit) at module `{dotted + name}`",
                    where,
                    hint="modules that each include several instances of other modules multiply; check the nesting",
                )
            return None
        if not name.isidentifier():
            self.diag.error(f"`{name}` is not a valid module name", where)
            return None
        child_path = dotted + name
        params = instance.get("parameters") or {}
        description = instance.get("description", "") if isinstance(instance.get("description", ""), str) else ""
        if "file" in instance or "template" in instance:
            header = {k: v for k, v in instance.items() if k in _INSTANCE_KEYS}
            extra = [k for k in instance if k not in _INSTANCE_KEYS]
            try:
                ModuleInstance.model_validate(header | ({"elements": instance["elements"]} if "elements" in extra else {}))
            except ValidationError as exc:
                validation_diagnostics(exc, instance, source, self.diag, ModuleInstance, path)
                return None
            for key in extra:
                hint = did_you_mean(str(key), _INSTANCE_KEYS) or "a module instance has `file` or `template`, `parameters` and `description`"
                self.diag.error(f"module `{name}`: unknown key `{key}`", source.key(path + (key,)), hint=hint, code="extra_forbidden")
            if not isinstance(params, dict):
                self.diag.error("`parameters` must be a mapping", source.value(path + ("parameters",)))
                params = {}
            given = {k: _Given(v, source.value(path + ("parameters", k))) for k, v in params.items()}
            if "file" in instance:
                target = Path(instance["file"])
                target = target if target.is_absolute() else file.parent / target
                if target.resolve() in [s.resolve() for s in stack]:
                    chain = " -> ".join(_display(s) for s in stack + (target,))
                    self.diag.error(f"include cycle: {chain}", source.value(path + ("file",)), hint="a module cannot include itself, directly or through other modules", code="include-cycle")
                    return None
                raw, child_source = self.read(target)
                if target.resolve() in self._unreadable:
                    self.diag.error(f"module `{name}`: cannot load `{instance['file']}`", source.value(path + ("file",)), hint="see the error reported for that file")
                    return None
                if raw is None:
                    self.diag.error(f"module `{name}`: `{instance['file']}` is empty", source.value(path + ("file",)), hint="a module file defines `elements:` (and `couplings:`, `parameters:`)")
                    return None
                return self.instantiate(raw, child_source, target, (), child_path, given, stack + (target,), where, description)
            template = instance["template"]
            if templates is None:
                return None  # `templates:` itself was reported
            if template not in templates:
                hint = did_you_mean(str(template), templates) or (f"templates: {', '.join(templates)}" if templates else "define it under `templates:`")
                self.diag.error(f"unknown template `{template}`", source.value(path + ("template",)), hint=hint, code="reference")
                return None
            return self.instantiate(templates[template], source, file, prefix + ("templates", template), child_path, given, stack, where, description)
        body = {k: v for k, v in instance.items() if k != "description"}
        return self.instantiate(body, source, file, path, child_path, {}, stack, where, description)


def _display(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def load(
    path: str | Path,
    overrides: Optional[list[str]] = None,
    presets: Optional[list[str | Path]] = None,
    diagnostics: Optional[Diagnostics] = None,
) -> Architecture:
    """Load and resolve an architecture file. Raises ``DiagnosticError`` listing every error found;
    warnings (if any) are left in ``diagnostics``."""
    diag = diagnostics if diagnostics is not None else Diagnostics()
    ovs: list[Override] = []
    for preset in presets or []:
        ovs.extend(read_preset(Path(preset), diag))
    for text in overrides or []:
        parsed = parse_assignment(text, diag)
        if parsed is not None:
            ovs.append(parsed)
    file = Path(path)
    loader = _Loader(diag, ovs)
    raw, source = loader.read(file)
    if raw is None:
        if not diag.has_errors():
            diag.error("the file is empty", Location(_display(file)), hint="an architecture needs `name`, `dt` and `elements`")
        raise DiagnosticError(diag)
    loader.instantiate(raw, source, file, (), "", {}, (file,), source.value(()))
    if not diag.has_errors():
        for ov in ovs:
            if not ov.claimed:
                diag.error(f"`{ov.key}` names no parameter, module or element", ov.location, code="override")
    header = loader.header
    if header is not None and header.dt is None:
        diag.error("the top-level architecture needs `dt`, the Euler step", source.value(()), hint="add e.g. `dt: 20 ms`", code="missing")
    diag.raise_if_errors()
    assert header is not None and header.dt is not None
    architecture = Architecture(
        name=header.name or file.stem,
        description=header.description,
        dt_ms=float(header.dt),
        seed=header.seed,
        dtype=header.dtype,
        file=str(file),
        elements=loader.elements,
        connections=loader.connections,
        modules=loader.modules,
        parameters=loader.parameters,
        root=header,
    )
    return architecture
