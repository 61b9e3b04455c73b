"""``lga recommend``: the news-recommendation experiment of the paper (Sec. IV, Fig. 3).

With no arguments: simulate a quick seeded day of R6B-format events into the output directory, fit
every method for n = 0..N, evaluate nCTR (in-sample and held-out), write ``results.json`` and
``fig3_nctr.png`` and print a table. ``--data FILE...`` runs on real R6B files instead.
``run_recommend(config)`` returns a :class:`RecommendResult`; ``result.write(out)`` writes the files.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .result import ExperimentResult, jsonable, versions

CLI_ORDER = 10

__all__ = ["RecommendConfig", "RecommendResult", "add_parser", "run_recommend"]


@dataclass
class RecommendConfig:
    """Parameters of one run (the paper's values as defaults where it has them)."""

    data: list[str] | None = None  # R6B files; None: simulate
    events: int = 200_000  # simulated events (the paper's day 1: 1,607,525)
    components: int = 20  # N: n = 0..N
    protocols: Sequence[str] = ("in-sample", "held-out")
    fit_fraction: float = 2.0 / 3.0  # held-out: fit on this first part of the time-ordered log
    methods: Sequence[str] = ("lga", "lga-no-cost", "blr-svd", "pca-qr", "pca-blr")
    solvers: Sequence[str] = ("exact",)
    gauges: Sequence[str] = ("ranking", "minimum-norm")
    ridge: float | None = None
    seed: int = 0
    out: str = "out/recommend"
    scheduler: str | None = None  # dask scheduler address
    workers: int | None = None  # LocalCluster size
    n_shards: int | None = None  # statistics shards (default: 1, or 2 per worker with Dask)
    skip_malformed: bool = False
    plot: bool = True
    quiet: bool = False


@dataclass
class RecommendResult(ExperimentResult):
    """One run: the nCTR rows of every (method, gauge, solver, n) and protocol, the references, the
    ranks and skipped n of the fits, the data description and the timings."""

    config: RecommendConfig
    data: dict = field(default_factory=dict)  # the data source and its statistics
    # one per (method, gauge, solver, n) and protocol: {"method", "protocol", "gauge", "solver", "n", "nctr",
    # "ci_low", "ci_high"}
    rows: list = field(default_factory=list)
    references: dict = field(default_factory=dict)  # protocol -> {"random", "popularity", "oracle"}
    fits: dict = field(default_factory=dict)  # protocol -> {"ranks", "skipped"}
    timings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        config = self.config
        cfg = asdict(config)
        cfg["protocols"], cfg["methods"] = list(config.protocols), list(config.methods)
        cfg["solvers"], cfg["gauges"] = list(config.solvers), list(config.gauges)
        return {
            "experiment": "recommend",
            "config": cfg,
            "seed": config.seed,
            "data": self.data,
            "rows": self.rows,
            "references": self.references,
            "fits": self.fits,
            "timings": self.timings,
            "versions": versions(),
            "nctr_definition": "matched clicks / sum_t r_t/|A(t)|; 95% CI by the delta method",
        }

    def write(self, out=None, figures: bool | None = None) -> dict[str, Path]:
        """results.json and (with `figures`, default ``config.plot``) fig3_nctr.png into `out`
        (default ``config.out``)."""
        return super().write(self.config.out if out is None else out, self.config.plot if figures is None else figures)

    def write_figures(self, data: dict, out: Path) -> dict[str, Path]:
        from ..recommend.report import plot_nctr

        path = out / "fig3_nctr.png"
        plot_nctr(data, str(path))
        return {"figure": path}

    def report(self) -> str:
        """The nCTR table per protocol (what ``lga recommend`` prints)."""
        from ..recommend.report import format_table

        return format_table(self.to_dict())


def _validate(config: RecommendConfig) -> None:
    from ..recommend import _regression as reg
    from ..recommend.evaluation import check_protocol
    from ..recommend.methods import check_methods

    if not config.protocols:
        raise ValueError("protocols must name at least one protocol")
    for p in config.protocols:
        check_protocol(p)
    check_methods(config.methods)
    for s in config.solvers:
        reg.check_solver(s)
    for g in config.gauges:
        reg.check_gauge(g)
    if config.components < 0:
        raise ValueError(f"components must be >= 0, got {config.components}")
    if config.data is None and config.events < 10:
        raise ValueError(f"events must be >= 10, got {config.events}")


def _data_statistics(log) -> dict:
    X = log.contexts
    nnz = np.diff(X.indptr)
    shows = np.bincount(log.displayed, minlength=log.n_articles)
    clicks = np.bincount(log.displayed, weights=log.clicks, minlength=log.n_articles)
    ctr = clicks[shows > 0] / shows[shows > 0]
    return {
        "n_events": len(log),
        "n_articles": int(log.n_articles),
        "n_clicks": int(log.clicks.sum()),
        "ctr": float(log.clicks.mean()),
        "features_seen": int(np.count_nonzero(np.asarray(X.sum(axis=0)))),
        "mean_active_features": float(nnz.mean()),
        "anonymous_fraction": float(np.mean(nnz == 1)),
        "mean_pool_size": float(log.pool_sizes.mean()),
        "article_ctr_min": float(ctr.min()) if ctr.size else None,
        "article_ctr_max": float(ctr.max()) if ctr.size else None,
        "time_span_s": int(log.timestamps.max() - log.timestamps.min()) if len(log) else 0,
    }


def _load(config: RecommendConfig, progress):
    """(log, truth probabilities callable or None, data description)."""
    from ..recommend.log import read_log

    if config.data:
        t0 = time.perf_counter()
        log = read_log(config.data, skip_malformed=config.skip_malformed, progress=progress)
        return (
            log,
            None,
            {
                "source": "r6b",
                "files": [os.path.abspath(p) for p in config.data],
                "read_s": time.perf_counter() - t0,
                "n_malformed": int(getattr(log, "n_malformed", 0)),
            },
        )
    from ..recommend.simulator import log_probabilities, simulate_r6b

    os.makedirs(config.out, exist_ok=True)
    path = os.path.join(config.out, f"simulated_r6b_seed{config.seed}_{config.events}.txt.gz")
    t0 = time.perf_counter()
    truth = simulate_r6b(path, int(config.events), seed=int(config.seed))
    sim_path = path
    sim_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    log = read_log(sim_path, progress=progress)
    return (
        log,
        log_probabilities(truth, log),
        {
            "source": "simulated",
            "file": os.path.abspath(sim_path),
            "seed": config.seed,
            "events": config.events,
            "simulate_s": sim_s,
            "read_s": time.perf_counter() - t0,
            "n_malformed": 0,
        },
    )


def run_recommend(config: RecommendConfig | None = None) -> RecommendResult:
    """Run the experiment; returns the result (``result.write()`` writes ``<out>/results.json`` and
    the figure). A simulated log is written into ``config.out``."""
    from ..recommend import (
        RecommenderMethods,
        log_nctr,
        oracle_policy,
        random_policy,
        split_log,
    )
    from ..recommend.distributed import dask_client, methods_statistics
    from ..recommend.evaluation import log_nctr_many

    config = config or RecommendConfig()
    _validate(config)
    os.makedirs(config.out, exist_ok=True)
    t_start = time.perf_counter()
    say = (lambda *a: None) if config.quiet else (lambda *a: print(*a, file=sys.stderr))
    say(
        f"lga recommend: {'reading ' + str(len(config.data)) + ' file(s)' if config.data else f'simulating {config.events} events (seed {config.seed})'}"
    )
    log, prob_fn, data_info = _load(config, not config.quiet)
    result = RecommendResult(config=config, data={**data_info, **_data_statistics(log)}, timings={"load": data_info})
    with dask_client(config.scheduler, config.workers) as client:
        n_shards = config.n_shards or (2 * len(client.scheduler_info()["workers"]) if client is not None else 1)
        for protocol in config.protocols:
            fit_log, eval_log = split_log(log, protocol, config.fit_fraction)
            t0 = time.perf_counter()
            columns, statistics = methods_statistics(fit_log, config.methods, n_shards, client)
            t_stats = time.perf_counter() - t0
            model = RecommenderMethods(
                n_components=config.components,
                methods=tuple(config.methods),
                solvers=tuple(config.solvers),
                gauges=tuple(config.gauges),
                ridge=config.ridge,
                random_state=config.seed,
                progress=not config.quiet,
            )
            t0 = time.perf_counter()
            model.fit(fit_log, statistics=statistics, active_columns=columns)
            t_fit = time.perf_counter() - t0
            t0 = time.perf_counter()
            model.statistics_ = model.models_ = None  # G (1.25 GB for a full day) is not needed to evaluate
            items = sorted(model.policies_.items(), key=lambda kv: _key(kv[0]))
            # every policy in one shared C++ pass per chunk of visits (the choices of model_recommend
            # per policy), reduced to nCTR sums at once: no policies × visits matrix of choices
            scored = log_nctr_many([pol for _, pol in items] + [model.popularity_], eval_log)
            for ((method, gauge, solver, n), _pol), r in zip(items, scored):
                result.rows.append(
                    {
                        "method": method,
                        "protocol": protocol,
                        "gauge": gauge,
                        "solver": solver,
                        "n": int(n),
                        "nctr": r.nctr,
                        "ci_low": r.ci_low,
                        "ci_high": r.ci_high,
                    }
                )
            ref = {}
            ref["random"] = _ref(log_nctr(eval_log, random_policy(eval_log, config.seed)))
            ref["popularity"] = _ref(scored[-1])
            ref["oracle"] = _ref(log_nctr(eval_log, oracle_policy(eval_log, prob_fn))) if prob_fn else None
            result.references[protocol] = ref
            t_eval = time.perf_counter() - t0
            result.timings[protocol] = {
                "statistics_s": t_stats,
                "fit_s": t_fit,
                "evaluate_s": t_eval,
                "fit_detail_s": model.timings_,
                "n_fit_events": len(fit_log),
                "n_eval_events": len(eval_log),
                "n_shards": n_shards,
            }
            result.fits[protocol] = {
                "ranks": {f"{g},{s}": int(k) for (g, s), k in model.ranks_.items()},
                "skipped": [list(map(jsonable, s)) for s in model.skipped_],
            }
            say(f"  {protocol}: fit {t_fit + t_stats:.1f} s, evaluate {t_eval:.1f} s")
    result.timings["total_s"] = time.perf_counter() - t_start
    return result


def _ref(r) -> dict:
    return {"nctr": r.nctr, "ci_low": r.ci_low, "ci_high": r.ci_high}


def _key(k):
    method, gauge, solver, n = k
    return (method, gauge or "", solver or "", n)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "recommend", help="news recommendation (paper Sec. IV, Fig. 3): nCTR of LGA and baselines", description=__doc__
    )
    p.add_argument("--data", nargs="+", metavar="FILE", help="R6B files (plain or .gz); default: simulate a day")
    p.add_argument("--events", type=int, default=200_000, help="simulated events (default 200000; a full day 1607525)")
    p.add_argument("--components", type=int, default=20, help="N: evaluate n = 0..N (default 20)")
    p.add_argument("--protocol", choices=("in-sample", "held-out", "both"), default="both")
    p.add_argument("--fit-fraction", type=float, default=2.0 / 3.0, help="held-out: fitted part (default 2/3)")
    p.add_argument("--methods", nargs="+", default=None, help="subset of lga lga-no-cost blr-svd pca-qr pca-blr")
    p.add_argument("--solver", choices=("exact", "paper", "both"), default="exact")
    p.add_argument("--gauge", choices=("ranking", "minimum-norm", "both"), default="both")
    p.add_argument("--ridge", type=float, default=None)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/recommend", help="output directory (default out/recommend)")
    p.add_argument("--scheduler", default=None, help="address of a running dask.distributed scheduler")
    p.add_argument("--workers", type=int, default=None, help="start a dask LocalCluster with N workers")
    p.add_argument("--shards", type=int, default=None, help="statistics shards")
    p.add_argument("--skip-malformed", action="store_true", help="skip (and count) malformed lines of --data")
    p.add_argument("--no-plot", action="store_true")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_main)


def _main(args) -> int:
    def both(v, pair):
        return list(pair) if v == "both" else [v]

    config = RecommendConfig(
        data=args.data,
        events=args.events,
        components=args.components,
        protocols=both(args.protocol, ("in-sample", "held-out")),
        fit_fraction=args.fit_fraction,
        methods=tuple(args.methods) if args.methods else RecommendConfig.methods,
        solvers=both(args.solver, ("exact", "paper")),
        gauges=both(args.gauge, ("ranking", "minimum-norm")),
        ridge=args.ridge,
        seed=args.seed,
        out=args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        n_shards=args.shards,
        skip_malformed=args.skip_malformed,
        plot=not args.no_plot,
        quiet=args.quiet,
    )
    result = run_recommend(config)  # bad input -> "lga recommend: error: ..." and exit 2 (lga_cpp.cli.main)
    result.write(config.out)
    if not config.quiet:
        print(result.report())
    return 0
