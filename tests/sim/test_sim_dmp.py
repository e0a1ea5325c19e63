"""Pastor-2009 DMP: reproduction, generalisation to a new goal, temporal scaling (both forcing approximations)."""

from __future__ import annotations

import numpy as np
import pytest

from sim.config import DMPConfig
from sim.dmp import DMP

DEMO_HZ = 20.0


def minimum_jerk(points: list[tuple[float, float, float]], durations: list[float]) -> np.ndarray:
    """A push-like demonstration at 20 Hz: minimum-jerk segments through the given points, from rest to rest."""
    samples = [np.array(points[0], dtype=float)]
    for start, end, duration in zip(points[:-1], points[1:], durations):
        start, end = np.array(start, dtype=float), np.array(end, dtype=float)
        for k in range(1, round(duration * DEMO_HZ) + 1):
            u = k / (duration * DEMO_HZ)
            samples.append(start + (end - start) * (10 * u**3 - 15 * u**4 + 6 * u**5))
    return np.array(samples)


# home -> above the first pose -> down to 1 cm -> straight stroke: about 40 points, as in the paper.
PUSH_DEMO = minimum_jerk(
    [(0.30, 0.0, 0.30), (0.37, -0.02, 0.25), (0.37, -0.02, 0.01), (0.49, -0.02, 0.01)], [0.5, 0.7, 0.75]
)

FORCINGS = [DMPConfig(forcing="rbf"), DMPConfig(forcing="linear")]


@pytest.mark.parametrize("config", FORCINGS, ids=lambda c: c.forcing)
def test_reproduces_its_demonstration(config):
    assert 35 <= len(PUSH_DEMO) <= 45
    dmp = DMP.learn(PUSH_DEMO, 1.0 / DEMO_HZ, config)
    assert dmp.tau_demo == pytest.approx((len(PUSH_DEMO) - 1) / DEMO_HZ)
    rollout = dmp.rollout(PUSH_DEMO[0], PUSH_DEMO[-1], tau=dmp.tau_demo, dt=1.0 / DEMO_HZ)
    n = len(PUSH_DEMO)
    assert np.allclose(rollout.times[:n], np.arange(n) / DEMO_HZ)
    deviation = np.linalg.norm(rollout.positions[:n] - PUSH_DEMO, axis=1)
    assert deviation.max() < 0.004, f"max deviation {deviation.max():.4f} m"


@pytest.mark.parametrize("config", FORCINGS, ids=lambda c: c.forcing)
def test_converges_to_a_new_goal_from_a_new_start(config):
    dmp = DMP.learn(PUSH_DEMO, 1.0 / DEMO_HZ, config)
    start, goal = np.array([0.32, 0.03, 0.28]), np.array([0.58, 0.12, 0.01])
    rollout = dmp.rollout(start, goal, dt=0.01)
    assert np.array_equal(rollout.positions[0], start)
    assert np.linalg.norm(rollout.positions[-1] - goal) < config.goal_tolerance
    assert rollout.duration >= config.tau_factor * dmp.tau_demo
    # The shape survives: it descends to the goal height first, then strokes along the table.
    low = np.flatnonzero(rollout.positions[:, 2] < goal[2] + 0.01)
    assert rollout.times[low[0]] < 0.6 * rollout.duration
    stroke = rollout.positions[low[0]:]
    assert stroke[-1, 0] - stroke[0, 0] > 0.1


@pytest.mark.parametrize("config", FORCINGS, ids=lambda c: c.forcing)
def test_doubling_tau_doubles_the_duration_of_the_same_path(config):
    dmp = DMP.learn(PUSH_DEMO, 1.0 / DEMO_HZ, config)
    goal = np.array([0.52, 0.05, 0.01])
    normal = dmp.rollout(PUSH_DEMO[0], goal, tau=dmp.tau_demo, dt=0.01)
    slow = dmp.rollout(PUSH_DEMO[0], goal, tau=2 * dmp.tau_demo, dt=0.01)
    assert slow.duration == pytest.approx(2 * normal.duration, rel=0.05)
    # x_slow(2t) = x_normal(t): compare the first tau of the normal rollout with the first 2 tau of the slow one.
    n = round(dmp.tau_demo / 0.01)
    assert np.abs(slow.positions[: 2 * n + 1 : 2] - normal.positions[: n + 1]).max() < 1e-3


