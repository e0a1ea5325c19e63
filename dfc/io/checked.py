"""Telling an importer's bug from a file's out-of-range values when the generated YAML does not validate.

An importer copies numbers from the file it reads; a sigma of 1e300, a field of 10^20 cells or a tau
of 1 ms at dt = 20 ms passes through it and is refused only by dfc's own checks (``dfc.lang.schema``:
finite numbers, ``MAX_SIGMA``, ``MAX_CELLS``, ``MAX_KERNEL_CELLS``; ``dfc.graph.checks``: a diverging
Euler step). Those refusals are the user's: ``out_of_range`` returns their messages when every error is
one of them, else ``None`` (an error the importer itself caused).
"""

from __future__ import annotations

from typing import Optional

from dfc.lang.diagnostics import Diagnostics

_RANGE_WORDS = ("dfc's limit", "must be greater than 0", "must be 0 or greater")  # dfc.lang.schema's own checks
_RANGE_CODES = ("less_than_equal", "less_than", "greater_than", "greater_than_equal", "finite_number", "unstable")


def out_of_range(diagnostics: Diagnostics, written: str, shown: str) -> Optional[str]:
    """The errors as lines (``written`` path replaced by ``shown``) if all are value-range errors."""
    errors = diagnostics.errors
    if not errors or not all(d.code in _RANGE_CODES or any(w in d.message for w in _RANGE_WORDS) for d in errors):
        return None
    lines = [f"{d.location}: {d.message}".replace(written, shown) for d in errors[:8]]
    return "values in the file are outside what dfc accepts:\n  " + "\n  ".join(lines)
