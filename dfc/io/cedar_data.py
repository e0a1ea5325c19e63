"""Read Cedar's saved state (``ARCH.json.data``).

The data file is JSON (duplicate keys possible, as in the architecture file) nesting group names down to
element names: ``{"IM update 2": {"IMs": {"OUTPUT": {"activation": "Mat,CV_32F,100,100\\n0,0,..."}}}}``.
Each leaf is one slot: a header ``Mat,<type>,<rows>,<cols>`` and the values, row-major, separated by
commas (and possibly newlines). A 0-D value is 1x1, a 1-D value of N cells N x 1 (or 1 x N).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dfc.io.cedar_json import CedarImportError, Group, Obj, items_of, parse_json


@dataclass
class SavedSlot:
    element: str  # Cedar path, e.g. "IM update 2/IMs"
    role: str  # OUTPUT, BUFFER, ...
    slot: str
    values: np.ndarray  # (rows, cols)


def read_data(path: Path, root: Group) -> list[SavedSlot]:
    """Every saved slot of the data file; an entry naming no element of ``root`` is an error."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CedarImportError(f"cannot read the data file {path}: {exc}") from None
    doc = parse_json(text, str(path))
    if not isinstance(doc, Obj):
        raise CedarImportError(f"{path}: a Cedar data file is a JSON object of groups and elements")
    found: list[SavedSlot] = []
    _walk(doc, root, path, found)
    return found


def _walk(doc: Obj, group: Group, path: Path, found: list[SavedSlot]) -> None:
    for name, value in items_of(doc):
        if name in group.groups and isinstance(value, Obj):
            _walk(value, group.groups[name], path, found)
            continue
        if name not in group.steps:
            raise CedarImportError(f"{path}: saved data for `{_join(group.path, name)}`, which is not an element of the architecture")
        for role, slots in items_of(value):
            for slot, text in items_of(slots):
                found.append(SavedSlot(_join(group.path, name), role, slot, parse_mat(text, f"{path}: `{_join(group.path, name)}` {role}/{slot}")))


def parse_mat(text: object, where: str) -> np.ndarray:
    """``"Mat,CV_32F,2,2\\n1,2,3,4"`` -> a (2, 2) float64 array."""
    if not isinstance(text, str):
        raise CedarImportError(f"{where}: expected a `Mat,<type>,<rows>,<cols>` string")
    head, _, body = text.partition("\n")
    parts = [p.strip() for p in head.split(",")]
    if len(parts) != 4 or parts[0] != "Mat" or not parts[2].isdigit() or not parts[3].isdigit():
        raise CedarImportError(f"{where}: cannot read the matrix header `{head[:40]}` (expected `Mat,<type>,<rows>,<cols>`)")
    rows, cols = int(parts[2]), int(parts[3])
    tokens = [t for t in body.replace("\n", ",").split(",") if t.strip()]
    try:
        values = np.array([float(t) for t in tokens], dtype=np.float64)
    except ValueError as exc:
        raise CedarImportError(f"{where}: {exc}") from None
    if values.size != rows * cols:
        raise CedarImportError(f"{where}: the header says {rows}x{cols} = {rows * cols} values but there are {values.size}")
    return values.reshape(rows, cols)


def _join(group_path: str, name: str) -> str:
    return f"{group_path}/{name}" if group_path else name
