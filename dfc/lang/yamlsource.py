"""Read YAML while remembering where every value came from.

``read_yaml`` returns plain Python data (dicts, lists, scalars) and a ``SourceMap`` from data paths
(tuples of keys and list indices) to 1-based line/column positions, so later stages can report
``file:line:col`` for any value. Scalars resolve as in the YAML 1.2 core schema: ``1e-3`` and ``-.5`` are
floats, ``017`` is 17 and ``0o17`` 15, only ``true``/``false`` are booleans (``no``, ``on`` stay strings),
and ``1:30`` or ``2020-01-01`` stay strings. Duplicate keys are reported, not silently overwritten as
PyYAML does.

Limits that no hand-written file reaches but a hostile one would (each reported as an error naming it):
``MAX_FILE_BYTES`` of text, ``MAX_DEPTH`` levels of nesting, ``MAX_ALIAS_VALUES`` values reached through
aliases (a "billion laughs" file), ``MAX_DIGITS`` digits in a number, and no alias inside itself.
A float too large for 64 bits (``1e400``) is an error, not ``inf``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dfc.lang.diagnostics import Diagnostics, Location

DataPath = tuple[Any, ...]

MAX_FILE_BYTES = 2_000_000  # the paper's architecture is 67 KB in 17 files; 2 MB validate in seconds
MAX_DEPTH = 100  # levels of nested mappings and lists
MAX_ALIAS_VALUES = 100_000  # values reached through `*alias` references, counted with repetition
MAX_DIGITS = 100  # digits of an integer or a float (a float64 has 17 significant digits)


class LimitError(yaml.YAMLError):
    """A file beyond one of the reader's limits; ``mark`` is where the limit was crossed."""

    def __init__(self, message: str, hint: str, mark: Any = None):
        super().__init__(message)
        self.message, self.hint, self.mark = message, hint, mark


def _too_deep(mark: Any) -> LimitError:
    return LimitError(f"the document nests deeper than {MAX_DEPTH} levels (dfc's limit)", "flatten the structure; architectures nest a few levels deep", mark)


class _Loader(yaml.CSafeLoader if yaml.__with_libyaml__ else yaml.SafeLoader):  # type: ignore[misc]
    """SafeLoader resolving plain scalars by the YAML 1.2 core schema: null, bool, int, float, else str.

    libyaml parses and composes when PyYAML has it (5-10 times faster than PyYAML's Python parser, and
    limited to 1000 levels itself); PyYAML's composer, which recurses once per level, stops at ``MAX_DEPTH``.
    """

    _depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _too_deep(self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def flatten_mapping(self, node: Any) -> None:
        """PyYAML's merge (`<<: *base`), refusing merges that refer to themselves or grow past the limit."""
        merging = getattr(self, "_merging", set())
        self._merging = merging
        if id(node) in merging:
            raise LimitError("a merge key (`<<: *alias`) refers to the mapping it is in", "merge another mapping, not this one", node.start_mark)
        merging.add(id(node))
        try:
            super().flatten_mapping(node)
        finally:
            merging.discard(id(node))
        if len(node.value) > MAX_ALIAS_VALUES:
            raise LimitError(
                f"merge keys (`<<: *alias`) expand this mapping to more than {MAX_ALIAS_VALUES:,} keys (dfc's limit)",
                "merge fewer or smaller mappings",
                node.start_mark,
            )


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


def _digits_checked(text: str, node: yaml.Node) -> str:
    digits = sum(c.isalnum() for c in text)
    if digits > MAX_DIGITS:
        raise yaml.constructor.ConstructorError(
            None, None, f"the number has {digits} digits; dfc reads numbers of at most {MAX_DIGITS} digits", node.start_mark
        )
    return text


def _construct_int(loader: yaml.SafeLoader, node: yaml.Node) -> int:
    text = _digits_checked(_scalar_text(loader, node, _CORE_INT, "an integer"), node)
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text)


