"""The report's statistics against scipy and numpy on hand-made data; the per-goal LP and goal names on hand-made
fields and events."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from dfc.report import stats
from dfc.report.data import Goal, goal_lp, goals_from_events, goals_lp, per_second


def test_mean_sd_is_numpy_mean_and_sample_sd_of_the_defined_values():
    value = stats.mean_sd([1.0, None, 2.0, float("nan"), 6.0])
    assert value.n == 3 and value.mean == pytest.approx(3.0) and value.sd == pytest.approx(np.std([1, 2, 6], ddof=1))
    assert value.text(1) == "3.0 ± 2.6"
    assert stats.mean_sd([4.0]).text(0) == "4" and stats.mean_sd([]).text() == "–"


def test_kruskal_is_scipys_and_undefined_cases_say_why():
    rng = np.random.default_rng(3)
    groups = [rng.normal(m, 1.0, 20) for m in (0.0, 0.5, 1.0, 3.0)]
    ours, theirs = stats.kruskal(groups), sps.kruskal(*groups)
    assert ours.statistic == pytest.approx(theirs.statistic) and ours.p == pytest.approx(theirs.pvalue) and ours.sizes == (20,) * 4
    assert stats.kruskal([[1.0, 2.0], []]).note == "a group has no value"
    assert stats.kruskal([[1.0, 1.0], [1.0]]).p is None


@pytest.mark.parametrize("shift", [0.0, 0.7, 5.0])
def test_mann_whitney_is_scipys_two_sided_default(shift):
    rng = np.random.default_rng(7)
    a, b = rng.normal(0, 1, 20), rng.normal(shift, 1, 20)
    ours, theirs = stats.mann_whitney(a, b), sps.mannwhitneyu(a, b, alternative="two-sided")
    assert ours.statistic == pytest.approx(theirs.statistic) and ours.p == pytest.approx(theirs.pvalue)


def test_mann_whitney_bounds_are_those_of_complete_separation():
    a, b = np.arange(20.0), np.arange(20.0) + 100
    assert stats.mwu_min_p_normal(20, 20) == pytest.approx(sps.mannwhitneyu(a, b, method="asymptotic").pvalue)
    assert stats.mwu_min_p_exact(20, 20) == pytest.approx(sps.mannwhitneyu(a, b, method="exact").pvalue)
    assert stats.mwu_min_p_exact(20, 20) == pytest.approx(2 / math.comb(40, 20))


def test_exact_p_values_equal_scipys_exact_test_at_every_u():
    table = stats.mwu_exact_p_values(6, 5)
    for shift in range(0, 12):  # a against b moved past it one value at a time: U from 0 upwards
        a = np.arange(6.0) + shift + 0.5
        b = np.arange(5.0) * 1.0
        res = sps.mannwhitneyu(a, b, method="exact")
        u = min(res.statistic, 30 - res.statistic)
        assert table[int(u)] == pytest.approx(res.pvalue)


def test_printed_match_uses_the_printed_digits():
    assert stats.printed_match(0.03, np.array([0.0349])) and not stats.printed_match(0.03, np.array([0.0351]))
    assert stats.printed_match(1.18e-9, np.array([1.184e-9])) and not stats.printed_match(1.18e-9, np.array([1.19e-9]))


def test_learning_time_is_the_last_time_above_001_within_the_interval():
    t = np.arange(1.0, 11.0)
    lp = np.array([0, 0.2, 0.3, 0.05, 0.02, 0.005, 0.0, 0.011, 0.001, 0.0])
    assert stats.learning_time(t, lp, 10.0) == stats.LearningTime(8.0, False)
    assert stats.learning_time(t, lp, 5.0) == stats.LearningTime(5.0, True)  # still above at the interval's end
    assert stats.learning_time(t, np.zeros(10), 10.0) == stats.LearningTime(None, False)


def test_ratio_and_p_format():
    assert stats.ratio(6.0, 4.0) == 1.5 and stats.ratio(1.0, 0.0) is None and stats.ratio(None, 2.0) is None
    assert stats.fmt_p(0.1696) == "0.17" and stats.fmt_p(3.85e-9) == "3.85e-09" and stats.fmt_p(None) == "–"


def test_goal_lp_reads_rows_as_goal_position_and_columns_as_colour():
    field = np.zeros((3, 100, 100), np.float32)
    field[1, 75, 24] = 0.3  # a bump at (row = field position 75, column = colour 24)
    field[2, 77, 26] = 0.2  # two cells off: still in the window
    field[2, 78, 24] = 0.9  # three cells off: outside
    lp = goal_lp(field, Goal("up", "cube", 75.2, 24.0, 0.0))
    assert lp.tolist() == pytest.approx([0.0, 0.3, 0.2])
    assert goal_lp(field, Goal("swapped", "cube", 24.0, 75.0, 0.0)).tolist() == [0.0, 0.0, 0.0]
    assert goal_lp(field, Goal("no colour", "x", 75.0, None, 0.0)).tolist() == [0.0, 0.0, 0.0]


def test_goal_names_from_the_fixed_goal_protocol_else_in_discovery_order():
    panda = [{"kind": "goal_discovered", "time_s": 5.0, "object": "ball", "field_position": 30.0, "detail": "dmp 0, goal left, 41 demonstration points"},
             {"kind": "error", "time_s": 6.0, "object": "ball", "field_position": 30.0, "detail": "dmp 0: first error"},
             {"kind": "goal_discovered", "time_s": 9.0, "object": "ball", "field_position": 80.0, "detail": "dmp 1, 40 demonstration points"}]
    goals = goals_from_events(panda)
    assert [(g.name, g.object, g.colour_code, g.discovered_s) for g in goals] == [("left", "ball", 80.0, 5.0), ("goal 2", "ball", 80.0, 9.0)]
    replay = [{"kind": "goal_discovered", "time_s": 0.2, "object": "", "field_position": 87.0, "detail": "colour 55"}]
    assert [(g.name, g.object, g.colour_code) for g in goals_from_events(replay)] == [("goal 1", "cylinder", 55.0)]


def test_per_second_keeps_1s_recordings_and_takes_the_max_of_faster_ones():
    t, v = per_second(np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 3.0]))
    assert t.tolist() == [1, 2, 3] and v.tolist() == [1, 2, 3]
    t, v = per_second(np.arange(1, 21) * 0.1, np.arange(20.0).reshape(20, 1))
    assert t.tolist() == [1.0, 2.0] and v[:, 0].tolist() == [9.0, 19.0]


def test_goals_lp_reads_the_field_in_blocks_with_the_same_result():
    rng = np.random.default_rng(1)
    field = rng.random((37, 100, 100)).astype(np.float32)
    goals = [Goal("a", "cube", 10.0, 24.0, 0.0), Goal("b", "cube", 99.0, 1.0, 0.0), Goal("c", "x", 50.0, None, 0.0)]
    both = goals_lp(field, goals, block=8)
    assert both.shape == (37, 3)
    for j, goal in enumerate(goals):
        assert both[:, j].tolist() == goal_lp(field, goal).tolist()
    assert goals_lp(field, []).shape == (37, 0)


def test_mean_sd_curves_use_the_runs_that_reach_each_time():
    from dfc.report.figures import mean_sd_curves

    mean, sd, length = mean_sd_curves([np.array([1.0, 2.0, 3.0]), np.array([3.0, 4.0])])
    assert length == 3 and mean.tolist() == [2.0, 3.0, 3.0]
    assert sd.tolist() == pytest.approx([np.std([1, 3], ddof=1), np.std([2, 4], ddof=1), 0.0])
