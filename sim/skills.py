"""The learned goals: one DMP and one forward/inverse model pair per discovered goal (the paper's skills node,
``skills_direction.py``, together with the DMP learning of ``data_streaming.py``).

A goal is identified on the fields by its cell (goal axis position, object colour code). A perceived goal is
*known* when a learned goal lies within ``match_tolerance`` (3) cells on both axes; among several such goals the
nearest is taken. (The paper's ``goalObjectExist`` overwrote its result at every iteration, so only a match with the
*last* model counted; that bug is not reproduced.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.config import LearningConfig
from sim.dmp import DMP
from sim.models import GoalModels, Sample
from sim.perception import PerceivedGoal


@dataclass
class LearnedGoal:
    index: int
    """Index of the goal's DMP neuron (0..max_goals-1)."""
    object_name: str
    colour_code: float
    field_position: float
    angle: float
    dmp: DMP
    models: GoalModels


class SkillLibrary:
    def __init__(self, config: LearningConfig, run_seed: int = 0) -> None:
        self._config = config
        self._run_seed = run_seed
        self.goals: list[LearnedGoal] = []

    def _model_seed(self, index: int) -> int | None:
        """With ``models.init_per_run``, a torch seed of (run seed, goal index); else the config's seed."""
        if not self._config.models.init_per_run:
            return None
        return int(np.random.SeedSequence([self._run_seed, index]).generate_state(1)[0])

    @property
    def full(self) -> bool:
        return len(self.goals) >= self._config.max_goals

    def find(self, colour_code: float, field_position: float, tolerance: float | None = None) -> LearnedGoal | None:
        """The nearest learned goal within ``tolerance`` (default: the match tolerance) on both axes, if any."""
        tolerance = self._config.match_tolerance if tolerance is None else tolerance
        matches = [
            goal for goal in self.goals
            if abs(goal.colour_code - colour_code) < tolerance and abs(goal.field_position - field_position) < tolerance
        ]
        if not matches:
            return None
        return min(
            matches,
            key=lambda g: math.hypot(g.colour_code - colour_code, g.field_position - field_position),
        )

    def discover(
        self, perceived: PerceivedGoal, demo: np.ndarray, demo_dt: float, ee_xy: tuple[float, float]
    ) -> tuple[LearnedGoal, float]:
        """Learn a new goal from the push that produced it; returns the goal and its first forward-model error."""
        if self.full:
            raise RuntimeError(f"all {self._config.max_goals} goals are already learned")
        goal = LearnedGoal(
            index=len(self.goals),
            object_name=perceived.name,
            colour_code=perceived.colour_code,
            field_position=perceived.field_position,
            angle=perceived.angle,
            dmp=DMP.learn(demo, demo_dt, self._config.dmp),
            models=GoalModels(self._config.models, self._model_seed(len(self.goals))),
        )
        self.goals.append(goal)
        error = goal.models.learn(Sample(perceived.start_xy, ee_xy, perceived.field_position)).forward
        return goal, error

    @staticmethod
    def practise(goal: LearnedGoal, outcome: PerceivedGoal, ee_xy: tuple[float, float]) -> float:
        """Train ``goal``'s models on an exploitation outcome; returns the forward error before training."""
        return goal.models.learn(Sample(outcome.start_xy, ee_xy, outcome.field_position)).forward
