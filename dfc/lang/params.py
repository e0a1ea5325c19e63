"""Parameters: ``${name}`` references and their values.

A string that is exactly ``${expr}`` takes the value of the expression (keeping its type); a string
containing ``${expr}`` among other text has the value interpolated. Expressions are parameter names,
numbers, ``+ - * /`` and parentheses; durations take part as quantities (``${2 * tau}`` with ``tau: 4 s``
gives ``8000 ms``). ``$${`` writes a literal ``${``.
"""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass, replace
from typing import Any, Callable, Mapping

from dfc.lang.diagnostics import Diagnostics, Location, did_you_mean
from dfc.units import UnitError, format_duration, parse_duration_ms

_REFERENCE = re.compile(r"(?<!\$)\$\{([^}]*)\}")


class ParameterError(ValueError):
    """A reference that cannot be evaluated; the message says why and how to fix it."""


@dataclass(frozen=True)
class Duration:
    """A duration taking part in parameter arithmetic, in milliseconds."""

    ms: float

    def __str__(self) -> str:
        return format_duration(self.ms)


def _as_quantity(value: Any, name: str) -> float | Duration:
    if isinstance(value, bool):
        raise ParameterError(f"`{name}` is a boolean and cannot be used in arithmetic")
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, str):
        try:
            return Duration(parse_duration_ms(value))
        except UnitError:
            pass
    raise ParameterError(f"`{name}` = {value!r} is neither a number nor a duration and cannot be used in arithmetic")


def _arith(op: ast.operator, a: float | Duration, b: float | Duration) -> float | Duration:
    da, db = isinstance(a, Duration), isinstance(b, Duration)
    x = a.ms if da else a
    y = b.ms if db else b
    if isinstance(op, (ast.Add, ast.Sub)):
        if da != db:
            raise ParameterError("cannot add or subtract a duration and a plain number")
        result = x + y if isinstance(op, ast.Add) else x - y
        return Duration(result) if da else result
    if isinstance(op, ast.Mult):
        if da and db:
            raise ParameterError("cannot multiply two durations")
        return Duration(x * y) if (da or db) else x * y
    if isinstance(op, ast.Div):
        if db and not da:
            raise ParameterError("cannot divide a number by a duration")
        if y == 0:
            raise ParameterError("division by zero")
        return x / y if da == db else Duration(x / y)
    raise ParameterError("only + - * / are allowed in parameter expressions")


def evaluate(expression: str, lookup: Callable[[str], Any]) -> Any:
    """The value of ``expression``; ``lookup(name)`` returns a parameter's value or raises KeyError."""
    text = expression.strip()
    if len(text) > 500:  # hostile-input limit (docs/reliability.md)
        raise ParameterError(f"the expression is {len(text)} characters long; dfc's limit is 500")
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        raise ParameterError(f"cannot read the expression `{text[:80]}`; use names, numbers and + - * /") from None
    if isinstance(tree.body, ast.Name):
        return lookup(tree.body.id)

    def walk(node: ast.AST) -> float | Duration:
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return node.value
        if isinstance(node, ast.Name):
            return _as_quantity(lookup(node.id), node.id)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            value = walk(node.operand)
            sign = -1 if isinstance(node.op, ast.USub) else 1
            return Duration(sign * value.ms) if isinstance(value, Duration) else sign * value
        if isinstance(node, ast.BinOp):
            return _arith(node.op, walk(node.left), walk(node.right))
        raise ParameterError(f"`{text}` is not allowed in a parameter expression; use names, numbers and + - * /")

    result = walk(tree.body)
    if isinstance(result, Duration):
        return str(result)
    if isinstance(result, float) and math.isfinite(result) and result.is_integer() and "/" not in text and "." not in text:
        return int(result)
    return result


def substitute_string(text: str, lookup: Callable[[str], Any]) -> Any:
    """Replace every ``${expr}`` in ``text``. Raises ParameterError."""
    whole = _REFERENCE.fullmatch(text)
    if whole:
        return evaluate(whole.group(1), lookup)
    if "${" not in text:
        return text

    def replace(match: re.Match[str]) -> str:
        value = evaluate(match.group(1), lookup)
        if isinstance(value, (list, dict)):
            raise ParameterError(f"`{match.group(1)}` is a list and cannot be placed inside a text")
        return str(value)

    return _REFERENCE.sub(replace, text).replace("$${", "${")


