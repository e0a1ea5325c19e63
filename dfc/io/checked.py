"""Telling an importer's bug from a file's out-of-range values when the generated YAML does not validate.

An importer copies numbers from the file it reads; a sigma of 1e300 or a field of 10^20 cells passes
through it and is refused only by dfc's own checks (``dfc.lang.schema``: finite numbers, ``MAX_SIGMA``,
``MAX_CELLS``, ``MAX_KERNEL_CELLS``). Those refusals are the user's: ``out_of_range`` returns their
messages when every error is one of them, else ``None`` (an error the importer itself caused).
"""

from __future__ import annotations

from typing import Optional

from dfc.lang.diagnostics import Diagnostics

_RANGE_CODES = ("less_than_equal", "less_than", "greater_than", "greater_than_equal", "finite_number")


def out_of_range(diagnostics: Diagnostics, written: str, shown: str) -> Optional[str]:
    """The errors as lines (``written`` path replaced by ``shown``) if all are value-range errors."""
    errors = diagnostics.errors
    if not errors or not all(d.code in _RANGE_CODES or "dfc's limit" in d.message for d in errors):
        return None
    lines = [f"{d.location}: {d.message}".replace(written, shown) for d in errors[:8]]
    return "values in the file are outside what dfc accepts:\n  " + "\n  ".join(lines)