def test_default_generation_is_twice_as_slow_as_the_demonstration():
    dmp = DMP.learn(PUSH_DEMO, 1.0 / DEMO_HZ)
    rollout = dmp.rollout(PUSH_DEMO[0], PUSH_DEMO[-1], dt=0.05)
    assert rollout.duration >= 2 * dmp.tau_demo
    assert rollout.duration < 2.5 * dmp.tau_demo


def test_the_paper_constants():
    config = DMPConfig()
    assert (config.stiffness, config.damping) == (100.0, 20.0)
    assert config.damping == pytest.approx(2 * np.sqrt(config.stiffness))  # critically damped
    assert np.exp(-config.phase_decay) == pytest.approx(0.01)  # s(tau) = 0.01


def test_rejects_a_too_short_demonstration():
    with pytest.raises(ValueError, match="at least 3 samples"):
        DMP.learn(np.zeros((2, 3)), 0.05)


def numpy_rollout(dmp: DMP, start: np.ndarray, goal: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The rollout as it was written before it moved to Python floats: NumPy on the (dims,) vectors each step."""
    cfg = dmp.config
    tau = cfg.tau_factor * dmp.tau_demo
    h = cfg.integration_dt
    every = max(1, round(dt / h))
    max_steps = int(np.ceil(cfg.max_duration_factor * tau / h))
    phase = np.exp(-cfg.phase_decay * h * np.arange(max_steps + 1) / tau)
    drive = cfg.stiffness * (goal - np.outer(phase, goal - start) + dmp.forcing(phase))
    x, v = start.copy(), np.zeros_like(start)
    positions, times = [x.copy()], [0.0]
    step, tau_steps = 0, int(np.ceil(tau / h))
    while step < max_steps:
        v = v + h * (drive[step] - cfg.stiffness * x - cfg.damping * v) / tau
        x = x + h * v / tau
        step += 1
        done = step >= tau_steps and float(np.linalg.norm(x - goal)) < cfg.goal_tolerance
        if step % every == 0 or done:
            positions.append(x.copy())
            times.append(step * h)
        if done:
            break
    return np.asarray(times), np.asarray(positions)


@pytest.mark.parametrize("dims", [3, 2], ids=["3-D", "2-D"])
@pytest.mark.parametrize("config", [*FORCINGS, DMPConfig(goal_tolerance=0.02, max_duration_factor=1.2), DMPConfig(goal_tolerance=1e-12)], ids=["rbf", "linear", "loose", "to the horizon"])
def test_rollout_is_bit_identical_to_the_numpy_integration(config, dims):
    """The world's exploitations replay these rollouts: a rounding moved here would move every committed result.
    The rollout makes its drive a block of phases at a time and keeps each block's f(s) for the next rollout of the
    same DMP ("to the horizon" never reaches its goal, so it runs every block); the three-dimensional loop has its
    own code."""
    rng = np.random.default_rng(7)
    for _ in range(6 if config.goal_tolerance > 1e-9 else 2):
        demo = (PUSH_DEMO + rng.normal(0.0, 0.01, PUSH_DEMO.shape))[:, :dims]
        dmp = DMP.learn(demo, 1.0 / DEMO_HZ, config)
        for _ in range(2):  # the second from the kept f(s)
            start, goal = demo[0] + rng.normal(0.0, 0.05, dims), demo[-1] + rng.normal(0.0, 0.05, dims)
            rollout = dmp.rollout(start, goal, dt=1.0 / 60.0)
            times, positions = numpy_rollout(dmp, start, goal, 1.0 / 60.0)
            assert np.array_equal(rollout.times, times) and np.array_equal(rollout.positions, positions)
    if config.goal_tolerance < 1e-9:
        assert rollout.duration == pytest.approx(config.max_duration_factor * config.tau_factor * dmp.tau_demo, abs=0.02)
