"""Field-space encoding of the world's sensors and decoding of its actuators.

These replace the paper's Cedar/ROS plugins (``/work/shared/reference/cedar-semantics.md`` section 5):

* bumps are un-normalised Gaussians ``A * exp(-((i - c_r)^2 + (j - c_c)^2) / (2 sigma^2))`` over the whole field
  (Cedar's ``gaussMatrix``), sigma = 3 cells;
* ``MotorTwoDim``: arg-max of the cells above 0.8 of the motor field -> end-effector pose, sent only when the peak moved
  by at least 2 cells since the previous tick and is in neither row 0 nor column 0;
* ``PosToField``: midpoint of the object-decision cells above 0.9 (50 when none) selects the visible objects within 10
  colour units, whose position becomes a bump on the workspace field (the last match wins);
* the paper's goal angle ``atan2(r x d, r . d)`` with ``r = (0.1, 0.1)`` and its field position
  ``100 (angle + 3.14) / 6.28`` (``perception_system.py``; the constants 3.14 and 6.28 are the code's).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from sim.config import WorkspaceMapping

BUMP_SIGMA = 3.0
"""Width (cells) of every bump the world writes."""

MOTOR_THRESHOLD = 0.8
MOTOR_TOLERANCE_CELLS = 2
OBJECT_DECISION_THRESHOLD = 0.9
OBJECT_SELECTION_RADIUS = 10.0
GOAL_REFERENCE = (0.1, 0.1)


def gauss1d(size: int, centre: float, amplitude: float = 1.0, sigma: float = BUMP_SIGMA) -> np.ndarray:
    cells = np.arange(size, dtype=float)
    return amplitude * np.exp(-0.5 * ((cells - centre) / sigma) ** 2)


def gauss2d(
    shape: tuple[int, int], row: float, col: float, amplitude: float = 1.0, sigma: float = BUMP_SIGMA
) -> np.ndarray:
    """Separable 2-D bump centred at (row, col)."""
    return amplitude * np.outer(gauss1d(shape[0], row, 1.0, sigma), gauss1d(shape[1], col, 1.0, sigma))


def peak_cell(field: np.ndarray, threshold: float) -> tuple[int, ...] | None:
    """Index of the largest value above ``threshold`` (the first one in row-major order on ties), or None."""
    flat = int(field.argmax())
    value = field.flat[flat]
    if not value > threshold:
        return None
    if field.ndim == 2:  # the motor and goal fields, every tick: np.unravel_index's answer without its cost
        return divmod(flat, field.shape[1])
    return tuple(int(i) for i in np.unravel_index(flat, field.shape))


def paper_goal_angle(dx: float, dy: float) -> float:
    """Signed angle (rad, in (-pi, pi]) of a displacement relative to the +45 degree diagonal ``r = (0.1, 0.1)``."""
    rx, ry = GOAL_REFERENCE
    return math.atan2(rx * dy - ry * dx, rx * dx + ry * dy)


def goal_field_position(angle: float) -> float:
    """The paper's angle -> goal axis mapping, ``100 (angle + 3.14) / 6.28``."""
    return 100.0 * (angle + 3.14) / 6.28


@dataclass(frozen=True)
class MotorPose:
    """An end-effector target decoded from the motor field: the cell and its workspace point."""

    row: int
    col: int
    x: float
    y: float


class MotorCommandDecoder:
    """``MotorTwoDim``: turns the motor field into discrete pose commands.

    The previous tick's peak (``(0, 0)`` when there was none) is remembered whatever happens to the command, as the
    plugin does; so a steady peak is sent once, and a peak that vanishes and comes back at the same cell is sent again.
    """

    def __init__(self, mapping: WorkspaceMapping) -> None:
        self._mapping = mapping
        self._previous = (0, 0)

    def decode(self, motor_field: np.ndarray) -> MotorPose | None:
        peak = peak_cell(motor_field, MOTOR_THRESHOLD)
        row, col = peak if peak is not None else (0, 0)
        previous_row, previous_col = self._previous
        self._previous = (row, col)
        if row == 0 or col == 0:
            return None
        if abs(row - previous_row) < MOTOR_TOLERANCE_CELLS and abs(col - previous_col) < MOTOR_TOLERANCE_CELLS:
            return None
        x, y = self._mapping.point(row, col)
        return MotorPose(row=row, col=col, x=x, y=y)


def selection_midpoint(object_decision: np.ndarray) -> float:
    """Midpoint of the object-decision cells above 0.9, or the middle of the field (50) when there are none."""
    above = (object_decision > OBJECT_DECISION_THRESHOLD).ravel()
    first = int(above.argmax())
    if not above[first]:
        return object_decision.size / 2.0
    last = above.size - 1 - int(above[::-1].argmax())
    return (float(first) + float(last)) / 2.0


def workspace_cell(mapping: WorkspaceMapping, x: float, y: float) -> tuple[int, int] | None:
    """PosToField's cell of a workspace point: both coordinates truncated toward zero, kept if in [0, size]."""
    row_f, col_f = mapping.cell(x, y)
    row, col = int(row_f), int(col_f)
    if 0 <= row <= mapping.rows and 0 <= col <= mapping.cols:
        return row, col
    return None


def object_position_field(
    mapping: WorkspaceMapping,
    object_decision: np.ndarray,
    visible: Iterable[tuple[float, float, float]],
) -> np.ndarray:
    """``PosToField``: bump at the workspace cell of the selected object.

    ``visible`` yields ``(colour_code, x, y)`` of the visible objects; the last one within 10 colour units of the
    selection midpoint wins. All zeros when none is selected.
    """
    return selected_position_field(mapping, selection_midpoint(object_decision), visible)


def selected_position_field(mapping: WorkspaceMapping, midpoint: float, visible: Iterable[tuple[float, float, float]]) -> np.ndarray:
    """``object_position_field`` once the selection midpoint is known (the world keeps the field while neither the
    midpoint nor the visible objects change)."""
    selected = None
    for colour, x, y in visible:
        if abs(colour - midpoint) > OBJECT_SELECTION_RADIUS:
            continue
        cell = workspace_cell(mapping, x, y)
        if cell is not None:
            selected = cell
    return _position_bump(mapping.rows, mapping.cols, selected)


@functools.lru_cache(maxsize=256)
def _position_bump(rows: int, cols: int, cell: tuple[int, int] | None) -> np.ndarray:
    """The (read-only) field of one selected cell: the world senses it every tick, it changes rarely."""
    output = np.zeros((rows, cols)) if cell is None else gauss2d((rows, cols), cell[0], cell[1])
    output.setflags(write=False)
    return output


def one_hot(size: int, index: int) -> np.ndarray:
    vector = np.zeros(size)
    vector[index] = 1.0
    return vector
