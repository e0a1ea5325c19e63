"""Read YAML while remembering where every value came from.

``read_yaml`` returns plain Python data (dicts, lists, scalars) and a ``SourceMap`` from data paths
(tuples of keys and list indices) to 1-based line/column positions, so later stages can report
``file:line:col`` for any value. Scalars resolve as in the YAML 1.2 core schema: ``1e-3`` and ``-.5`` are
floats, ``017`` is 17 and ``0o17`` 15, only ``true``/``false`` are booleans (``no``, ``on`` stay strings),
and ``1:30`` or ``2020-01-01`` stay strings. Duplicate keys are reported, not silently overwritten as
PyYAML does.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dfc.lang.diagnostics import Diagnostics, Location

DataPath = tuple[Any, ...]


class _Loader(yaml.SafeLoader):
    """SafeLoader resolving plain scalars by the YAML 1.2 core schema: null, bool, int, float, else str."""


_CORE_INT = re.compile(r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+")
_CORE_FLOAT = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)")
_CORE_BOOL = re.compile(r"true|True|TRUE|false|False|FALSE")
_KEPT_RESOLVERS = ("tag:yaml.org,2002:null", "tag:yaml.org,2002:merge")  # YAML 1.1's bool, int, float, timestamp, `=` ... go

_Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag in _KEPT_RESOLVERS]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(f"^(?:{_CORE_BOOL.pattern})$"), list("tTfF"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(f"^(?:{_CORE_INT.pattern})$"), list("-+0123456789"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(f"^(?:{_CORE_FLOAT.pattern})$"), list("-+0123456789."))


def _scalar_text(loader: yaml.SafeLoader, node: yaml.Node, pattern: re.Pattern[str], what: str) -> str:
    text = loader.construct_scalar(node)
    if not pattern.fullmatch(text):
        raise yaml.constructor.ConstructorError(None, None, f"cannot read {text!r} as {what}", node.start_mark)
    return text


def _construct_bool(loader: yaml.SafeLoader, node: yaml.Node) -> bool:
    return _scalar_text(loader, node, _CORE_BOOL, "a boolean").lower() == "true"


def _construct_int(loader: yaml.SafeLoader, node: yaml.Node) -> int:
    text = _scalar_text(loader, node, _CORE_INT, "an integer")
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text)


def _construct_float(loader: yaml.SafeLoader, node: yaml.Node) -> float:
    text = _scalar_text(loader, node, _CORE_FLOAT, "a number").lower()
    if text.endswith((".inf", ".nan")):
        return float(text.replace(".", ""))
    return float(text)


# Only the core schema's scalar types: an explicit tag such as !!timestamp or !!binary is an error.
_Loader.yaml_constructors = {
    tag: constructor
    for tag, constructor in yaml.SafeLoader.yaml_constructors.items()
    if tag in ("tag:yaml.org,2002:null", "tag:yaml.org,2002:str", None)
}
_Loader.add_constructor("tag:yaml.org,2002:bool", _construct_bool)
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)


@dataclass
class SourceMap:
    """Where each value (and each mapping key) of a YAML document was written."""

    file: str
    values: dict[DataPath, Location] = field(default_factory=dict)
    keys: dict[DataPath, Location] = field(default_factory=dict)

    def value(self, path: DataPath) -> Location:
        """Location of the value at ``path``, or of its nearest written ancestor."""
        for cut in range(len(path), -1, -1):
            found = self.values.get(tuple(path[:cut]))
            if found is not None:
                return found
        return Location(self.file)

    def key(self, path: DataPath) -> Location:
        """Location of the key that introduces ``path`` (falls back to the value)."""
        return self.keys.get(tuple(path)) or self.value(path)

    def prefixed(self, prefix: DataPath) -> "SourceMap":
        """A view of the sub-document below ``prefix``, re-rooted at ``()``."""
        n = len(prefix)
        sub = SourceMap(self.file)
        sub.values = {p[n:]: loc for p, loc in self.values.items() if p[:n] == prefix}
        sub.keys = {p[n:]: loc for p, loc in self.keys.items() if p[:n] == prefix and len(p) > n}
        if () not in sub.values:
            sub.values[()] = self.value(prefix)
        return sub


def _location(file: str, node: yaml.Node) -> Location:
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


_LINE_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")  # the line breaks PyYAML counts


def _text_location(file: str, text: str, position: int) -> Location:
    """The 1-based line and column of the character at ``position`` of ``text``, counted as PyYAML does."""
    breaks = list(_LINE_BREAK.finditer(text, 0, position))
    line_start = breaks[-1].end() if breaks else 0
    return Location(file, len(breaks) + 1, position - line_start + 1)


def read_yaml(text: str, file: str, diagnostics: Diagnostics) -> tuple[Any, SourceMap]:
    """Parse ``text``; syntax errors and duplicate keys go to ``diagnostics``. Returns (data, map)."""
    source = SourceMap(file)
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow, anywhere in the text
        diagnostics.error(
            f"the character U+{exc.character:04X} is not allowed in YAML",
            _text_location(file, text, exc.position),
            hint="remove it; inside double quotes it can be written as an escape such as \\x07",
        )
        return None, source
    try:
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
        line = text.splitlines()[mark.line] if mark and mark.line < len(text.splitlines()) else ""
        hint = "check indentation and quoting near this line"
        if "${" in line and "{" in line.replace("${", ""):
            hint = 'inside a flow mapping `{...}` quote parameter references: gain: "${name}"'
        elif "mapping values are not allowed" in str(exc.problem):
            hint = 'a ": " inside a plain text starts a new key; put the text in quotes'
        diagnostics.error(f"YAML syntax error: {exc.problem or exc}", where, hint=hint)
        return None, source
    except yaml.YAMLError as exc:
        diagnostics.error(f"YAML error: {exc}", Location(file))
        return None, source
    finally:
        loader.dispose()
    if root is None:
        return None, source

    def build(node: yaml.Node, path: DataPath) -> Any:
        source.values[path] = _location(file, node)
        if isinstance(node, yaml.MappingNode):
            result: dict[Any, Any] = {}
            loader.flatten_mapping(node)
            for key_node, value_node in node.value:
                key = build(key_node, path + ("<key>",))
                source.values.pop(path + ("<key>",), None)
                if isinstance(key, (list, dict)):
                    diagnostics.error("a mapping key must be a plain value", _location(file, key_node))
                    continue
                key = str(key) if not isinstance(key, str) and key is not None else key
                if key in result:
                    diagnostics.error(
                        f"duplicate key `{key}`",
                        _location(file, key_node),
                        hint=f"`{key}` is already defined at line {source.keys[path + (key,)].line}; names must be unique",
                        code="duplicate-key",
                    )
                    continue
                source.keys[path + (key,)] = _location(file, key_node)
                result[key] = build(value_node, path + (key,))
            return result
        if isinstance(node, yaml.SequenceNode):
            return [build(item, path + (i,)) for i, item in enumerate(node.value)]
        try:
            return loader.construct_object(node, deep=True)
        except yaml.constructor.ConstructorError as exc:
            diagnostics.error(f"cannot read value: {exc.problem}", _location(file, node))
            return None

    return build(root, ()), source


def read_yaml_file(path: Path, diagnostics: Diagnostics, display: str | None = None) -> tuple[Any, SourceMap]:
    """Read a YAML file; an unreadable file is a diagnostic, not an exception."""
    name = display or str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        diagnostics.error(f"file not found: {name}", Location(name), hint="check the path; includes are relative to the including file")
        return None, SourceMap(name)
    except (OSError, UnicodeDecodeError) as exc:
        diagnostics.error(f"cannot read {name}: {exc}", Location(name))
        return None, SourceMap(name)
    return read_yaml(text, name, diagnostics)
