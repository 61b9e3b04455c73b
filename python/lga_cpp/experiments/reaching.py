"""The reaching experiment (paper Sec. V, Fig. 5): ``lga reach``.

``run_reaching(config, seed, ...)`` runs ``trials`` independent trials (seeds ``seed, seed+1, ...``)
of the closed loop ``lga_cpp.ReachingExperiment`` one epoch (1,000 samples) at a time, evaluates
every epoch (``lga_cpp.reaching.metrics``), optionally checkpoints every K epochs (crash-safe,
``lga_cpp.reaching.checkpoint``) and returns a :class:`ReachingResult`; ``result.write(out)`` writes
``results.json``, ``table.md`` and the figures. Trials run in parallel processes (``workers``) or on a Dask
cluster (``scheduler``). The CLI and the tests call the same functions.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from ..reaching.checkpoint import list_checkpoints
from ..reaching.config import ReachingConfig, config_key, make_params, with_added_fields
from ..reaching.results import summarise_trial
from .checks import check_count, check_output_dir, check_seed
from .result import ExperimentResult, versions

CLI_ORDER = 30

__all__ = ["ReachingResult", "add_parser", "run_reaching", "run_trial"]


@dataclass
class ReachingResult(ExperimentResult):
    """The trials of one run (per trial the metrics of every epoch, the Fig. 5a snapshots, timings).
    ``write(out)``: results.json, table.md, fig5_curves.png, fig5_arm_{early,middle,late}.png and
    fig5_reaching.gif."""

    config: ReachingConfig
    seed: int
    trials: list = field(default_factory=list)  # per trial: {"seed", "epochs": [...], "snapshots", "timings"}
    timings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "experiment": "reaching",
            "config": asdict(self.config),
            "seed": self.seed,
            "timings": self.timings,
            "versions": versions(),
            "summary": [summarise_trial(t) for t in self.trials],
            "trials": [
                {
                    "seed": t["seed"],
                    "epochs": t["epochs"],
                    "timings": t.get("timings", {}),
                    "snapshots": t.get("snapshots", {}),
                }
                for t in self.trials
            ],
        }

    def write_figures(self, data: dict, out: Path) -> dict[str, Path]:
        from ..reaching.animation import write_reaching_gif
        from ..reaching.figures import plot_arm_snapshots, plot_curves

        paths = {"curves": plot_curves(data, out / "fig5_curves.png")}
        paths.update(plot_arm_snapshots(data, out, config=self.config))
        gif = write_reaching_gif(data, out / "fig5_reaching.gif", config=self.config)
        if gif is not None:
            paths["reaching_gif"] = gif
        return paths

    def write(self, out, figures: bool = True) -> dict[str, Path]:
        """results.json, table.md (the per-trial table) and, with ``figures``, the figures."""
        from ..reaching.results import trial_table

        paths = super().write(out, figures)
        paths["table"] = Path(out) / "table.md"
        paths["table"].write_text(trial_table(self.to_dict()))
        return paths

    def report(self) -> str:
        """One line per trial: the final errors and contacts, and when hand contact passed 50% and 90%."""
        lines = []
        for s in self.to_dict()["summary"]:
            f = s["final"]
            lines.append(
                f"seed {s['seed']}: epochs {s['epochs']}  self NRMSE {f['self_nrmse']:.3f}  goal NRMSE "
                f"{f['goal_nrmse']:.3f}  hand contact {f['hand_contact']:.2f} (worst sector "
                f"{f['hand_contact_sector_min']:.2f})  arm contact {f['arm_contact']:.2f}  clipped {f['clipped_share']:.2f}  "
                f"hand>50% @ {s['hand_contact_first_above_50']}  hand>90% @ {s['hand_contact_first_above_90']}"
            )
        return "\n".join(lines)


def _snapshot_epochs(n_epochs: int) -> dict:
    """Epochs of the Fig. 5a pictures: early (1), middle (10% of the run, at least 2), late (last)."""
    return {"early": 1, "middle": min(n_epochs, max(2, round(0.1 * n_epochs))), "late": n_epochs}


def _snapshot(exp, rec: dict) -> dict:
    """What a Fig. 5a picture needs (small): the last sample's noise-free posture g(ĥ(c)), the
    object and the executed action, every 50th object and noise-free hand of the epoch, and the
    frames of fig5_reaching.gif (``lga_cpp.reaching.animation.motion_record``)."""
    from ..reaching.animation import motion_record

    return {
        "epoch": int(rec["epoch"]),
        "inverse_action": rec["inverse_action"][-1].tolist(),
        "action": rec["action"][-1].tolist(),
        "object": rec["object"][-1].tolist(),
        "objects": rec["object"][::50].tolist(),
        "inverse_hands": rec["inverse_hand"][::50].tolist(),
        "motion": motion_record(rec),
    }


def run_trial(
    config: ReachingConfig,
    seed: int,
    checkpoint_dir: str | None = None,
    checkpoint_every: int = 0,
    resume: bool = False,
    quiet: bool = True,
    position: int = 0,
) -> dict:
    """One trial: ``config.n_epochs`` epochs of the closed loop; returns
    ``{"seed", "epochs": [metrics per epoch], "snapshots", "timings"}``."""
    from .. import _core
    from ..reaching.checkpoint import latest_checkpoint, save_rotating
    from ..reaching.metrics import epoch_metrics

    config.validate()
    if checkpoint_every < 0:
        raise ValueError(f"checkpoint_every must be >= 0, got {checkpoint_every}")
    n_epochs = config.n_epochs
    snap_at = _snapshot_epochs(n_epochs)
    params = make_params(config)
    t0 = time.perf_counter()
    epochs: list = []
    snapshots: dict = {}
    resumed_from = 0
    rejected: list = []
    exp = None
    if resume and checkpoint_dir:
        ck, rejected = latest_checkpoint(checkpoint_dir)
        for reason in rejected:  # said, not only recorded in the timings
            print(f"lga reach: warning: rejected checkpoint {reason}", file=sys.stderr)
        if ck is None and rejected:
            raise ValueError(
                f"no valid checkpoint in {checkpoint_dir} ({len(rejected)} rejected, see the warnings): "
                "nothing to resume from; remove the directory to start again"
            )
        if ck is not None:
            if rejected:
                print(f"lga reach: warning: seed {seed}: resuming from {ck.path} (epoch {ck.epoch})", file=sys.stderr)
            if with_added_fields(ck.meta.get("config") or {}) != config_key(config) or ck.meta.get("seed") != seed:
                raise ValueError(
                    f"checkpoint {ck.path} belongs to another configuration or seed; "
                    "use another --out directory or drop --resume"
                )
            exp = _core.ReachingExperiment.from_bytes(ck.state)
            _check_checkpoint(ck, exp, params, seed)
            epochs = ck.meta["epochs"]
            snapshots = ck.meta.get("snapshots", {})
            resumed_from = ck.epoch
            if resumed_from > n_epochs:
                raise ValueError(
                    f"checkpoint {ck.path} is at epoch {resumed_from}, beyond the {n_epochs} epochs requested"
                )
            if snap_at["late"] > resumed_from:
                snapshots.pop("late", None)  # an extended run: the late picture is taken at its new end
    if exp is None:
        exp = _core.ReachingExperiment(params, int(seed))
    angle_range = (config.object_angle_min, config.object_angle_max)
    limits = exp.joint_limits

    bar = None
    if not quiet:
        from tqdm import tqdm

        bar = tqdm(
            total=n_epochs,
            initial=len(epochs),
            desc=f"trial seed={seed}",
            position=position,
            leave=True,
            dynamic_ncols=True,
            file=sys.stderr,
        )
    for _ in range(len(epochs), n_epochs):
        rec = exp.run_epoch()
        m = epoch_metrics(rec["epoch"], rec["samples"], rec, angle_range=angle_range, limits=limits)
        epochs.append(m)
        for name, at in snap_at.items():
            if rec["epoch"] == at:
                snapshots[name] = _snapshot(exp, rec)
        if bar is not None:
            bar.set_postfix(
                hand=f"{m['hand_contact']:.2f}",
                arm=f"{m['arm_contact']:.2f}",
                goal=f"{m['goal_nrmse']:.2f}",
                refresh=False,
            )
            bar.update(1)
        if checkpoint_dir and checkpoint_every and (rec["epoch"] % checkpoint_every == 0 or rec["epoch"] == n_epochs):
            meta = {"seed": int(seed), "config": config_key(config), "epochs": epochs, "snapshots": snapshots}
            save_rotating(checkpoint_dir, rec["epoch"], meta, exp.save())
    if bar is not None:
        bar.close()
    wall = time.perf_counter() - t0
    return {
        "seed": int(seed),
        "epochs": epochs,
        "snapshots": snapshots,
        "timings": {
            "wall_s": wall,
            "resumed_from_epoch": resumed_from,
            "rejected_checkpoints": rejected,
            "s_per_epoch": wall / max(1, n_epochs - resumed_from),
        },
    }


def _check_checkpoint(ck, exp, params, seed: int) -> None:
    """A checkpoint's state must be the one its metadata describes: the parameters of the configuration,
    the trial's seed, and one epoch record per epoch run (else ValueError naming the file)."""
    for name in type(params).field_names:
        want, got = getattr(params, name), getattr(exp.params, name)
        if want != got:
            raise ValueError(
                f"checkpoint {ck.path}: its state has {name} = {got!r} but the configuration has {want!r}; "
                "the checkpoint is not of this run"
            )
    if exp.seed != seed:
        raise ValueError(f"checkpoint {ck.path}: its state has seed {exp.seed}, the trial has seed {seed}")
    epochs = ck.meta.get("epochs")
    n = ck.epoch
    if not isinstance(epochs, list) or len(epochs) != n or exp.epochs != n or exp.samples != n * params.epoch_samples:
        raise ValueError(
            f"checkpoint {ck.path}: inconsistent: epoch {n}, {len(epochs) if isinstance(epochs, list) else 'no'} "
            f"epoch records, a state after {exp.epochs} epochs ({exp.samples} samples)"
        )
    if [e.get("epoch") if isinstance(e, dict) else None for e in epochs] != list(range(1, n + 1)):
        raise ValueError(f"checkpoint {ck.path}: inconsistent: the epoch records are not epochs 1..{n}")


