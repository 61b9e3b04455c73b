"""Online LGA and goal babbling on a body and a reward of your own: a 5-joint planar arm that
learns, from a scalar reward alone, what the goal is and how to reach it.

Everything problem-specific is written here in NumPy; only the learners come from lga_cpp:

* the body: ``hand(q)``, the forward kinematics of a planar arm with 5 joints of length 0.2;
* the world: a light ``o`` that moves on straight paths between random points of a box in front of
  the arm (taller than wide);
* the reward: the peak brightness of a blurred image holding two lights, the stimulus and one on
  the hand, halved: 0.5 when they are far apart, 1.0 when the hand is on the stimulus. Nothing
  tells the learner where the stimulus is or which way to move;
* the context: c = (o; ε), the stimulus position and two dimensions of noise that carry nothing.

The loop is the paper's (Sec. V), the one ``lga_cpp.ReachingExperiment`` runs in C++ for the 3-joint
arm and its saliency reward:

    x̂*_t = ĥ(c_t)                          OnlineLGA.goal        the latent goal detected in c_t
    a_t  = clip(g(x̂*_t) + E_t(x̂*_t))       GoalBabbling.action   explore around the inverse model
    r_t  = reward(a_t, o_t)                 yours
    OnlineLGA.update(c_t, a_t, r_t)          r̂ = −‖ĥ(c) − f̂(a)‖² + ê_c(c) + ê_a(a) + k
    GoalBabbling.train(f̂(a_t), f̂(a_{t−1}), x̂*_t, x̂*_{t−1}, a_t, a_{t−1})
                                             g learns the action that reaches the outcome f̂(a_t)

and after every epoch the last samples are replayed through the LGA update (consolidation).
The noise-free reach is g(ĥ(c)) (``GoalBabbling.inverse``). ``run(samples=...)`` returns, per epoch,
how well the learned goal ĥ(c) explains the true stimulus position and how far the noise-free reach
lands from it.

Run it:  PYTHONPATH=python python examples/five_joint_arm.py --samples 40000
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

from lga_cpp import GoalBabbling, OnlineLGA

# ---------------------------------------------------------------- the body: a 5-joint planar arm

LENGTHS = np.full(5, 0.2)  # segment lengths: the hand reaches radii up to 1
LOWER = np.array([-np.pi, -np.pi / 2, -np.pi / 2, -np.pi / 2, -np.pi / 2])  # joint limits
UPPER = -LOWER
HOME = np.array([-1.2, 0.6, 0.6, 0.6, 0.6])  # a curled posture, hand at (0.68, 0): g starts here


def hand(q: np.ndarray) -> np.ndarray:
    """Hand position of posture(s) q, (5,) -> (2,) or (N, 5) -> (N, 2): segment k has the absolute
    angle q_1 + ... + q_k."""
    theta = np.cumsum(q, axis=-1)
    return np.stack([(LENGTHS * np.cos(theta)).sum(-1), (LENGTHS * np.sin(theta)).sum(-1)], axis=-1)


# ---------------------------------------------------------------- the world: a moving light

BOX_LOW, BOX_HIGH = np.array([0.3, -0.6]), np.array([0.8, 0.6])  # the stimulus region
SPEED = 0.02  # path length per step


class Stimulus:
    """A light moving at constant speed on straight paths between random points of the box."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.position = rng.uniform(BOX_LOW, BOX_HIGH)
        self.target = rng.uniform(BOX_LOW, BOX_HIGH)

    def step(self) -> np.ndarray:
        d = self.target - self.position
        dist = float(np.hypot(*d))
        if dist <= SPEED:
            self.position = self.target
            self.target = self.rng.uniform(BOX_LOW, BOX_HIGH)
        else:
            self.position = self.position + SPEED * d / dist
        return self.position.copy()


# ---------------------------------------------------------------- the reward: a salient stimulus

BLUR = 0.2  # width of the blur of the "camera" (world units)


