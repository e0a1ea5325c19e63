"""Forward and inverse models of one goal: small torch MLPs trained online (the paper's appendix "Neural networks
training" and its ``affordances/scripts/skills_direction.py``).

* forward model ``[ee_x, ee_y, object_x, object_y] -> goal / 100`` (4 -> 6 -> 1): which direction a push sends the
  object; inverse model ``[goal / 100, object_x, object_y] -> [ee_x, ee_y]`` (3 -> 4 -> 2): where to push to reach a
  goal. Inputs are in the order of the paper's code (``getTensors``). Tanh hidden layers, linear output; the text
  has one hidden layer, the code two (``hidden_layers``).
* positions are min-max scaled, ``x' = (x - 0.18) / 0.49`` and ``y' = (y + 0.35) / 0.7`` (not clipped);
* every model pair starts from the same weights: the torch generator is seeded with 12 before the inverse and then
  the forward model are built, as the code's ``torch.manual_seed(12)`` (inside ``fork_rng``, so the process-wide
  generator is left untouched);
* a 20-sample FIFO memory; training on a new sample = the sample joins the memory, then, with a fresh Adam
  (lr 5e-3) per call and model, one step on the sample followed by one epoch of single-sample steps over the memory
  (inverse model first, then forward);
* error = ``tanh(MSE(forward(x), goal / 100))`` computed **before** training on the sample. Optionally (the code's
  behaviour, on by default) a brand-new model's first error below 0.15 is raised by 0.4.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import torch
from torch import nn

from sim.config import ModelConfig

torch.set_num_threads(1)


@dataclass(frozen=True)
class Sample:
    """One outcome: the object's position before the action, the end effector's final position, the goal reached."""

    object_xy: tuple[float, float]
    ee_xy: tuple[float, float]
    goal: float
    """Goal axis position (0..100) of the observed push direction."""


@dataclass(frozen=True)
class Errors:
    forward: float
    inverse: float


def mlp(n_in: int, n_hidden: int, n_out: int, hidden_layers: int) -> nn.Sequential:
    """``Linear -> Tanh`` repeated ``hidden_layers`` times, then a linear output layer."""
    layers: list[nn.Module] = []
    width = n_in
    for _ in range(hidden_layers):
        layers += [nn.Linear(width, n_hidden), nn.Tanh()]
        width = n_hidden
    layers.append(nn.Linear(width, n_out))
    return nn.Sequential(*layers)


class GoalModels:
    """The forward/inverse pair and training memory of one goal."""

    def __init__(self, config: ModelConfig = ModelConfig(), seed: int | None = None) -> None:
        """``seed``: the torch seed of the initial weights (default ``config.init_seed``)."""
        self.config = config
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(config.init_seed if seed is None else seed)
            self.inverse = mlp(3, config.inverse_hidden, 2, config.hidden_layers)
            self.forward = mlp(4, config.forward_hidden, 1, config.hidden_layers)
        self.memory: deque[tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]] = deque(
            maxlen=config.memory_size
        )

    def _scale(self, xy: tuple[float, float]) -> list[float]:
        (x_lo, x_hi), (y_lo, y_hi) = self.config.x_range, self.config.y_range
        return [(xy[0] - x_lo) / (x_hi - x_lo), (xy[1] - y_lo) / (y_hi - y_lo)]

    def _tensors(self, sample: Sample) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """(forward input, forward target, inverse input, inverse target)."""
        goal = sample.goal / 100.0
        ee, obj = self._scale(sample.ee_xy), self._scale(sample.object_xy)
        return (
            torch.tensor(ee + obj, dtype=torch.float32),
            torch.tensor([goal], dtype=torch.float32),
            torch.tensor([goal] + obj, dtype=torch.float32),
            torch.tensor(ee, dtype=torch.float32),
        )

    def errors(self, sample: Sample) -> Errors:
        """tanh of each model's MSE on ``sample`` (no training)."""
        fwd_in, fwd_target, inv_in, inv_target = self._tensors(sample)
        with torch.no_grad():
            forward = nn.functional.mse_loss(self.forward(fwd_in), fwd_target).item()
            inverse = nn.functional.mse_loss(self.inverse(inv_in), inv_target).item()
        return Errors(forward=math.tanh(forward), inverse=math.tanh(inverse))

    def learn(self, sample: Sample) -> Errors:
        """Error of the models on ``sample`` before training, then train on it (see the module docstring)."""
        brand_new = len(self.memory) == 0
        before = self.errors(sample)
        cfg = self.config
        if brand_new and cfg.boost_low_first_error and before.forward < cfg.low_error_threshold:
            before = Errors(forward=before.forward + cfg.low_error_boost, inverse=before.inverse)
        tensors = self._tensors(sample)
        self.memory.append(tensors)
        self._train(self.inverse, tensors[2], tensors[3], [(t[2], t[3]) for t in self.memory])
        self._train(self.forward, tensors[0], tensors[1], [(t[0], t[1]) for t in self.memory])
        return before

    def _train(
        self,
        model: nn.Module,
        newest_input: torch.Tensor,
        newest_target: torch.Tensor,
        memory: list[tuple[torch.Tensor, torch.Tensor]],
    ) -> None:
        optimiser = torch.optim.Adam(model.parameters(), lr=self.config.learning_rate)
        for inputs, target in [(newest_input, newest_target), *memory]:
            optimiser.zero_grad()
            nn.functional.mse_loss(model(inputs), target).backward()
            optimiser.step()


def warm_up() -> None:
    """Train a throwaway pair once. The first optimiser step of a process imports about 800 torch modules
    (0.8 s measured here); a world calls this when it starts, so that cost is not paid inside its first action."""
    GoalModels().learn(Sample((0.4, 0.0), (0.45, 0.05), 30.0))
