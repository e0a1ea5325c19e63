"""The state a dynamic element starts from: a field its resting level h (or its `initial`), a trace or a boost its
`initial` (0 unless given), an imported element the array its file held (Cedar's .data)."""

from __future__ import annotations

from typing import Any


def initial_value(node: Any) -> Any:
    """The value a dynamic element starts from (scalar or array without the batch axis)."""
    element = node.element
    if element is not None and element.initial_array is not None:
        return element.initial_array
    spec = node.spec
    if node.kind == "field":
        return spec.resting_level if spec.initial is None else spec.initial
    return 0.0 if getattr(spec, "initial", None) is None else spec.initial
