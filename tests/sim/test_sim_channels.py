"""Field encodings of the paper's plugins: bumps, MotorTwoDim, PosToField, goal angles, configuration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.channels import (
    MotorCommandDecoder,
    gauss2d,
    goal_field_position,
    object_position_field,
    paper_goal_angle,
    peak_cell,
    selected_position_field,
    selection_midpoint,
)
from sim.config import WorkspaceMapping, world_config

MAPPING = WorkspaceMapping()


def test_bumps_are_unnormalised_gaussians_of_sigma_3():
    bump = gauss2d((100, 100), 40.0, 24.0, amplitude=0.7)
    assert bump[40, 24] == pytest.approx(0.7)
    assert bump[43, 24] == pytest.approx(0.7 * math.exp(-0.5))
    assert bump[40, 21] == pytest.approx(0.7 * math.exp(-0.5))


def test_workspace_mapping_matches_the_plugins():
    assert MAPPING.point(0, 0) == pytest.approx((0.15, 0.35))
    assert MAPPING.point(100, 100) == pytest.approx((0.75, -0.35))
    assert MAPPING.point(50, 50) == pytest.approx((0.45, 0.0))
    assert MAPPING.cell(*MAPPING.point(37, 61)) == pytest.approx((37, 61))


@pytest.mark.parametrize(
    ("displacement", "angle", "position"),
    [((1, 0), -math.pi / 4, 37.5), ((0, 1), math.pi / 4, 62.5), ((-1, 0), 3 * math.pi / 4, 87.5),
     ((0, -1), -3 * math.pi / 4, 12.5), ((1, 1), 0.0, 50.0)],
)
def test_goal_angles_are_relative_to_the_diagonal(displacement, angle, position):
    assert paper_goal_angle(*displacement) == pytest.approx(angle)
    assert goal_field_position(paper_goal_angle(*displacement)) == pytest.approx(position, abs=0.05)


def test_motor_decoder_sends_a_steady_peak_once_and_a_moved_peak_again():
    decoder = MotorCommandDecoder(MAPPING)
    peak = gauss2d((100, 100), 30, 60)
    first = decoder.decode(peak)
    assert (first.row, first.col) == (30, 60)
    assert (first.x, first.y) == pytest.approx(MAPPING.point(30, 60))
    assert decoder.decode(peak) is None  # did not move
    assert decoder.decode(gauss2d((100, 100), 31, 61)) is None  # moved by less than 2 cells
    moved = decoder.decode(gauss2d((100, 100), 33, 61))
    assert (moved.row, moved.col) == (33, 61)
    assert decoder.decode(np.zeros((100, 100))) is None
    again = decoder.decode(gauss2d((100, 100), 33, 61))  # vanished and came back: sent again
    assert (again.row, again.col) == (33, 61)


def test_motor_decoder_ignores_sub_threshold_fields_and_the_zero_row_and_column():
    decoder = MotorCommandDecoder(MAPPING)
    assert decoder.decode(0.79 * gauss2d((100, 100), 30, 60)) is None
    assert decoder.decode(gauss2d((100, 100), 0, 60)) is None
    assert decoder.decode(gauss2d((100, 100), 30, 0)) is None


def test_peak_cell_takes_the_first_maximum_in_row_major_order():
    field = np.zeros((5, 5))
    field[1, 3] = field[3, 1] = 0.9
    assert peak_cell(field, 0.8) == (1, 3)
    assert peak_cell(field, 0.9) is None


def test_object_selection_midpoint_and_last_match():
    decision = np.zeros(100)
    decision[50:61] = 1.0
    assert selection_midpoint(decision) == 55.0
    assert selection_midpoint(np.zeros(100)) == 50.0
    visible = [(55.0, 0.45, 0.0), (57.0, 0.30, 0.2), (80.0, 0.6, -0.2)]
    field = object_position_field(MAPPING, decision, visible)
    assert np.unravel_index(np.argmax(field), field.shape) == (21, 25)  # the last match within 10: (0.30, 0.2)
    assert not object_position_field(MAPPING, decision, [(80.0, 0.6, -0.2)]).any()
    # the world keeps the field between ticks and makes it from the midpoint: the same array as from the decision
    assert np.array_equal(selected_position_field(MAPPING, 55.0, visible), field)
    assert not selected_position_field(MAPPING, 20.0, visible).any()  # no colour within 10 of 20


def test_world_config_accepts_plain_overrides_and_names_bad_ones():
    config = world_config(objects=["cube", "ball"], camera={"width": 320, "height": 180},
                          motion={"home": [0.3, 0.0, 0.28]}, introductions=[[1000, "ball"]])
    assert [o.name for o in config.objects] == ["cube", "ball"]
    assert config.camera.width == 320 and config.motion.home == (0.3, 0.0, 0.28)
    assert config.introductions == ((1000.0, "ball"),)
    with pytest.raises(TypeError, match="camera.*zoom"):
        world_config(camera={"zoom": 2})
    with pytest.raises(ValueError, match="unknown object 'ghost'"):
        world_config(introductions=[(10, "ghost")])
    with pytest.raises(ValueError, match="multiple of control_hz"):
        world_config(physics_hz=250)


def test_peak_cell_and_midpoint_agree_with_their_numpy_definitions_on_random_fields():
    """The fast forms (no unravel_index, no flatnonzero) give the definitions' answers, ints included."""
    rng = np.random.default_rng(3)
    for dtype in (np.float32, np.float64):
        for _ in range(500):
            field = (rng.random((100, 100)) * rng.uniform(0.5, 1.2)).astype(dtype)
            flat = int(np.argmax(field))
            expected = tuple(int(i) for i in np.unravel_index(flat, field.shape)) if field.flat[flat] > 0.8 else None
            found = peak_cell(field, 0.8)
            assert found == expected and (found is None or all(type(i) is int for i in found))
            decision = (rng.random(100) * rng.uniform(0.5, 1.3)).astype(dtype)
            above = np.flatnonzero(decision > 0.9)
            assert selection_midpoint(decision) == (50.0 if above.size == 0 else (float(above[0]) + float(above[-1])) / 2.0)
