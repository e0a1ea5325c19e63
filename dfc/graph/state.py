"""The state a dynamic element starts from: the rule of its kind (``dfc.lang.kinds``: a field its resting level
h or its `initial`, a trace or a boost its `initial`, 0 unless given), or the array its file held (``initial_file``,
Cedar's .data)."""

from __future__ import annotations

from typing import Any

from dfc.lang.kinds import initial_value as kind_initial_value


def initial_value(node: Any) -> Any:
    """The value a dynamic element starts from (scalar or array without the batch axis)."""
    element = node.element
    if element is not None and element.initial_array is not None:
        return element.initial_array
    return kind_initial_value(node.kind, node.spec)
