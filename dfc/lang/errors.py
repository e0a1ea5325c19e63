"""Turn pydantic validation errors into located, actionable diagnostics.

A pydantic error ``loc`` such as ``('elements', 'u', 'field', 'restinglevel')`` mixes data keys with the
tags of discriminated unions (``'field'``). ``validation_diagnostics`` walks the data and the model types
side by side, so each error points at the YAML key or value it concerns and, for unknown keys and kinds,
suggests the closest valid name.
"""

from __future__ import annotations

import types
import typing
from inspect import isclass
from typing import Any, Iterable, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError

from dfc.lang.diagnostics import Diagnostics, did_you_mean
from dfc.lang.yamlsource import DataPath, SourceMap


def _unwrap(tp: Any) -> Any:
    while get_origin(tp) is typing.Annotated:
        tp = get_args(tp)[0]
    return tp


def _union_members(tp: Any) -> list[Any]:
    """The types a (possibly nested, optional, annotated) union admits, ``None`` left out."""
    tp = _unwrap(tp)
    if get_origin(tp) in (Union, types.UnionType):
        return [m for arg in get_args(tp) if arg is not type(None) for m in _union_members(arg)]
    return [tp]


def _kind_tags(model: type[BaseModel]) -> tuple[str, ...]:
    field = model.model_fields.get("kind")
    return tuple(get_args(field.annotation)) if field is not None else ()


def _kinds_of(tp: Any) -> list[str]:
    """The `kind` values of the models a (union) type admits, in declaration order."""
    tags = [tag for m in _union_members(tp) if isclass(m) and issubclass(m, BaseModel) for tag in _kind_tags(m)]
    return list(dict.fromkeys(tags))


def _field_type(model: type[BaseModel], key: str) -> Any:
    for name, field in model.model_fields.items():
        if key in (name, field.alias):
            return field.annotation
    return None


def _keys_of(model: type[BaseModel]) -> list[str]:
    return [field.alias or name for name, field in model.model_fields.items()]


class _Walk:
    """The data path and model type reached by following an error ``loc``."""

    def __init__(self, root: Any, data: Any, loc: Iterable[Any]):
        self.path: DataPath = ()
        self.model: type[BaseModel] | None = self._model_of(_union_members(root))
        self.parent_model: type[BaseModel] | None = None
        tp: Any = root
        node = data
        for part in loc:
            if part == "[key]":
                self.model = None
                continue
            members = _union_members(tp)
            chosen = None
            for member in members:
                if isclass(member) and issubclass(member, BaseModel) and part in _kind_tags(member):
                    chosen = member
            if chosen is not None:  # a discriminator tag, not a data key
                tp = chosen
                self.model = chosen
                continue
            if isinstance(part, str) and part in ("ref", "str", "int", "float", "bool") and not (isinstance(node, dict) and part in node):
                continue  # a union branch name
            if isinstance(part, int) and not isinstance(node, list):  # one value written for a list: `sigma: 2`
                tp = self._child_type(members, part)
                self.model = self._model_of(_union_members(tp)) if tp is not None else None
                continue
            if isinstance(node, dict) and part in node:
                node = node[part]
            elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
                node = node[part]
            elif isinstance(node, dict) or isinstance(node, list):
                pass  # a missing key: still part of the path
            else:
                continue  # a branch label of a scalar union
            self.path += (part,)
            tp, self.parent_model = self._child_type(members, part), self._model_of(members)
            self.model = self._model_of(_union_members(tp)) if tp is not None else None
        self.type = tp  # the type expected at ``path``

    @staticmethod
    def _model_of(members: list[Any]) -> type[BaseModel] | None:
        models = [m for m in members if isclass(m) and issubclass(m, BaseModel)]
        return models[0] if len(models) == 1 else None

    @staticmethod
    def _child_type(members: list[Any], part: Any) -> Any:
        for member in members:
            origin = get_origin(member)
            if isclass(member) and issubclass(member, BaseModel) and isinstance(part, str):
                found = _field_type(member, part)
                if found is not None:
                    return found
            elif origin is dict:
                return get_args(member)[1]
            elif origin is list:
                return get_args(member)[0]
        return None


def describe_path(path: DataPath) -> str:
    """A human name for what a data path points into: ``element `u```, ``coupling 3``, ..."""
    names = []
    i = 0
    while i < len(path):
        part = path[i]
        nxt = path[i + 1] if i + 1 < len(path) else None
        if part == "elements" and nxt is not None:
            names.append(f"element `{nxt}`")
            i += 2
        elif part == "kernels" and nxt is not None:
            names.append(f"kernel `{nxt}`")
            i += 2
        elif part == "modules" and nxt is not None:
            names.append(f"module `{nxt}`")
            i += 2
        elif part == "couplings" and isinstance(nxt, int):
            names.append(f"coupling {nxt + 1}")
            i += 2
        else:
            i += 1
    return ", ".join(names)


