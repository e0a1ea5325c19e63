"""Discrete dynamic movement primitives in the form of Pastor et al. (2009), as in the paper's appendix "Dynamic
Motion Primitives". One independent transformation system per dimension, one shared phase::

    tau * dv/dt = K (g - x) - D v - K (g - x0) s + K f(s)
    tau * dx/dt = v
    tau * ds/dt = -alpha s,        s(0) = 1, so s(t) = exp(-alpha t / tau)

with K = 100, D = 20 (critically damped, D = 2 sqrt(K)) and alpha = ln(100) (s = 0.01 at t = tau). ``v`` is the
time-scaled velocity ``tau dx/dt``, so a larger ``tau`` is a proportionally slower copy of the same path.

Learning from a demonstration x(t), t = 0..T sampled every dt (tau_demo = T, x0 = x(0), g = x(T)), uses the
paper's target::

    f_target(t) = (tau * dv/dt + D v) / K - (g - x) + (g - x0) s
                = (tau^2 x'' + D tau x') / K - (g - x) + (g - x0) s

Two approximations of f are offered:

* ``"rbf"`` (default, the paper's equation): ``f(s) = s * sum_i w_i psi_i(s) / sum_i psi_i(s)`` with Gaussian bases
  ``psi_i(s) = exp(-h_i (s - c_i)^2)`` whose centres are spaced evenly in time (``c_i = exp(-alpha i / (N - 1))``)
  and ``h_i = 1 / (c_{i+1} - c_i)^2``; the weights minimise ``J = sum_t (f_target - f)^2`` (ridge-regularised linear
  least squares). The paper prints ``s`` in the denominator too, where it would cancel the numerator's; it is left
  out here, as in Pastor (2009), so that f vanishes with s and the system converges to g.
* ``"linear"``: the ROS ``dmp`` package the paper's code used (``LinearApprox``): ``f_target / s`` tabulated over the
  normalised time ``t / tau`` and interpolated piecewise-linearly, ``f = s * table(t / tau)``.

Generation integrates the system with semi-implicit Euler at ``integration_dt`` from any start to any goal, and runs
until ``t >= tau`` and ``|x - g| < goal_tolerance`` (at most ``max_duration_factor * tau``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Iterator

import numpy as np

from sim.config import DMPConfig


@dataclass(frozen=True)
class Rollout:
    """A generated trajectory: ``positions[k]`` is the position at ``times[k]`` (seconds from the start)."""

    times: np.ndarray
    positions: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.times[-1])


class DMP:
    """A learned multi-dimensional primitive. Build one with ``DMP.learn(demo, dt, config)``."""

    def __init__(self, config: DMPConfig, tau_demo: float, table: np.ndarray) -> None:
        self.config = config
        self.tau_demo = tau_demo
        self._table = table  # rbf: (n_basis, dims) weights; linear: (n_samples, dims) values of f_target / s
        self._forcings: dict[tuple[float, float, int, int], np.ndarray] = {}  # f(s) of a rollout's block of phases

    @property
    def dims(self) -> int:
        return self._table.shape[1]

    @classmethod
    def learn(cls, demo: np.ndarray, dt: float, config: DMPConfig = DMPConfig()) -> DMP:
        """Fit the forcing term to a demonstration ``demo`` of shape (samples, dims) sampled every ``dt`` seconds."""
        demo = np.asarray(demo, dtype=float)
        if demo.ndim != 2 or demo.shape[0] < 3:
            raise ValueError(f"a demonstration needs at least 3 samples of shape (samples, dims), got {demo.shape}")
        tau = dt * (demo.shape[0] - 1)
        times = dt * np.arange(demo.shape[0])
        phase = np.exp(-config.phase_decay * times / tau)
        x0, goal = demo[0], demo[-1]
        velocity = np.gradient(demo, dt, axis=0)
        acceleration = np.gradient(velocity, dt, axis=0)
        f_target = (
            (tau**2 * acceleration + config.damping * tau * velocity) / config.stiffness
            - (goal - demo)
            + (goal - x0) * phase[:, None]
        )
        if config.forcing == "linear":
            return cls(config, tau, f_target / phase[:, None])
        design = phase[:, None] * _normalised_basis(phase, config)
        gram = design.T @ design + config.ridge * np.eye(design.shape[1])
        weights = np.linalg.solve(gram, design.T @ f_target)
        return cls(config, tau, weights)

    def forcing(self, phase: np.ndarray) -> np.ndarray:
        """f(s) for an array of phases, shape (len(phase), dims)."""
        if self.config.forcing == "linear":
            normalised_time = np.clip(-np.log(phase) / self.config.phase_decay, 0.0, 1.0)
            grid = np.linspace(0.0, 1.0, self._table.shape[0])
            values = np.stack([np.interp(normalised_time, grid, column) for column in self._table.T], axis=1)
        else:
            values = _normalised_basis(phase, self.config) @ self._table
        return phase[:, None] * values

    def rollout(self, start: np.ndarray, goal: np.ndarray, tau: float | None = None, dt: float = 0.01) -> Rollout:
        """Generate from ``start`` (at rest) to ``goal``; ``tau`` defaults to ``tau_factor * tau_demo``.

        Positions are returned every ``dt`` seconds (a multiple of ``integration_dt``), last sample included.
        """
        cfg = self.config
        tau = cfg.tau_factor * self.tau_demo if tau is None else tau
        start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        if start.shape != (self.dims,) or goal.shape != (self.dims,):
            raise ValueError(f"start and goal must have shape ({self.dims},), got {start.shape} and {goal.shape}")
        h = cfg.integration_dt
        every = max(1, round(dt / h))
        max_steps = int(np.ceil(cfg.max_duration_factor * tau / h))
        tau_steps = int(np.ceil(tau / h))
        phase = np.exp(-cfg.phase_decay * h * np.arange(max_steps + 1) / tau)
        # The integration in Python floats, one dimension at a time: the same IEEE operations in the same order as
        # NumPy's on the (dims,) vectors (bit for bit; tests/sim/test_sim_dmp.py), without a NumPy call per step.
        # Step k adds the drive of row k - 1, everything that does not depend on the state: K (g - (g - x0) s + f(s)).
        # A rollout usually ends soon after tau, a third of the horizon: the rows are made a block at a time.
        rows = self._drive_rows(phase[:max_steps], start, goal, tau_steps + _SETTLE_ROWS, (tau, h))
        if self.dims == 3:
            positions, times = _integrate3(rows, start.tolist(), goal, tau, h, every, tau_steps, cfg)
            return Rollout(times=np.asarray(times), positions=np.asarray(positions))
        stiffness, damping, tolerance = cfg.stiffness, cfg.damping, cfg.goal_tolerance
        x, v, g = start.tolist(), [0.0] * self.dims, goal.tolist()
        positions, times = [list(x)], [0.0]
        for step, row in enumerate(rows, start=1):
            v = [vi + h * (di - stiffness * xi - damping * vi) / tau for vi, di, xi in zip(v, row, x)]
            x = [xi + h * vi / tau for xi, vi in zip(x, v)]
            done = step >= tau_steps and _within(x, g, goal, tolerance)
            if step % every == 0 or done:
                positions.append(x)
                times.append(step * h)
            if done:
                break
        return Rollout(times=np.asarray(times), positions=np.asarray(positions))


    def _drive_rows(self, phase: np.ndarray, start: np.ndarray, goal: np.ndarray, first: int, clock: tuple[float, float]) -> Iterator[tuple[float, ...]]:
        """The drive ``K (g - (g - x0) s + f(s))`` of each phase, as tuples of Python floats: ``first`` rows, then
        blocks of ``_BLOCK_ROWS`` as the integration asks for them. Each row's numbers do not depend on the block it
        is made in (the element-wise operations, the sums over a row's bases and the BLAS product of two or more
        rows round the same; a block is never one row, whose product is a matrix-vector one). The phases depend on
        ``clock`` (tau, integration step) only, so f(s) of each block is kept for the next rollout of the same tau."""
        stiffness, n = self.config.stiffness, len(phase)
        begin = 0
        while begin < n:
            end = min(n, begin + (first if begin == 0 else _BLOCK_ROWS))
            if n - end == 1:
                end = n
            block = phase[begin:end]
            forcing = self._forcings.get((*clock, begin, end))
            if forcing is None:
                forcing = self._forcings[(*clock, begin, end)] = self.forcing(block)
            drive = stiffness * (goal - np.outer(block, goal - start) + forcing)
            # (rows made one at a time from the columns: a list per row would wake the garbage collector)
            yield from zip(*drive.T.tolist())
            begin = end


_SETTLE_ROWS = 1500
"""Rows past tau in the first block: most rollouts are within the goal tolerance by then."""
_BLOCK_ROWS = 4000


def _integrate3(rows: Iterable[tuple[float, ...]], x: list[float], goal: np.ndarray, tau: float, h: float, every: int, tau_steps: int, cfg: DMPConfig) -> tuple[list, list]:
    """``rollout``'s loop for three dimensions with one float per variable: the same operations in the same order."""
    stiffness, damping, tolerance = cfg.stiffness, cfg.damping, cfg.goal_tolerance
    x0, x1, x2 = x
    g0, g1, g2 = goal.tolist()
    v0 = v1 = v2 = 0.0
    bound = tolerance * tolerance
    positions, times = [[x0, x1, x2]], [0.0]
    for step, (d0, d1, d2) in enumerate(rows, start=1):
        v0 = v0 + h * (d0 - stiffness * x0 - damping * v0) / tau
        v1 = v1 + h * (d1 - stiffness * x1 - damping * v1) / tau
        v2 = v2 + h * (d2 - stiffness * x2 - damping * v2) / tau
        x0 = x0 + h * v0 / tau
        x1 = x1 + h * v1 / tau
        x2 = x2 + h * v2 / tau
        done = False
        if step >= tau_steps:  # ``_within``, inlined: 0 + a + b + c, as its sum
            squared = (x0 - g0) * (x0 - g0) + (x1 - g1) * (x1 - g1) + (x2 - g2) * (x2 - g2)
            if abs(squared - bound) > 1e-9 * bound:
                done = squared < bound
            else:
                done = float(np.linalg.norm(np.asarray([x0, x1, x2]) - goal)) < tolerance
        if step % every == 0 or done:
            positions.append([x0, x1, x2])
            times.append(step * h)
        if done:
            break
    return positions, times


def _within(x: list[float], g: list[float], goal: np.ndarray, tolerance: float) -> bool:
    """``|x - g| < tolerance`` decided as ``np.linalg.norm`` decides it: in Python floats when the squared distance is
    clearly on one side (a relative margin of 1e-9, far above the rounding of either sum), else by NumPy itself."""
    squared, bound = sum((xi - gi) * (xi - gi) for xi, gi in zip(x, g)), tolerance * tolerance
    if abs(squared - bound) > 1e-9 * bound:
        return squared < bound
    return float(np.linalg.norm(np.asarray(x) - goal)) < tolerance


def _normalised_basis(phase: np.ndarray, config: DMPConfig) -> np.ndarray:
    """psi_i(s) / sum_j psi_j(s), shape (len(phase), n_basis)."""
    n = config.n_basis
    centres = np.exp(-config.phase_decay * np.linspace(0.0, 1.0, n))
    gaps = np.abs(np.diff(centres))
    widths = 1.0 / np.append(gaps, gaps[-1]) ** 2
    activations = np.exp(-widths * (phase[:, None] - centres) ** 2)
    return activations / activations.sum(axis=1, keepdims=True)