def _die_with_parent(parent_pid: int) -> None:
    """Initializer of a worker process: end it when the parent process dies (SIGKILL included), so
    that no orphaned trial keeps running and writing checkpoints. Linux: PR_SET_PDEATHSIG; elsewhere a
    watchdog thread that polls the parent's pid."""
    import signal
    import threading

    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl failed")
    except (OSError, AttributeError):

        def watch():
            while os.getppid() == parent_pid:
                time.sleep(0.2)
            os._exit(1)

        threading.Thread(target=watch, daemon=True).start()
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)


def _trial_job(args):
    # Top-level (picklable) entry of a worker process.
    # One BLAS thread: trials already run one per process, and the per-epoch fits are 1000 x 2, so
    # OpenBLAS's helper threads would only spin on cores the other trials need.
    from threadpoolctl import threadpool_limits

    config_dict, seed, ckdir, every, resume, quiet, position = args
    with threadpool_limits(limits=1, user_api="blas"):
        return run_trial(ReachingConfig(**config_dict), seed, ckdir, every, resume, quiet, position)


def run_reaching(
    config: ReachingConfig | None = None,
    seed: int = 0,
    *,
    trials: int | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    out: str | os.PathLike | None = None,
    checkpoint_every: int = 0,
    resume: bool = False,
    quiet: bool = True,
) -> ReachingResult:
    """Run ``trials`` (default ``config.trials``) trials with seeds seed, seed+1, ... and return the
    result. With ``out`` and ``checkpoint_every = K`` each trial checkpoints every K epochs under
    ``out/checkpoints/seed-<s>/``; ``resume`` continues from the newest valid checkpoint."""
    config = dataclasses.replace(config) if config is not None else ReachingConfig()
    if trials is not None:
        config.trials = trials
    config.validate()
    check_seed(seed, n_derived=config.trials)
    check_count(workers, "workers")
    check_count(checkpoint_every, "checkpoint_every", minimum=0)
    if checkpoint_every and out is None:
        raise ValueError("checkpoint_every needs an output directory (out)")
    if out is not None:
        check_output_dir(out, "out")
    seeds = [int(seed) + i for i in range(config.trials)]
    if resume:
        if out is None or not checkpoint_every:
            raise ValueError("resume needs the output directory and checkpoint_every of the run it continues")
        found = [s for s in seeds if list_checkpoints(Path(out) / "checkpoints" / f"seed-{s}")]
        if not found:
            raise ValueError(f"resume: no checkpoint under {Path(out) / 'checkpoints'}: nothing to resume")
    ck = {
        s: (str(Path(out) / "checkpoints" / f"seed-{s}") if out is not None and checkpoint_every else None)
        for s in seeds
    }
    jobs = [(asdict(config), s, ck[s], checkpoint_every, resume, quiet, i) for i, s in enumerate(seeds)]
    t0 = time.perf_counter()
    if scheduler:
        from dask.distributed import Client

        with Client(scheduler) as client:
            futures = client.map(_trial_job, jobs, pure=False)
            trials_out = client.gather(futures)
    elif workers > 1 and len(jobs) > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(
            max_workers=min(workers, len(jobs)),
            mp_context=mp.get_context("spawn"),
            initializer=_die_with_parent,
            initargs=(os.getpid(),),
        ) as pool:
            trials_out = list(pool.map(_trial_job, jobs))
    else:
        trials_out = [_trial_job(j) for j in jobs]
    wall = time.perf_counter() - t0
    return ReachingResult(
        config=config,
        seed=int(seed),
        trials=trials_out,
        timings={"wall_s": wall, "workers": workers, "scheduler": scheduler, "cpu_count": os.cpu_count()},
    )