def reward(q: np.ndarray, o: np.ndarray) -> float:
    """Half the peak of the blurred image of two unit lights at the hand and at o: in [0.5, 1].
    The peak of a sum of two equal isotropic Gaussians lies on the segment between their centres,
    so 33 points along it give it to within 10⁻³."""
    x = hand(q)
    p = x + np.linspace(0.0, 1.0, 33)[:, None] * (o - x)
    g = np.exp(-((p - x) ** 2).sum(1) / (2 * BLUR**2)) + np.exp(-((p - o) ** 2).sum(1) / (2 * BLUR**2))
    return 0.5 * float(g.max())


# ---------------------------------------------------------------- the loop


@dataclass
class EpochReport:
    epoch: int
    goal_nrmse: float  # affine fit ĥ(c) -> o: NRMSE (0 = the goal encodes the stimulus position)
    reach_error: float  # mean ‖hand(g(ĥ(c))) − o‖ of the noise-free reach
    reward: float  # mean reward of the executed (exploratory) actions


def _affine_nrmse(X: np.ndarray, Y: np.ndarray) -> float:
    """NRMSE of the least-squares affine map X -> Y, relative to Y's spread."""
    A = np.column_stack([X, np.ones(len(X))])
    coef, *_ = np.linalg.lstsq(A, Y, rcond=None)
    return float(np.sqrt(((A @ coef - Y) ** 2).sum(1).mean() / ((Y - Y.mean(0)) ** 2).sum(1).mean()))


def run(samples: int = 40_000, epoch: int = 1000, replay: int = 5000, passes: int = 3, seed: int = 0):
    """Learn for ``samples`` steps; after every ``epoch`` steps replay the last ``replay`` samples
    ``passes`` times and report the epoch. Returns the list of :class:`EpochReport`."""
    if samples < epoch or epoch < 2 or replay < 1 or passes < 0:
        raise ValueError(
            f"need samples >= epoch >= 2, replay >= 1, passes >= 0; got samples={samples}, "
            f"epoch={epoch}, replay={replay}, passes={passes}"
        )
    rng = np.random.default_rng(seed)
    noise_dims = 2
    lga = OnlineLGA(context_dim=2 + noise_dims, action_dim=5, latent_dim=2, seed=seed)
    gb = GoalBabbling(latent_dim=2, action_dim=5, home=HOME, lower=LOWER, upper=UPPER, seed=seed + 1)
    stimulus = Stimulus(rng)
    C, A, R = np.zeros((samples, 2 + noise_dims)), np.zeros((samples, 5)), np.zeros(samples)
    O = np.zeros((samples, 2))
    reports = []
    a_prev = goal_prev = None
    for t in range(samples):
        o = stimulus.step()
        c = np.concatenate([o, rng.normal(0.0, 0.5, noise_dims)])  # c_t = (o_t; ε_t)
        goal = lga.goal(c)  # x̂*_t = ĥ(c_t)
        a = gb.action(goal)  # a_t = clip(g(x̂*_t) + E_t(x̂*_t))
        r = reward(a, o)
        lga.update(c, a, r)
        if a_prev is not None:  # g learns (f̂(a_t), a_t), weighted by direction and efficiency
            gb.train(lga.outcome(a), lga.outcome(a_prev), goal, goal_prev, a, a_prev)
        C[t], A[t], R[t], O[t] = c, a, r, o
        a_prev, goal_prev = a, goal
        if (t + 1) % epoch == 0:
            lo = max(0, t + 1 - replay)
            if passes:  # consolidation: the last samples through the LGA update again
                lga.replay(C[lo : t + 1], A[lo : t + 1], R[lo : t + 1], passes=passes, seed=seed + t)
            span = slice(t + 1 - epoch, t + 1)
            goals = lga.goals(C[span])
            reach = hand(gb.inverse(goals))  # the noise-free reach g(ĥ(c))
            reports.append(
                EpochReport(
                    epoch=(t + 1) // epoch,
                    goal_nrmse=_affine_nrmse(goals, O[span]),
                    reach_error=float(np.hypot(*(reach - O[span]).T).mean()),
                    reward=float(R[span].mean()),
                )
            )
    return reports


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=40_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    for rep in run(args.samples, seed=args.seed):
        print(
            f"epoch {rep.epoch:3d}  goal NRMSE {rep.goal_nrmse:.3f}  reach error {rep.reach_error:.3f}  "
            f"mean reward {rep.reward:.3f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