def _construct_float(loader: yaml.SafeLoader, node: yaml.Node) -> float:
    text = _digits_checked(_scalar_text(loader, node, _CORE_FLOAT, "a number").lower(), node)
    if text.endswith((".inf", ".nan")):
        return float(text.replace(".", ""))
    value = float(text)
    if math.isinf(value):
        raise yaml.constructor.ConstructorError(
            None, None, f"{text} is too large for a 64-bit float (largest: 1.8e308)", node.start_mark
        )
    return value


# Only the core schema's scalar types: an explicit tag such as !!timestamp or !!binary is an error.
_Loader.yaml_constructors = {
    tag: constructor
    for tag, constructor in yaml.SafeLoader.yaml_constructors.items()
    if tag in ("tag:yaml.org,2002:null", "tag:yaml.org,2002:str", None)
}
_Loader.add_constructor("tag:yaml.org,2002:bool", _construct_bool)
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)


_SCALARS = {
    "tag:yaml.org,2002:null": lambda loader, node: None,
    "tag:yaml.org,2002:bool": _construct_bool,
    "tag:yaml.org,2002:int": _construct_int,
    "tag:yaml.org,2002:float": _construct_float,
}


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
    return _mark_location(file, node.start_mark)


def _mark_location(file: str, mark: Any) -> Location:
    return Location(file, mark.line + 1, mark.column + 1) if mark is not None else Location(file)


_COLLECTION_TAGS = ("tag:yaml.org,2002:map", "tag:yaml.org,2002:seq")


def _bad_character(file: str, text: str, character: Any, position: int) -> tuple[str, Location, str]:
    code = character if isinstance(character, int) else ord(str(character)[:1] or "?")
    return (
        f"the character U+{code:04X} is not allowed in YAML",
        _text_location(file, text, position),
        "remove it; inside double quotes it can be written as an escape such as \\x07",
    )


def _too_large(name: str, size: int) -> tuple[str, Location, str]:
    return (
        f"the file is {size / 1e6:.1f} MB; dfc reads files of at most {MAX_FILE_BYTES / 1e6:.1f} MB",
        Location(name),
        "split it into module files (`modules: {m: {file: ...}}`), or keep large arrays in .npy files (`initial_file:`)",
    )


_LINE_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")  # the line breaks PyYAML counts


def _text_location(file: str, text: str, position: int) -> Location:
    """The 1-based line and column of the character at ``position`` of ``text``, counted as PyYAML does."""
    breaks = list(_LINE_BREAK.finditer(text, 0, position))
    line_start = breaks[-1].end() if breaks else 0
    return Location(file, len(breaks) + 1, position - line_start + 1)