class Scope:
    """The parameters visible in one module: their values, resolving references among themselves."""

    def __init__(self, values: Mapping[str, Any], locations: Mapping[str, Location], module: str):
        self._raw = dict(values)
        self._locations = dict(locations)
        self._resolved: dict[str, Any] = {}
        self._resolving: list[str] = []
        self.module = module
        self.used: set[str] = set()
        self._depends: dict[str, set[str]] = {}
        """Parameter -> the parameters its value refers to."""
        self.origins: dict[tuple[Any, ...], list[str]] = {}
        """Data path of a substituted value (``substitute_tree``) -> the parameters its ``${...}`` named."""

    @property
    def names(self) -> list[str]:
        return list(self._raw)

    def location(self, name: str) -> Location | None:
        return self._locations.get(name)

    def lookup(self, name: str) -> Any:
        if name not in self._raw:
            where = f" of module `{self.module}`" if self.module else ""
            hint = did_you_mean(name, self._raw)
            raise ParameterError(
                f"unknown parameter `{name}`{where}" + (f"; {hint}" if hint else "; declare it under `parameters:`")
            )
        self.used.add(name)
        if self._resolving:
            self._depends.setdefault(self._resolving[-1], set()).add(name)
        if name in self._resolved:
            return self._resolved[name]
        if name in self._resolving:
            cycle = " -> ".join(self._resolving[self._resolving.index(name):] + [name])
            raise ParameterError(f"parameters refer to each other in a cycle: {cycle}")
        if len(self._resolving) >= 100:  # hostile-input limit (docs/reliability.md)
            raise ParameterError(f"parameters refer to parameters more than 100 levels deep (dfc's limit), from `{self._resolving[0]}`")
        self._resolving.append(name)
        try:
            value = self._substitute(self._raw[name])
        finally:
            self._resolving.pop()
        self._resolved[name] = value
        return value

    def _substitute(self, value: Any) -> Any:
        if isinstance(value, str):
            return substitute_string(value, self.lookup)
        if isinstance(value, list):
            return [self._substitute(v) for v in value]
        return value

    def resolved(self, diagnostics: Diagnostics, fallback: Location) -> dict[str, Any]:
        """Every parameter's final value; errors go to ``diagnostics``. Marks none as used."""
        out: dict[str, Any] = {}
        for name in self._raw:
            try:
                out[name] = self.lookup(name)
            except ParameterError as exc:
                diagnostics.error(str(exc), self._locations.get(name, fallback), code="parameter")
        self.used = set()
        return out

    def explain(self, diagnostics: Diagnostics, since: int, location_of: Callable[[tuple[Any, ...]], Location]) -> None:
        """Errors (from index ``since`` on) found at a value that a ``${...}`` gave also say where its
        parameters are set: a bad value is fixed where it is defined, not where it is used."""
        at = {location_of(path): names for path, names in self.origins.items()}
        for i in range(since, len(diagnostics.items)):
            item = diagnostics.items[i]
            names = [n for n in at.get(item.location, ()) if n in self._locations] if item.severity == "error" else []
            if not names:
                continue
            where = "; ".join(f"parameter `{n}` is set at {self._locations[n]}" for n in dict.fromkeys(names))
            refs = ", ".join(f"`${{{n}}}`" for n in dict.fromkeys(names))
            extra = f"the value comes from {refs}: {where}; fix it there"
            diagnostics.items[i] = replace(item, hint=f"{item.hint}; {extra}" if item.hint else extra)

    def unused(self) -> list[str]:
        """Parameters that nothing refers to since ``resolved``, directly or through another parameter."""
        reached, todo = set(), list(self.used)
        while todo:
            name = todo.pop()
            if name not in reached:
                reached.add(name)
                todo.extend(self._depends.get(name, ()))
        return [name for name in self._raw if name not in reached]


def substitute_tree(
    data: Any,
    scope: Scope,
    on_error: Callable[[tuple[Any, ...], str], None],
    skip: Callable[[tuple[Any, ...]], bool] = lambda path: False,
    path: tuple[Any, ...] = (),
) -> Any:
    """A copy of ``data`` with every reference substituted; ``skip(path)`` leaves a subtree untouched."""
    if skip(path):
        return data
    if isinstance(data, dict):
        return {k: substitute_tree(v, scope, on_error, skip, path + (k,)) for k, v in data.items()}
    if isinstance(data, list):
        return [substitute_tree(v, scope, on_error, skip, path + (i,)) for i, v in enumerate(data)]
    if isinstance(data, str) and "${" in data:
        named: list[str] = []

        def lookup(name: str) -> Any:
            named.append(name)
            return scope.lookup(name)

        try:
            value = substitute_string(data, lookup)
            scope.origins[path] = named
            return value
        except ParameterError as exc:
            on_error(path, str(exc))
            return data
    return data