def validation_diagnostics(
    exc: ValidationError,
    data: Any,
    source: SourceMap,
    diagnostics: Diagnostics,
    root: Any,
    prefix: DataPath = (),
    silenced: set[DataPath] = frozenset(),  # type: ignore[assignment]
) -> None:
    """Add one diagnostic per pydantic error of ``exc``, raised validating ``data`` (found at ``prefix`` in
    the document of ``source``) as ``root`` (a model class or an annotated type)."""
    errors = exc.errors(include_url=False)
    walks = [_Walk(root, data, err["loc"]) for err in errors]
    by_path: dict[DataPath, int] = {}
    for walk in walks:
        by_path[walk.path] = by_path.get(walk.path, 0) + 1
    for err, walk in zip(errors, walks):
        # A value that fails a str|model union reports both branches; keep the informative one.
        if err["type"] == "string_type" and by_path[walk.path] > 1:
            continue
        if prefix + walk.path in silenced:
            continue
        _report(err, walk, data, prefix, source, diagnostics)


def _value_at(data: Any, path: DataPath) -> Any:
    node = data
    for part in path:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            return None
    return node


def _report(err: dict[str, Any], walk: _Walk, data: Any, base: DataPath, source: SourceMap, diagnostics: Diagnostics) -> None:
    kind = err["type"]
    local = walk.path
    path = base + local
    where = describe_path(path)
    prefix = f"{where}: " if where else ""
    message = _plain(str(err["msg"]).removeprefix("Value error, "))
    hint = ""
    location = source.value(path)
    key = path[-1] if path else ""
    label = _key_label(local)
    value = _value_at(data, local)

    if kind == "extra_forbidden":
        location = source.key(path)
        allowed = _keys_of(walk.parent_model) if walk.parent_model else []
        message = f"{prefix}unknown key `{key}`"
        hint = did_you_mean(str(key), allowed) or (f"allowed keys: {', '.join(allowed)}" if allowed else "remove it")
        if isinstance(key, str) and not key.isidentifier():
            hint = "this looks like the rest of a text cut at a comma: inside `{...}` quote texts that contain , or :"
    elif kind == "missing":
        location = source.value(path[:-1])
        message = f"{prefix}missing required key `{key}`"
        hint = f"add `{key}: ...`"
    elif kind in ("union_tag_invalid", "union_tag_not_found") or (kind == "kernel" and isinstance(value, dict)):
        tags = _kinds_of(walk.type)
        given = value.get("kind") if isinstance(value, dict) else None
        if given is not None:
            location = source.value(path + ("kind",))
            message = _named(prefix, label, f"unknown kind `{given}`")
            hint = did_you_mean(str(given), tags) or f"one of: {', '.join(tags)}"
        else:
            message = f"{prefix}`{label}` needs a `kind`" if label else f"{prefix}needs a `kind`"
            hint = f"one of: {', '.join(tags)}"
    elif kind == "literal_error":
        expected = str(err.get("ctx", {}).get("expected", ""))
        options = [o.strip(" '") for o in expected.replace(" or ", ",").split(",") if o.strip(" '")]
        message = f"{prefix}`{label}` cannot be {value!r}"
        hint = did_you_mean(str(value), options) or f"one of: {', '.join(options)}"
    elif kind == "kernel":
        message = _named(prefix, label, message)
        hint = "e.g. `lateral: excite` or `lateral: {kind: gauss, amplitude: 5, sigma: 3}`"
    elif kind == "dict_type" and path and path[-1] in ("elements", "kernels", "modules", "parameters"):
        message = f"{prefix}`{key}` must be a mapping of names to definitions"
    elif kind == "string_pattern_mismatch" and "[key]" in err["loc"]:
        location = source.key(path)
        bad = key
        message = f"{prefix}`{bad}` is not a valid name"
        hint = "names are letters, digits and `_`, not starting with a digit (no dots or spaces)"
    elif kind == "finite_number":
        message = _named(prefix, label, f"must be a finite number, not {value}")
        hint = "NaN and infinity are not values dfc can compute with; write a number"
    else:
        message = _named(prefix, label, message)
    diagnostics.error(message, location, hint=hint, code=kind)


def _named(prefix: str, label: str, message: str) -> str:
    """``element `u`: `sigma`: message``; without the key when the message is about the whole value."""
    return f"{prefix}`{label}`: {message}" if label else f"{prefix}{message}"


_PLAIN = (
    ("a valid dictionary or object to extract fields from", "a mapping (`key: value` lines or `{...}`)"),
    ("a valid dictionary", "a mapping (`key: value` lines or `{...}`)"),
    ("Input should be", "must be"),
    ("List should have", "must have"),
    ("String should have", "must have"),
    (" after validation", ""),
)


def _plain(message: str) -> str:
    """pydantic's wording of common errors in the words of an architecture file."""
    for pydantic_words, ours in _PLAIN:
        message = message.replace(pydantic_words, ours)
    return message


def _key_label(local: DataPath) -> str:
    """The innermost key of ``local`` with the list indices after it: ``sigma``, ``shape[0]``; ``""``
    for the value itself (whose name the message already gives)."""
    keys = [i for i, part in enumerate(local) if isinstance(part, str)]
    if not keys:
        return ""
    return str(local[keys[-1]]) + "".join(f"[{part}]" for part in local[keys[-1] + 1:])