def read_yaml(text: str, file: str, diagnostics: Diagnostics) -> tuple[Any, SourceMap]:
    """Parse ``text``; syntax errors and duplicate keys go to ``diagnostics``. Returns (data, map)."""
    source = SourceMap(file)
    if len(text) > MAX_FILE_BYTES:
        diagnostics.error(*_too_large(file, len(text)))
        return None, source
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:  # PyYAML's reader checks every character first
        diagnostics.error(*_bad_character(file, text, exc.character, exc.position))
        return None, source
    try:
        root = loader.get_single_node()
    except yaml.reader.ReaderError as exc:  # libyaml's, while parsing: its position counts UTF-8 bytes
        position = len(text.encode("utf-8")[: exc.position].decode("utf-8", errors="ignore"))
        diagnostics.error(*_bad_character(file, text, exc.character, position))
        return None, source
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
        line = text.splitlines()[mark.line] if mark and mark.line < len(text.splitlines()) else ""
        hint, message = "check indentation and quoting near this line", ""
        if "${" in line and "{" in line.replace("${", ""):
            hint = 'inside a flow mapping `{...}` quote parameter references: gain: "${name}"'
        elif "nesting depth" in str(exc.problem):
            message, hint = _too_deep(None).message, _too_deep(None).hint
        elif "mapping values are not allowed" in str(exc.problem):
            hint = 'a ": " inside a plain text starts a new key; put the text in quotes'
        diagnostics.error(message or f"YAML syntax error: {exc.problem or exc}", where, hint=hint)
        return None, source
    except LimitError as exc:
        diagnostics.error(exc.message, _mark_location(file, exc.mark), hint=exc.hint)
        return None, source
    except yaml.YAMLError as exc:
        diagnostics.error(f"YAML error: {exc}", Location(file))
        return None, source
    finally:
        loader.dispose()
    if root is None:
        return None, source

    seen: set[int] = set()  # nodes built once: meeting one again means an alias
    inside: set[int] = set()  # nodes being built (an alias to one of them is an alias inside itself)
    aliased = 0

    def build(node: yaml.Node, path: DataPath) -> Any:
        nonlocal aliased
        source.values[path] = _location(file, node)
        if len(path) > MAX_DEPTH:
            raise _too_deep(node.start_mark)
        if id(node) in inside:
            raise LimitError("an alias (`*name`) refers to a value that contains it", "an alias must refer to a value defined outside it", node.start_mark)
        if id(node) in seen:
            aliased += 1
            if aliased > MAX_ALIAS_VALUES:
                raise LimitError(
                    f"aliases (`*name`) expand to more than {MAX_ALIAS_VALUES:,} values (dfc's limit)",
                    "aliases that refer to aliases multiply; write the values out or use fewer levels",
                    node.start_mark,
                )
        seen.add(id(node))
        if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
            if node.tag not in _COLLECTION_TAGS:
                diagnostics.error(f"the tag `{node.tag}` is not supported", _location(file, node), hint="remove the tag; dfc reads plain mappings and lists")
                return None
            inside.add(id(node))
            try:
                return _build_collection(node, path)
            finally:
                inside.discard(id(node))
        try:
            if node.tag == "tag:yaml.org,2002:str":
                return node.value
            constructor = _SCALARS.get(node.tag)
            return constructor(loader, node) if constructor else loader.construct_object(node, deep=True)
        except yaml.constructor.ConstructorError as exc:
            diagnostics.error(f"cannot read value: {exc.problem}", _location(file, node))
            return None

    def _build_collection(node: yaml.Node, path: DataPath) -> Any:
        if isinstance(node, yaml.SequenceNode):
            return [build(item, path + (i,)) for i, item in enumerate(node.value)]
        result: dict[Any, Any] = {}
        try:
            loader.flatten_mapping(node)
        except yaml.constructor.ConstructorError as exc:
            diagnostics.error(f"cannot merge: {exc.problem}", _mark_location(file, exc.problem_mark), hint="`<<:` takes a mapping or a list of mappings")
            return result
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

    try:
        return build(root, ()), source
    except LimitError as exc:
        diagnostics.error(exc.message, _mark_location(file, exc.mark), hint=exc.hint)
        return None, source


def read_yaml_file(path: Path, diagnostics: Diagnostics, display: str | None = None) -> tuple[Any, SourceMap]:
    """Read a YAML file; an unreadable file is a diagnostic, not an exception."""
    name = display or str(path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            diagnostics.error(*_too_large(name, size))
            return None, SourceMap(name)
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        diagnostics.error(f"file not found: {name}", Location(name), hint="check the path; includes are relative to the including file")
        return None, SourceMap(name)
    except UnicodeDecodeError as exc:
        diagnostics.error(f"{name} is not UTF-8 text (byte {exc.start} is 0x{exc.object[exc.start]:02x})", Location(name), hint="save the file as UTF-8")
        return None, SourceMap(name)
    except OSError as exc:
        diagnostics.error(f"cannot read {name}: {exc.strerror or exc}", Location(name))
        return None, SourceMap(name)
    return read_yaml(text, name, diagnostics)