# ------------------------------------------------------------------ CLI


def _parse_set(items: Sequence[str]) -> dict:
    names = {f.name: f for f in fields(ReachingConfig)}
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"--set expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        k = k.strip().replace("-", "_")
        if k not in names:
            raise ValueError(f"--set: unknown parameter {k!r} (one of: {', '.join(names)})")
        default = getattr(ReachingConfig(), k)
        if isinstance(default, bool):
            if v.lower() not in ("1", "0", "true", "false", "yes", "no", "on", "off"):
                raise ValueError(f"--set {k}: expected a boolean, got {v!r}")
            out[k] = v.lower() in ("1", "true", "yes", "on")
        elif isinstance(default, int):
            try:
                x = float(v)
                if not x.is_integer():
                    raise ValueError
                n = int(v) if v.strip().lstrip("+-").isdigit() else int(x)
            except (ValueError, OverflowError):
                raise ValueError(f"--set {k}: expected an integer, got {v!r}") from None
            if abs(n) > 2**63 - 1:
                raise ValueError(f"--set {k}: {v} is out of range (at most {2**63 - 1})")
            out[k] = n
        else:
            try:
                out[k] = float(v)
            except ValueError:
                raise ValueError(f"--set {k}: expected a number, got {v!r}") from None
    return out


