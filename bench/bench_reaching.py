"""Cost of the reaching experiment's closed loop (lga_cpp.ReachingExperiment) and the projected wall
time of the paper's run (5 trials x 10^6 samples with consolidation on 2 cores).

After --warmup epochs of the paper's configuration (realistic model populations), it measures the
CPU time (time.process_time: the machine is shared, wall time would measure the neighbours) of
  * one C++ epoch: 1,000 online samples (context, goal, action, render + saliency reward, LGA
    update, goal-babbling step) + the consolidation (10,000 samples x 10 passes = 100,000 updates);
and, as peers in the same run on copies of the same learners:
  * the same 1,000 online samples driven from Python, one call per step into the same C++ parts
    (OnlineLGA, GoalBabbling, SaliencyReward, ObjectMotion, PlanarArm);
  * the consolidation done from Python with OnlineLGA.update_many on the same replay data.
Prints us/sample, us/replay update, the ratios, and the projection (1,000 epochs per trial at the
measured s/epoch, 5 trials on 2 cores; the cost per epoch grows with the model counts, so the
projection at a small --warmup underestimates).
Usage: python3 bench/bench_reaching.py [--warmup 20] [--seed 0]
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np

import lga_cpp
from lga_cpp.reaching.config import ReachingConfig, make_params


def python_online(exp_like, lga, gb, n, seed):
    """n online samples driven from Python (one C++ call per step)."""
    arm = lga_cpp.PlanarArm()
    sal = lga_cpp.SaliencyReward()
    obj = lga_cpp.ObjectMotion(seed=seed)
    rng = np.random.default_rng(seed)
    x_prev = np.array(exp_like["x_prev"])
    a_prev = np.array(exp_like["a_prev"])
    g_prev = lga.goal(np.r_[obj.position, x_prev, 0.0, 0.0])
    for _ in range(n):
        o = obj.step()
        c = np.r_[o, x_prev, rng.normal(0.0, 0.5, 2)]
        goal = lga.goal(c)
        a = gb.action(goal)
        r = sal.reward(a, o)
        x = arm.hand(a)
        a0 = gb.inverse(goal)
        arm.hand_contact(a0, o)
        arm.arm_contact(a0, o)
        lga.update(c, a, r)
        gb.train(lga.outcome(a), lga.outcome(a_prev), goal, g_prev, a, a_prev)
        x_prev, a_prev, g_prev = x, a, goal


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cfg = ReachingConfig()
    exp = lga_cpp.ReachingExperiment(make_params(cfg), args.seed)
    recs = []
    t_first = None
    for k in range(args.warmup):
        t = time.process_time()
        recs.append(exp.run_epoch())
        if k == 0:
            t_first = time.process_time() - t
        recs = recs[-10:]
    counts = exp.model_counts()
    # C++ epoch (online + consolidation)
    lga0, gb0 = exp.lga, exp.babbling
    t = time.process_time()
    exp.run_epoch()
    t_epoch = time.process_time() - t
    # Peer 1: the online samples from Python on copies of the learners.
    lga, gb = copy.copy(lga0), copy.copy(gb0)
    state = {"x_prev": recs[-1]["hand"][-1], "a_prev": recs[-1]["action"][-1]}
    n = 1000
    t = time.process_time()
    python_online(state, lga, gb, n, args.seed)
    t_py_online = time.process_time() - t
    # C++ online part alone: an experiment without consolidation from the same kind of state is not
    # available, so time a copy of the C++ online step through the record: epoch minus replay.
    # Peer 2: consolidation through OnlineLGA.update_many on the same 10,000 samples, 10 passes.
    C = np.concatenate([r["context"] for r in recs])
    A = np.concatenate([r["action"] for r in recs])
    R = np.concatenate([r["reward"] for r in recs])
    lga = copy.copy(lga0)
    rng = np.random.default_rng(0)
    t = time.process_time()
    for _ in range(cfg.replay_passes):
        idx = rng.permutation(len(R))
        lga.update_many(C[idx], A[idx], R[idx])
    t_py_replay = time.process_time() - t
    n_replay = cfg.replay_passes * len(R)
    # Separate the C++ epoch into its online and replay parts using the replay peer's per-update
    # cost (both are the same C++ OnlineLGA::update).
    us_replay = t_py_replay / n_replay * 1e6
    t_cpp_online = max(t_epoch - us_replay * 1e-6 * n_replay, 1e-9)
    print(f"after {args.warmup} epochs: models {counts}")
    print(f"C++ epoch (1,000 samples + {n_replay:,} replay updates): {t_epoch:.3f} s CPU (first epoch {t_first:.3f} s)")
    print(f"  replay update (OnlineLGA.update_many peer):  {us_replay:8.2f} us/update")
    print(f"  C++ online sample (epoch minus replay):       {t_cpp_online / n * 1e6:8.2f} us/sample")
    print(f"  Python-driven online sample (peer):           {t_py_online / n * 1e6:8.2f} us/sample")
    print(f"  ratio Python-driven / C++ loop per sample:    {t_py_online / t_cpp_online:8.2f}x")
    print(f"  ratio C++ epoch / (Python online + update_many replay): {t_epoch / (t_py_online + t_py_replay):.2f}")
    proj = 1000 * t_epoch * 5 / 2
    print(
        f"projection, 5 x 10^6 samples on 2 cores at this s/epoch: {proj / 60:.1f} min "
        f"(target <= 15 min; grows with the model counts)"
    )


if __name__ == "__main__":
    main()
