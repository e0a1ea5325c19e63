"""Parameter overrides from the command line (``-p habituation.tau_build=4s``) and from preset files.

A key is a dotted path: module instances first, then either a parameter the module declares
(``habituation.tau_build``) or an element attribute (``habituation.visual_memory.tau_build``,
``u.sigmoid.beta``), like Hydra overrides. Later overrides win: presets in the order given, then ``-p``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dfc.lang.diagnostics import Diagnostics, Location, did_you_mean
from dfc.lang.yamlsource import read_yaml, read_yaml_file

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.([A-Za-z_][A-Za-z0-9_]*|[0-9]+))*$")
"""Dotted names; a part after the first may be a list index (`u.lateral.1.sigma`)."""
COMMAND_LINE = "<command line>"


@dataclass
class Override:
    key: str
    value: Any
    location: Location
    claimed: bool = False

    @property
    def parts(self) -> list[str]:
        return self.key.split(".")


def parse_assignment(text: str, diagnostics: Diagnostics) -> Override | None:
    """``"a.b=4s"`` -> Override("a.b", "4s"); the value is read as a YAML scalar (``-2`` is a number)."""
    where = Location(f"{COMMAND_LINE}: -p {text}")
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        diagnostics.error(f"`{text}` is not an assignment", where, hint="write -p name=value, e.g. -p habituation.tau_build=4s")
        return None
    if not _KEY.match(key):
        diagnostics.error(f"`{key}` is not a parameter path", where, hint="use dotted names, e.g. module.parameter or element.attribute")
        return None
    problems = Diagnostics()
    value, _ = read_yaml(raw.strip() or "''", where.file, problems)
    for problem in problems.items:  # positions inside a one-line value would only confuse: report at `-p`
        diagnostics.error(f"cannot read the value of `{key}`: {problem.message}", where, hint=problem.hint)
    return None if problems.has_errors() else Override(key, value, where)


def _flatten(data: Any, prefix: str, source_map: Any, path: tuple, out: list[Override], diagnostics: Diagnostics) -> None:
    for key, value in data.items():
        if not isinstance(key, str) or not _KEY.match(key if not prefix or not key.split(".")[0].isdigit() else "x." + key):
            diagnostics.error(f"`{key}` is not a parameter path", source_map.key(path + (key,)))
            continue
        full = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            _flatten(value, full, source_map, path + (key,), out, diagnostics)
        else:
            out.append(Override(full, value, source_map.value(path + (key,))))


def read_preset(path: Path, diagnostics: Diagnostics) -> list[Override]:
    """A preset file: ``parameters:`` (nested or dotted keys) plus optional ``name``/``description``."""
    data, source_map = read_yaml_file(path, diagnostics)
    if data is None:
        return []
    if not isinstance(data, dict):
        diagnostics.error("a preset is a mapping with `parameters:`", source_map.value(()))
        return []
    allowed = ("name", "description", "parameters")
    for key in (k for k in data if k not in allowed):
        hint = did_you_mean(str(key), allowed) or "a preset has `name`, `description` and `parameters`"
        diagnostics.error(f"unknown key `{key}` in preset", source_map.key((key,)), hint=hint)
    parameters = data.get("parameters", {})
    if not isinstance(parameters, dict):
        diagnostics.error("`parameters` must be a mapping of parameter paths to values", source_map.value(("parameters",)))
        return []
    out: list[Override] = []
    _flatten(parameters, "", source_map, ("parameters",), out, diagnostics)
    return out
