"""Forward/inverse models: shapes, identical initialisation, error before training, learning, memory."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from sim.config import ModelConfig
from sim.models import GoalModels, Sample

NO_BOOST = ModelConfig(boost_low_first_error=False)


def consistent_samples(n: int, seed: int = 0) -> list[Sample]:
    """Pushes of one goal (around 87.5, far from what the fresh forward model predicts) whose outcome depends
    smoothly on where the end effector ends relative to the object."""
    rng = np.random.default_rng(seed)
    samples = []
    for _ in range(n):
        obj = (float(rng.uniform(0.35, 0.5)), float(rng.uniform(-0.1, 0.1)))
        ee = (obj[0] + float(rng.uniform(0.0, 0.06)), obj[1] + float(rng.uniform(-0.03, 0.03)))
        goal = 87.5 + 150.0 * (ee[1] - obj[1])
        samples.append(Sample(object_xy=obj, ee_xy=ee, goal=goal))
    return samples


def layer_sizes(model: torch.nn.Sequential) -> list[tuple[int, int]]:
    return [(m.in_features, m.out_features) for m in model if isinstance(m, torch.nn.Linear)]


def test_shapes_follow_the_paper_text_by_default_and_its_code_on_request():
    text = GoalModels()
    assert layer_sizes(text.forward) == [(4, 6), (6, 1)]
    assert layer_sizes(text.inverse) == [(3, 4), (4, 2)]
    code = GoalModels(ModelConfig(hidden_layers=2))
    assert layer_sizes(code.forward) == [(4, 6), (6, 6), (6, 1)]
    assert layer_sizes(code.inverse) == [(3, 4), (4, 4), (4, 2)]
    assert isinstance(text.forward[1], torch.nn.Tanh) and isinstance(text.forward[-1], torch.nn.Linear)


def test_every_goal_starts_from_the_same_weights_without_touching_the_global_generator():
    torch.manual_seed(0)
    expected_next = torch.rand(3)
    torch.manual_seed(0)
    first = GoalModels()
    first.learn(consistent_samples(1)[0])  # a trained model must not affect the next one
    second = GoalModels()
    assert torch.equal(torch.rand(3), expected_next)
    fresh = GoalModels()
    for a, b in zip(second.forward.state_dict().values(), fresh.forward.state_dict().values()):
        assert torch.equal(a, b)
    for a, b in zip(second.inverse.state_dict().values(), fresh.inverse.state_dict().values()):
        assert torch.equal(a, b)
    with torch.random.fork_rng(devices=[]):  # the paper's code: manual_seed(12), then the inverse, then the forward
        torch.manual_seed(12)
        torch.nn.Linear(3, 4)
        torch.nn.Linear(4, 2)
        paper_first_forward_layer = torch.nn.Linear(4, 6)
    assert torch.equal(fresh.forward[0].weight, paper_first_forward_layer.weight)


def test_error_is_tanh_of_the_mse_computed_before_training():
    models = GoalModels(NO_BOOST)
    sample = consistent_samples(1)[0]
    scaled = [(sample.ee_xy[0] - 0.18) / 0.49, (sample.ee_xy[1] + 0.35) / 0.7,
              (sample.object_xy[0] - 0.18) / 0.49, (sample.object_xy[1] + 0.35) / 0.7]
    with torch.no_grad():
        prediction = models.forward(torch.tensor(scaled)).item()
    expected = math.tanh((prediction - sample.goal / 100.0) ** 2)
    assert models.errors(sample).forward == pytest.approx(expected, rel=1e-5)
    assert models.learn(sample).forward == pytest.approx(expected, rel=1e-5)
    assert models.errors(sample).forward < expected  # the models did train on it


def test_a_brand_new_models_low_first_error_is_boosted_as_in_the_paper_code():
    sample = Sample(object_xy=(0.45, 0.0), ee_xy=(0.49, 0.0), goal=37.5)  # close to what a fresh model predicts
    raw = GoalModels(NO_BOOST).errors(sample).forward
    assert raw < 0.15
    boosted = GoalModels()
    assert boosted.learn(sample).forward == pytest.approx(raw + 0.4, rel=1e-5)
    second = boosted.errors(sample).forward
    assert boosted.learn(sample).forward == pytest.approx(second, rel=1e-5)  # only the first error


@pytest.mark.parametrize("hidden_layers", [1, 2])
def test_the_error_decreases_with_repeated_consistent_samples(hidden_layers):
    models = GoalModels(ModelConfig(boost_low_first_error=False, hidden_layers=hidden_layers))
    held_out = consistent_samples(20, seed=1)
    before = np.mean([models.errors(s).forward for s in held_out])
    errors = [models.learn(sample).forward for sample in consistent_samples(40)]
    after = np.mean([models.errors(s).forward for s in held_out])
    assert after < 0.05 * before
    assert np.mean(errors[-10:]) < 0.05 * errors[0]


def test_the_memory_is_a_20_sample_fifo():
    models = GoalModels()
    samples = consistent_samples(25)
    for sample in samples:
        models.learn(sample)
    assert len(models.memory) == 20
    oldest_goal = models.memory[0][1].item()
    assert oldest_goal == pytest.approx(samples[5].goal / 100.0, rel=1e-6)
