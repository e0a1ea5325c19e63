"""The naming rule shared by the importers.

A foreign name becomes a dfc name by replacing every run of characters outside ``[A-Za-z0-9_]`` with
``_`` and stripping leading/trailing ``_`` (``field u`` -> ``field_u``, ``decision   tonic`` ->
``decision_tonic``). A name that would start with a digit gets ``n_`` in front; an empty one becomes
``unnamed``. Collisions within one scope get a numeric suffix (``_2``, ``_3``, ...) and are reported.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_RUN = re.compile(r"[^A-Za-z0-9_]+")


def sanitize(name: str) -> str:
    text = _RUN.sub("_", name).strip("_")
    if not text:
        return "unnamed"
    return f"n_{text}" if text[0].isdigit() else text


@dataclass
class NameTable:
    """Unique sanitized names within one scope (a module); remembers every renaming and collision."""

    used: dict[str, str] = field(default_factory=dict)  # dfc name -> original
    collisions: list[tuple[str, str, str]] = field(default_factory=list)  # (original, wanted, given)

    def add(self, original: str) -> str:
        wanted = sanitize(original)
        given = wanted
        n = 2
        while given in self.used:
            given = f"{wanted}_{n}"
            n += 1
        if given != wanted:
            self.collisions.append((original, wanted, given))
        self.used[given] = original
        return given
