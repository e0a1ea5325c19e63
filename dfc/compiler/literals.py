"""Small helpers for writing NumPy source."""

from __future__ import annotations


def _lit(x: float) -> str:
    """A float literal that reads back to the same double."""
    return repr(float(x))


def _bcast(nd: int) -> str:
    """Index turning a (B,) array into (B, 1, ..., 1) with nd trailing axes."""
    return "" if nd == 0 else "[:, " + ", ".join(["None"] * nd) + "]"
