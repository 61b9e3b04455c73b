"""``lga recommend``: the news-recommendation experiment of the paper (Sec. IV, Fig. 3).

With no arguments: simulate a quick seeded day of R6B-format events into the output directory, fit
every method for n = 0..N, evaluate nCTR (in-sample and held-out), write ``results.json`` and
``fig3_nctr.png`` and print a table. ``--data FILE...`` runs on real R6B files instead.
``--protocol progressive`` refits every ``--refit-every`` seconds of the time-ordered log on all
earlier events (their statistics merged block by block) and scores the next block; ``--protocol all``
runs in-sample, held-out and progressive.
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
PROTOCOLS = ("in-sample", "held-out", "progressive")

__all__ = ["RecommendConfig", "RecommendResult", "add_parser", "run_recommend"]


@dataclass
class RecommendConfig:
    """Parameters of one run (the paper's values as defaults where it has them)."""

    data: list[str] | None = None  # R6B or OBD files; None: simulate
    format: str = "auto"  # of data: "r6b", "obd" (Open Bandit Dataset CSV) or "auto" (by the first line)
    obd_affinity: str = "binarise"  # OBD: the user-item affinities as features ("binarise") or left out ("none")
    obd_position: str | int = "feature"  # OBD: the position one-hot ("feature") or only the rows of position 1, 2, 3
    events: int = 200_000  # simulated events (the paper's day 1: 1,607,525)
    components: int = 20  # N: n = 0..N
    protocols: Sequence[str] = ("in-sample", "held-out")
    fit_fraction: float = 2.0 / 3.0  # held-out: fit on this first part of the time-ordered log
    refit_every: float = 3600.0  # progressive: seconds of log per block (refit before each block)
    methods: Sequence[str] = ("lga", "lga-no-cost", "blr-svd", "pca-qr", "pca-blr")
    solvers: Sequence[str] = ("exact",)
    gauges: Sequence[str] = ("ranking", "minimum-norm")
    ridge: float | str | None = None  # λ of every method; None/0: least squares; "auto": chosen on validation
    seed: int = 0
    user_propensity: float | None = None  # simulated data: the simulator's user_propensity (None: its default)
    out: str = "out/recommend"
    scheduler: str | None = None  # dask scheduler address
    workers: int | None = None  # LocalCluster size
    n_shards: int | None = None  # statistics shards (default: 1, or 2 per worker with Dask)
    skip_malformed: bool = False
    in_memory: bool = False  # hold every event (else R6B data are read pass by pass, one batch at a time)
    batch_size: int = 250_000  # events per reader batch of a streamed run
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
            "nctr_definition": "matched clicks / sum_t r_t/|A(t)|; 95% CI by the delta method, exact Poisson below 10 matched clicks",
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
    from ..recommend.methods import check_methods
    from .checks import check_count, check_input_files, check_output_dir, check_seed

    if not config.protocols:
        raise ValueError("protocols must name at least one protocol")
    for p in config.protocols:
        if p not in PROTOCOLS:
            raise ValueError(f"unknown protocol {p!r}: the protocol must be one of {PROTOCOLS}")
    if not (np.isfinite(config.refit_every) and config.refit_every > 0):
        raise ValueError(f"refit_every must be a number of seconds > 0, got {config.refit_every!r}")
    check_methods(config.methods)
    for s in config.solvers:
        reg.check_solver(s)
    for g in config.gauges:
        reg.check_gauge(g)
    if isinstance(config.ridge, str) and config.ridge != "auto":
        raise ValueError(f"ridge must be a number >= 0 or 'auto', got {config.ridge!r}")
    if not isinstance(config.ridge, str) and config.ridge is not None and not float(config.ridge) >= 0:
        raise ValueError(f"ridge must be a number >= 0 or 'auto', got {config.ridge!r}")
    if config.components < 0:
        raise ValueError(f"components must be >= 0, got {config.components}")
    if config.format not in ("auto", "r6b", "obd"):
        raise ValueError(f"format must be 'auto', 'r6b' or 'obd', got {config.format!r}")
    if config.obd_affinity not in ("binarise", "none"):
        raise ValueError(f"obd_affinity must be 'binarise' or 'none', got {config.obd_affinity!r}")
    if config.obd_position != "feature" and config.obd_position not in (1, 2, 3):
        raise ValueError(f"obd_position must be 'feature' or 1, 2, 3, got {config.obd_position!r}")
    if config.data is None and config.events < 10:
        raise ValueError(f"events must be >= 10, got {config.events}")
    check_seed(config.seed, "seed")
    check_count(config.workers, "workers", allow_none=True)
    check_count(config.n_shards, "shards", allow_none=True)
    check_count(config.batch_size, "batch_size")
    check_output_dir(config.out, "out")
    if config.data:
        from ..recommend.r6b import expand_paths

        check_input_files(expand_paths(config.data), "data")


def _streamed(config: RecommendConfig) -> bool:
    """Whether the run reads the events pass by pass (never all at once): R6B data, unless
    ``in_memory`` or what needs the whole log (the progressive protocol, ridge="auto"'s validation
    split, Dask shards of an in-memory log)."""
    return not (
        config.in_memory
        or "progressive" in config.protocols
        or config.ridge == "auto"
        or config.scheduler
        or config.workers
    )


def _read(config: RecommendConfig, paths, progress: bool):
    """The events of the R6B files `paths`: a LogStream (read pass by pass) or an in-memory ClickLog.
    A stream that is not time-ordered is read into memory for the held-out split, which sorts it."""
    from ..recommend.log import read_log
    from ..recommend.stream import LogStream

    if _streamed(config):
        stream = LogStream(paths, batch_size=config.batch_size, skip_malformed=config.skip_malformed, progress=progress)
        if stream.summary.time_ordered or "held-out" not in config.protocols:
            return stream, "one batch at a time"
    return read_log(paths, skip_malformed=config.skip_malformed, progress=progress), "all"


def _load(config: RecommendConfig, progress):
    """(events, truth probabilities callable or None, data description); the events are a LogStream
    or a ClickLog (:func:`_read`)."""
    if config.data:
        from ..recommend.obd import is_obd_file, read_obd

        t0 = time.perf_counter()
        fmt = config.format
        if fmt == "auto":
            fmt = "obd" if is_obd_file(config.data[0]) else "r6b"
        if fmt == "obd":
            log, held = (
                read_obd(
                    config.data,
                    affinity=config.obd_affinity,
                    position=config.obd_position,
                    skip_malformed=config.skip_malformed,
                ),
                "all",
            )
        else:
            log, held = _read(config, config.data, progress)
        skipped = [[f, int(line), what] for f, line, what in getattr(log, "malformed_lines", [])]
        if getattr(log, "n_malformed", 0):  # where they are, not only how many (the first ones; results.json too)
            print(
                f"lga recommend: warning: skipped {log.n_malformed} malformed line(s); first: "
                + "; ".join(f"{f}:{line}: {what}" for f, line, what in skipped),
                file=sys.stderr,
            )
        return (
            log,
            None,
            {
                "source": fmt,
                "files": [os.path.abspath(p) for p in config.data],
                "read_s": time.perf_counter() - t0,
                "events_held": held,
                "n_malformed": int(getattr(log, "n_malformed", 0)),
                "malformed_lines": skipped,
            },
        )
    from ..recommend.simulator import SimulatorConfig, log_probabilities, simulate_r6b

    os.makedirs(config.out, exist_ok=True)
    sim = SimulatorConfig()
    if config.user_propensity is not None:
        sim = SimulatorConfig(user_propensity=float(config.user_propensity))
    tag = "" if config.user_propensity is None else f"_prop{config.user_propensity:g}"
    path = os.path.join(config.out, f"simulated_r6b_seed{config.seed}_{config.events}{tag}.txt.gz")
    t0 = time.perf_counter()
    truth = simulate_r6b(path, int(config.events), seed=int(config.seed), config=sim)
    sim_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    log, held = _read(config, path, progress)
    return (
        log,
        log_probabilities(truth, log),
        {
            "source": "simulated",
            "file": os.path.abspath(path),
            "seed": config.seed,
            "events": config.events,
            "user_propensity": sim.user_propensity,
            "simulate_s": sim_s,
            "read_s": time.perf_counter() - t0,
            "events_held": held,
            "n_malformed": 0,
        },
    )


def run_recommend(config: RecommendConfig | None = None) -> RecommendResult:
    """Run the experiment; returns the result (``result.write()`` writes ``<out>/results.json`` and
    the figure). A simulated log is written into ``config.out``."""
    from ..recommend import (
        split_log,
    )
    from ..recommend.distributed import dask_client, methods_statistics
    from ..recommend.evaluation import log_nctr_many
    from ..recommend.events import summarize
    from ..recommend.stream import LogStream

    config = config or RecommendConfig()
    _validate(config)
    os.makedirs(config.out, exist_ok=True)
    t_start = time.perf_counter()
    say = (lambda *a: None) if config.quiet else (lambda *a: print(*a, file=sys.stderr))
    say(
        f"lga recommend: {'reading ' + str(len(config.data)) + ' file(s)' if config.data else f'simulating {config.events} events (seed {config.seed})'}"
    )
    log, prob_fn, data_info = _load(config, not config.quiet)
    summary = log.summary if isinstance(log, LogStream) else summarize(log)
    result = RecommendResult(
        config=config, data={**data_info, **summary.data_statistics()}, timings={"load": data_info}
    )
    del summary
    with dask_client(config.scheduler, config.workers) as client:
        n_shards = config.n_shards or (2 * len(client.scheduler_info()["workers"]) if client is not None else 1)
        for protocol in config.protocols:
            if protocol == "progressive":
                _run_progressive(config, log, prob_fn, result, say)
                continue
            fit_log, eval_log = split_log(log, protocol, config.fit_fraction)
            t0 = time.perf_counter()
            if config.ridge == "auto" or isinstance(log, LogStream):
                # ridge="auto"'s validation split accumulates its own statistics per part; a streamed
                # fit accumulates them batch by batch
                columns, statistics = None, None
            else:
                columns, statistics = methods_statistics(fit_log, config.methods, n_shards, client)
            t_stats = time.perf_counter() - t0
            model = _model(config)
            t0 = time.perf_counter()
            model.fit(fit_log, statistics=statistics, active_columns=columns)
            t_fit = time.perf_counter() - t0
            t0 = time.perf_counter()
            # G (1.25 GB for a full day) is not needed to evaluate, nor while the next protocol accumulates
            # its own: no reference to it may outlive the fit (two of them at once were the peak memory)
            model.statistics_ = model.models_ = statistics = None
            items = sorted(model.policies_.items(), key=lambda kv: _key(kv[0]))
            # every policy on one shared C++ visit plan per chunk of visits (the nested families scored
            # from their low-rank factors, the others exactly as model_recommend), reduced to nCTR sums
            # at once, the references in the same pass: no policies x visits matrix of choices
            scored = log_nctr_many(
                [pol for _, pol in items] + [model.popularity_],
                eval_log,
                extra_choices=_reference_choices(config, prob_fn),
            )
            for (key, _pol), r in zip(items, scored):
                _append_row(result, protocol, key, r)
            result.references[protocol] = _references(scored[len(items) :], prob_fn)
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
            result.fits[protocol] = _fit_info(model)
            say(f"  {protocol}: fit {t_fit + t_stats:.1f} s, evaluate {t_eval:.1f} s")
    result.timings["total_s"] = time.perf_counter() - t_start
    return result


def _model(config: RecommendConfig):
    from ..recommend import RecommenderMethods

    return RecommenderMethods(
        n_components=config.components,
        methods=tuple(config.methods),
        solvers=tuple(config.solvers),
        gauges=tuple(config.gauges),
        ridge=config.ridge,
        random_state=config.seed,
        progress=not config.quiet,
    )


def _choices(model, eval_log) -> tuple[dict, np.ndarray]:
    """({(method, gauge, solver, n): chosen articles}, popularity's choices) on eval_log, every policy
    on one shared C++ visit plan (model_recommend_many: the nested families from their low-rank
    factors, equal to model_recommend up to rounding ties; the others exactly as model_recommend)."""
    from ..recommend import model_recommend_many

    items = sorted(model.policies_.items(), key=lambda kv: _key(kv[0]))
    chosen = model_recommend_many(
        [pol for _, pol in items] + [model.popularity_], eval_log.pool_indptr, eval_log.pool_indices, eval_log.contexts
    )
    return {key: chosen[k] for k, (key, _) in enumerate(items)}, chosen[-1]


def _add_rows(result, protocol: str, eval_log, chosen: dict) -> None:
    from ..recommend import log_nctr

    for key in sorted(chosen, key=_key):
        _append_row(result, protocol, key, log_nctr(eval_log, chosen[key]))


def _append_row(result, protocol: str, key, r) -> None:
    """One row of ``results.json``: policy ``key`` = (method, gauge, solver, n) and its nCTR ``r``."""
    method, gauge, solver, n = key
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


def _reference_choices(config, prob_fn):
    """``batch -> [random's choices, the oracle's (if prob_fn)]`` for consecutive batches of one
    evaluation part: random draws from one generator seeded with ``config.seed``, as
    :func:`~lga_cpp.recommend.random_policy` of the whole part does."""
    from ..recommend import oracle_policy, random_policy

    rng = np.random.default_rng(config.seed)

    def choices(batch) -> list:
        out = [random_policy(batch, rng=rng)]
        if prob_fn is not None:
            out.append(oracle_policy(batch, prob_fn))
        return out

    return choices


def _references(scored, prob_fn) -> dict:
    """{random, popularity, oracle} from the nCTRs [popularity, random, oracle (if prob_fn)]."""
    return {
        "random": _ref(scored[1]),
        "popularity": _ref(scored[0]),
        "oracle": _ref(scored[2]) if prob_fn else None,
    }


def _fit_info(model) -> dict:
    return {
        "ranks": {f"{g},{s}": int(k) for (g, s), k in model.ranks_.items()},
        "skipped": [list(map(jsonable, s)) for s in model.skipped_],
        "ridge": model.ridge_,
        "ridge_search": model.ridge_search_,
    }


def _run_progressive(config: RecommendConfig, log, prob_fn, result, say) -> None:
    """The progressive protocol: the time-ordered log cut into blocks of ``refit_every`` seconds; before
    each block (from the second on) every method is refitted on all earlier events, from the running
    sum of the blocks' statistics (each block accumulated once, never re-read), and scores the block.
    nCTR over all scored blocks. With ridge="auto" each refit validates on the latest earlier block."""
    from ..recommend.evaluation import ReplaySums
    from ..recommend.methods import accumulate_statistics, active_columns, select_columns, statistics_kinds
    from ..recommend.progressive import time_blocks

    t_start = time.perf_counter()
    log = log if np.all(np.diff(log.timestamps) >= 0) else log.subset(np.argsort(log.timestamps, kind="stable"))
    blocks = time_blocks(log.timestamps, config.refit_every)
    if len(blocks) < 2:
        raise ValueError(
            f"progressive: refit_every = {config.refit_every:g} s leaves one block of a log spanning "
            f"{int(log.timestamps[-1] - log.timestamps[0])} s; use a smaller --refit-every"
        )
    cols = active_columns(log.contexts, 0)
    kinds = statistics_kinds(config.methods)
    auto = config.ridge == "auto"
    # total: the statistics of every block so far; with ridge="auto" kept as train (all but the latest
    # block) and last (the latest block), the validation split of the next refit
    total = train = last = None
    first_scored = blocks[1][0]
    parts: dict = {}
    pop_parts, ridges, n_refits = [], [], 0
    t_stats = t_fit = t_eval = 0.0
    for k, (lo, hi) in enumerate(blocks):
        block = log.slice(lo, hi)
        if k > 0:
            model = _model(config).set_params(progress=False)
            t0 = time.perf_counter()
            fit_log = log.slice(0, lo)
            if auto and train is not None:
                model.fit(fit_log, statistics=(train, last), active_columns=cols)
            elif auto:  # one earlier block: its own time-ordered split
                model.fit(fit_log, active_columns=cols)
            else:
                model.fit(fit_log, statistics=total or None, active_columns=cols)
            t_fit += time.perf_counter() - t0
            n_refits += 1
            ridges.append(model.ridge_)
            del fit_log, model.statistics_
            t0 = time.perf_counter()
            chosen, pop_chosen = _choices(model, block)
            for key, c in chosen.items():
                parts.setdefault(key, {})[k] = c
            pop_parts.append(pop_chosen)
            t_eval += time.perf_counter() - t0
        t0 = time.perf_counter()
        st = accumulate_statistics(block, select_columns(block.contexts, cols), kinds)
        if auto:
            train = _merge_into(train, last)
            last = st
        else:
            total = _merge_into(total, st)
        t_stats += time.perf_counter() - t0
    scored = list(range(1, len(blocks)))
    eval_log = log.slice(first_scored, len(log))
    complete = {key: np.concatenate([v[k] for k in scored]) for key, v in parts.items() if len(v) == len(scored)}
    partial = sorted((key for key in parts if key not in complete), key=_key)
    t0 = time.perf_counter()
    _add_rows(result, "progressive", eval_log, complete)
    refs = _reference_choices(config, prob_fn)(eval_log)
    sums = ReplaySums(1 + len(refs))
    sums.add(np.vstack([np.concatenate(pop_parts), *refs]), eval_log)
    result.references["progressive"] = _references(sums.results(), prob_fn)
    t_eval += time.perf_counter() - t0
    result.timings["progressive"] = {
        "statistics_s": t_stats,
        "fit_s": t_fit,
        "evaluate_s": t_eval,
        "total_s": time.perf_counter() - t_start,
        "refit_every_s": float(config.refit_every),
        "n_blocks": len(blocks),
        "n_refits": n_refits,
        "n_fit_events": int(first_scored),  # events of the first fit (the fit part grows block by block)
        "n_eval_events": len(eval_log),
    }
    result.fits["progressive"] = {
        "ridge_per_refit": ridges,
        "not_in_every_block": [list(map(jsonable, key)) for key in partial],
    }
    say(f"  progressive: {n_refits} refits {t_fit:.1f} s, evaluate {t_eval:.1f} s")


def _merge_into(total: dict | None, part: dict | None) -> dict | None:
    """total += part, statistics kind by kind, in place (None: nothing yet)."""
    if total is None or part is None:
        return part if total is None else total
    for kind in total:
        total[kind].merge(part[kind])
    return total


def _ref(r) -> dict:
    return {"nctr": r.nctr, "ci_low": r.ci_low, "ci_high": r.ci_high}


def _key(k):
    method, gauge, solver, n = k
    return (method, gauge or "", solver or "", n)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "recommend", help="news recommendation (paper Sec. IV, Fig. 3): nCTR of LGA and baselines", description=__doc__
    )
    p.add_argument(
        "--data",
        nargs="+",
        metavar="FILE",
        help="R6B files (plain or .gz) or Open Bandit Dataset CSV files (e.g. random/all/all.csv); "
        "default: simulate a day",
    )
    p.add_argument(
        "--format",
        choices=("auto", "r6b", "obd"),
        default="auto",
        help="format of --data (default auto: OBD if the first line is its header, else R6B)",
    )
    p.add_argument(
        "--obd-affinity",
        choices=("binarise", "none"),
        default="binarise",
        help="OBD: the user-item affinities as one binary context feature per item (default) or left out",
    )
    p.add_argument(
        "--obd-position",
        choices=("feature", "1", "2", "3"),
        default="feature",
        help="OBD: the position as a one-hot context feature (default) or only the rows of that position",
    )
    p.add_argument("--events", type=int, default=200_000, help="simulated events (default 200000; a full day 1607525)")
    p.add_argument("--components", type=int, default=20, help="N: evaluate n = 0..N (default 20)")
    p.add_argument(
        "--protocol",
        choices=("in-sample", "held-out", "progressive", "both", "all"),
        default="both",
        help="both: in-sample and held-out (default); all: in-sample, held-out and progressive",
    )
    p.add_argument("--fit-fraction", type=float, default=2.0 / 3.0, help="held-out: fitted part (default 2/3)")
    p.add_argument(
        "--refit-every",
        type=float,
        default=3600.0,
        metavar="SECONDS",
        help="progressive: refit on all earlier events before each block of SECONDS (default 3600)",
    )
    p.add_argument(
        "--user-propensity",
        type=float,
        default=None,
        help="simulated day: the simulator's user propensity (default 0.45; 0: the model without it)",
    )
    p.add_argument("--methods", nargs="+", default=None, help="subset of lga lga-no-cost blr-svd pca-qr pca-blr")
    p.add_argument("--solver", choices=("exact", "paper", "both"), default="exact")
    p.add_argument("--gauge", choices=("ranking", "minimum-norm", "both"), default="both")
    p.add_argument(
        "--ridge",
        type=_ridge_arg,
        default=None,
        help="λ of every method's regression (default 0: minimum-norm least squares), or 'auto': chosen by "
        "validation nCTR on the last quarter of the time-ordered fit part",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/recommend", help="output directory (default out/recommend)")
    p.add_argument("--scheduler", default=None, help="address of a running dask.distributed scheduler")
    p.add_argument("--workers", type=int, default=None, help="start a dask LocalCluster with N workers")
    p.add_argument("--shards", type=int, default=None, help="statistics shards")
    p.add_argument("--skip-malformed", action="store_true", help="skip (and count) malformed lines of --data")
    p.add_argument(
        "--in-memory",
        action="store_true",
        help="hold every event in memory (default: R6B data are read again on every pass, one batch at a time)",
    )
    p.add_argument(
        "--batch-size", type=int, default=250_000, help="events per reader batch of a streamed run (default 250000)"
    )
    p.add_argument("--no-plot", action="store_true")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_main)


def _ridge_arg(text: str):
    import argparse

    if text == "auto":
        return "auto"
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number >= 0 or 'auto', got {text!r}") from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be a number >= 0 or 'auto', got {text!r}")
    return value


def _main(args) -> int:
    def both(v, pair):
        return list(pair) if v == "both" else [v]

    protocols = list(PROTOCOLS) if args.protocol == "all" else both(args.protocol, ("in-sample", "held-out"))

    config = RecommendConfig(
        data=args.data,
        format=args.format,
        obd_affinity=args.obd_affinity,
        obd_position=args.obd_position if args.obd_position == "feature" else int(args.obd_position),
        events=args.events,
        components=args.components,
        protocols=protocols,
        fit_fraction=args.fit_fraction,
        refit_every=args.refit_every,
        user_propensity=args.user_propensity,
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
        in_memory=args.in_memory,
        batch_size=args.batch_size,
        plot=not args.no_plot,
        quiet=args.quiet,
    )
    result = run_recommend(config)  # bad input -> "lga recommend: error: ..." and exit 2 (lga_cpp.cli.main)
    result.write(config.out)
    if not config.quiet:
        print(result.report())
    return 0