def add_parser(sub) -> None:
    p = sub.add_parser(
        "reach",
        help="reaching experiment (paper Sec. V, Fig. 5): goals from visual saliency",
        description="Online LGA + goal babbling on a 3-joint planar arm with a visual-saliency "
        "reward. Writes results.json, fig5_curves.png, fig5_arm_*.png and fig5_reaching.gif. "
        "Paper reproduction: --trials 5 --samples 1000000 --workers 5 (about 14 min on 2 idle cores).",
    )
    p.add_argument("--trials", type=int, default=2, help="independent trials (paper: 5; default 2)")
    p.add_argument(
        "--samples",
        type=int,
        default=150_000,
        help="samples per trial (paper: 1000000; default 150000, ~1 min per trial: reaching emerges and settles)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first trial (trial i uses seed+i)")
    p.add_argument("--out", default="out/reach", help="output directory (default out/reach)")
    p.add_argument("--workers", type=int, default=1, help="trials in parallel processes")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run the trials on this Dask scheduler")
    p.add_argument(
        "--checkpoint-every",
        type=int,
        default=0,
        metavar="K",
        help="checkpoint every K epochs (atomic, checksummed, last two kept)",
    )
    p.add_argument("--resume", action="store_true", help="continue from the newest valid checkpoints in --out")
    p.add_argument("--no-consolidation", action="store_true", help="disable the replay consolidation")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override any ReachingConfig field, e.g. --set gb_radius=0.15 (repeatable)",
    )
    p.add_argument("--no-figures", action="store_true", help="write results.json only")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_main)


def _main(args: argparse.Namespace) -> int:
    # --set may name any field, samples and trials included (they override --samples / --trials)
    fields_ = {"samples": args.samples, "trials": args.trials, **_parse_set(args.set)}
    if args.no_consolidation:
        fields_["consolidation"] = False
    config = ReachingConfig(**fields_)
    config.validate()
    check_output_dir(args.out, "--out")
    check_seed(args.seed, "--seed", n_derived=config.trials)
    check_count(args.workers, "--workers")
    check_count(args.checkpoint_every, "--checkpoint-every", minimum=0)
    if args.resume and not args.checkpoint_every:
        raise ValueError("--resume needs --checkpoint-every K (the interval of the run it continues)")
    result = run_reaching(
        config,
        args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
        out=args.out,
        checkpoint_every=args.checkpoint_every,
        resume=args.resume,
        quiet=args.quiet,
    )
    paths = result.write(args.out, figures=not args.no_figures)
    if not args.quiet:
        print(result.report())
        print(f"wall time {result.timings['wall_s']:.1f} s; wrote {', '.join(str(p) for p in paths.values())}")
    return 0
