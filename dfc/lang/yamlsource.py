"""Read YAML while remembering where every value came from.

``read_yaml`` returns plain Python data (dicts, lists, scalars) and a ``SourceMap`` from data paths
(tuples of keys and list indices) to 1-based line/column positions, so later stages can report
``file:line:col`` for any value. Scalars resolve as in YAML 1.2: ``1e-3`` is a float, and only
``true``/``false`` are booleans (``no``, ``on`` stay strings). Duplicate keys are reported, not silently
overwritten as PyYAML does.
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
    """SafeLoader with YAML 1.2 core-schema booleans and floats."""


_Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag not in ("tag:yaml.org,2002:bool", "tag:yaml.org,2002:float")]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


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


def read_yaml(text: str, file: str, diagnostics: Diagnostics) -> tuple[Any, SourceMap]:
    """Parse ``text``; syntax errors and duplicate keys go to ``diagnostics``. Returns (data, map)."""
    source = SourceMap(file)
    loader = _Loader(text)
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
