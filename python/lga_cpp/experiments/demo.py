"""The embedded default job: batch LGA end to end on generated data (paper Sec. III).

Generates a click-like log with a known low-rank context x action interaction, fits the quadratic
reward model r = phi^T K phi from sufficient statistics, decomposes K by Latent Goal Analysis for
every n up to the rank of Kca, and reports the singular values, the split of r_hat into the goal
term -||h(c) - f(a)||^2 and the cost terms e_c(c), e_a(a), and the self-check residuals.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.sparse as sp

from .result import ExperimentResult

CLI_ORDER = 90  # after the experiments in `lga --help`


@dataclass
class DemoConfig:
    """Size and structure of the generated problem (defaults run in about a second)."""

    n_events: int = 50_000
    n_features: int = 12  # binary user features besides the constant feature 1
    n_actions: int = 8  # one-hot articles
    true_rank: int = 3  # rank of the true context x action interaction
    feature_rate: float = 0.3  # probability of each binary feature being active
    noise: float = 0.1  # std of the Gaussian reward noise
    ridge: float = 0.0
    solver: str = "exact"
    gauge: str = "minimum-norm"
    seed: int = 0


@dataclass
class DemoResult(ExperimentResult):
    """The singular values of Kca, the fit of K and, per n, the cost split and the self-checks.
    ``write(out)``: demo.json."""

    json_name = "demo.json"
    json_indent = 2

    config: DemoConfig
    singular_values: list[float]
    fit_rmse: float
    rows: list[dict] = field(default_factory=list)  # one per n: cost split and self-checks
    timings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)

    def report(self) -> str:
        """The text ``lga demo`` prints."""
        return format_result(self)


def generate_log(config: DemoConfig, rng: np.random.Generator):
    """Contexts (CSR, constant feature in column 0), one-hot action indices and rewards."""
    n, p, m = config.n_events, config.n_features, config.n_actions
    active = rng.random((n, p)) < config.feature_rate
    dense = np.hstack([np.ones((n, 1)), active.astype(float)])
    contexts = sp.csr_matrix(dense)
    actions = rng.integers(0, m, size=n)
    # True reward: per-action bias + rank-r interaction + a context-only term.
    W = rng.normal(size=(p + 1, config.true_rank))
    V = rng.normal(size=(m, config.true_rank))
    bias = rng.normal(size=m)
    ctx = rng.normal(size=p + 1) * 0.3
    mean = (dense @ W * V[actions]).sum(axis=1) * 0.5 + bias[actions] + dense @ ctx
    rewards = mean + config.noise * rng.normal(size=n)
    return contexts, actions, rewards


def run_demo(config: DemoConfig | None = None, progress: bool = False) -> DemoResult:
    """Generate, fit K, decompose for n = 0..rank(Kca); returns the figures the CLI prints."""
    from .. import LatentGoalAnalysis, QuadraticRewardRegressor

    config = config or DemoConfig()
    rng = np.random.default_rng(config.seed)
    t0 = time.perf_counter()
    contexts, actions, rewards = generate_log(config, rng)
    t1 = time.perf_counter()
    reg = QuadraticRewardRegressor(solver=config.solver, ridge=config.ridge, gauge=config.gauge)
    reg.fit(contexts, actions, rewards, n_actions=config.n_actions)
    t2 = time.perf_counter()
    fitted = reg.predict(contexts, actions)
    fit_rmse = float(np.sqrt(np.mean((fitted - rewards) ** 2)))

    p = reg.n_context_features_
    probe_c = contexts[:2000]
    probe_a = np.eye(config.n_actions)[actions[:2000]]
    full = LatentGoalAnalysis(n_components=0).fit(reg.K_, p)
    sv = np.asarray(full.singular_values_)
    rank = int(full.rank_)  # numerical rank of Kca (σ_i > 1e-10·σ₁)
    result = DemoResult(config=config, singular_values=sv.tolist(), fit_rmse=fit_rmse)
    for n in range(rank + 1):
        lga = LatentGoalAnalysis(n_components=n).fit(reg.K_, p)
        split = lga.cost_split(probe_c, probe_a)
        r_hat = lga.reward(probe_c, probe_a)
        row = {
            "n": n,
            "goal_term_mean": float(np.mean(split["goal"])),
            "context_cost_mean": float(np.mean(split["context_cost"])),
            "action_cost_mean": float(np.mean(split["action_cost"])),
            "reward_mean": float(np.mean(r_hat)),
            "self_check": {k: float(v) for k, v in lga.self_check_.items()},
        }
        if n == rank:
            row["max_abs_diff_to_full_model"] = float(np.max(np.abs(r_hat - reg.predict(probe_c, actions[:2000]))))
        result.rows.append(row)
    t3 = time.perf_counter()
    result.timings = {"generate_s": t1 - t0, "fit_K_s": t2 - t1, "lga_all_n_s": t3 - t2}
    return result


def format_result(result: DemoResult) -> str:
    lines = [
        f"batch LGA demo: {result.config.n_events} events, {result.config.n_features + 1} context features, "
        f"{result.config.n_actions} actions (seed {result.config.seed})",
        f"fit RMSE of r = phi^T K phi: {result.fit_rmse:.4f} (reward noise {result.config.noise})",
        "singular values of Kca: " + " ".join(f"{s:.4g}" for s in result.singular_values),
        f"{'n':>3} {'-|h-f|^2':>10} {'e_c':>10} {'e_a':>10} {'r_hat':>10}  self-check residuals",
    ]
    for row in result.rows:
        checks = ", ".join(f"{k}={v:.2e}" for k, v in row["self_check"].items())
        lines.append(
            f"{row['n']:>3} {row['goal_term_mean']:>10.4f} {row['context_cost_mean']:>10.4f} "
            f"{row['action_cost_mean']:>10.4f} {row['reward_mean']:>10.4f}  {checks}"
        )
    last = result.rows[-1]
    if "max_abs_diff_to_full_model" in last:
        lines.append(f"n = rank: max |r_hat - phi^T K phi| = {last['max_abs_diff_to_full_model']:.2e}")
    t = result.timings
    lines.append(
        f"time: generate {t['generate_s']:.2f} s, fit K {t['fit_K_s']:.2f} s, LGA all n {t['lga_all_n_s']:.2f} s"
    )
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    config = DemoConfig(n_events=args.events, seed=args.seed, solver=args.solver, gauge=args.gauge)
    result = run_demo(config)
    print(result.report())
    if args.out:
        print(f"wrote {result.write(args.out)['results']}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="batch LGA end to end on generated data (singular values, cost split, self-checks)")
    d = DemoConfig()
    p.add_argument("--events", type=int, default=d.n_events, help="number of generated events")
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--solver", default=d.solver, choices=["exact", "paper"])
    p.add_argument("--gauge", default=d.gauge, choices=["minimum-norm", "ranking"])
    p.add_argument("--out", default="out/demo", help="directory for demo.json (default out/demo)")
    p.set_defaults(func=_run)
