"""examples/five_joint_arm.py: OnlineLGA and GoalBabbling on a user's own body (5 joints) and reward
(NumPy). A short run must learn a goal that encodes the stimulus position and a reach that closes
in on it."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "five_joint_arm.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("five_joint_arm", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look the module up by name
    spec.loader.exec_module(mod)
    yield mod
    del sys.modules[spec.name]


def test_the_body_and_the_reward(example):
    q = np.zeros(5)
    assert np.allclose(example.hand(q), [1.0, 0.0])  # stretched: the lengths add up
    assert np.allclose(example.hand(np.array([np.pi / 2, 0, 0, 0, 0])), [0.0, 1.0])
    home = example.hand(example.HOME)
    assert example.BOX_LOW[0] < home[0] < example.BOX_HIGH[0] and abs(home[1]) < 1e-12
    assert example.hand(np.stack([q, example.HOME])).shape == (2, 2)
    assert example.reward(example.HOME, home) == pytest.approx(1.0)  # hand on the stimulus
    assert example.reward(example.HOME, home + [0.0, 5.0]) == pytest.approx(0.5)  # far away
    near, far = (example.reward(example.HOME, home + [0.0, d]) for d in (0.1, 0.3))
    assert 1.0 > near > far > 0.5


def test_a_short_run_learns_the_goal_and_the_reach(example):
    # 20 epochs of 1,000 samples (seeds 0-5: the reach error falls from 0.28-0.31 to 0.14-0.20, the
    # goal NRMSE to 0.07-0.19); means over three epochs, since one epoch's object path is short.
    reports = example.run(samples=20_000, seed=0)
    assert [r.epoch for r in reports] == list(range(1, 21))
    goal = np.array([r.goal_nrmse for r in reports])
    reach = np.array([r.reach_error for r in reports])
    assert goal[-3:].mean() < min(0.3, 0.5 * goal[:3].mean()), goal
    assert reach[-3:].mean() < 0.75 * reach[:3].mean(), reach
    assert np.mean([r.reward for r in reports[-3:]]) > np.mean([r.reward for r in reports[:3]])


def test_bad_arguments_name_them(example):
    with pytest.raises(ValueError, match="samples=10, epoch=1000"):
        example.run(samples=10)
