"""Where LGA's edge over BLR-SVD comes from: the user propensity of the simulator (a question of the
news-recommendation results, not a speed benchmark; docs/design/recommender.md §2).

A context-only click term prop(x) has no place in the bilinear model r = ψcᵀBψa except in every column
of B (B += w1ᵀ), where it is the leading direction of B's SVD but cannot change any argmax over
articles; the quadratic model keeps it in Kcc, which LGA's decomposition of Kca does not see. For
every seed and for the simulator with its default propensity and with user_propensity = 0, this
simulates a day, fits LGA (ranking gauge) and BLR-SVD on the first 2/3 of the time-ordered log and
reports, for n = 1, 2, 5, the expected nCTR of the greedy policy from the sidecar's true click
probabilities (noise-free: Σ p(chosen) / Σ mean_pool p) on the fit part (in-sample) and on the last
third (held-out), with the oracle's, then the mean over the seeds.
Usage: PYTHONPATH=python python3 studies/propensity_mechanism.py [--events 200000] [--seeds 0,1,2]
       [--propensities 0.6,0] [--out /tmp/propensity]
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))

from lga_cpp.recommend import RecommenderMethods, model_recommend_many, oracle_policy, split_log
from lga_cpp.recommend.evaluation import expected_nctr
from lga_cpp.recommend.log import read_log
from lga_cpp.recommend.simulator import SimulatorConfig, log_probabilities, simulate_r6b

NS = [1, 2, 5]


def one_day(events: int, seed: int, propensity: float, out: str) -> dict:
    """{(protocol, method, n): expected nCTR} and the oracle's, for one simulated day."""
    path = os.path.join(out, f"day_seed{seed}_prop{propensity:g}_{events}.txt.gz")
    truth = simulate_r6b(path, events, seed=seed, config=SimulatorConfig(user_propensity=propensity))
    log = read_log(path)
    prob = log_probabilities(truth, log)
    fit_log, eval_log = split_log(log, "held-out")
    model = RecommenderMethods(n_components=NS, methods=("lga", "blr-svd"), gauges=("ranking",), random_state=seed)
    model.fit(fit_log)
    items = sorted(model.policies_.items(), key=lambda kv: (kv[0][0], kv[0][3]))
    res = {}
    for protocol, part in (("in-sample", fit_log), ("held-out", eval_log)):
        P = prob(part)
        chosen = model_recommend_many([p for _, p in items], part.pool_indptr, part.pool_indices, part.contexts)
        for k, (key, _) in enumerate(items):
            res[(protocol, key[0], key[3])] = expected_nctr(P, chosen[k], part.pool_indptr, part.pool_indices)
        res[(protocol, "oracle", 0)] = expected_nctr(P, oracle_policy(part, prob), part.pool_indptr, part.pool_indices)
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--events", type=int, default=200_000)
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--propensities", default="0.45,0")
    ap.add_argument("--out", default="/tmp/propensity")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    for prop in [float(p) for p in args.propensities.split(",")]:
        runs = [one_day(args.events, s, prop, args.out) for s in seeds]
        print(f"user_propensity = {prop:g}: expected nCTR (truth), mean of seeds {seeds}, {args.events} events")
        for protocol in ("in-sample", "held-out"):
            oracle = np.mean([r[(protocol, "oracle", 0)] for r in runs])
            cells = []
            for n in NS:
                lga = [r[(protocol, "lga", n)] for r in runs]
                blr = [r[(protocol, "blr-svd", n)] for r in runs]
                d = np.subtract(lga, blr)
                cells.append(
                    f"n={n}: LGA {np.mean(lga):.3f} / BLR-SVD {np.mean(blr):.3f} (diff {d.mean():+.3f}, "
                    f"per seed {' '.join(f'{x:+.3f}' for x in d)})"
                )
            print(f"  {protocol:<9} oracle {oracle:.3f}; " + "; ".join(cells))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
