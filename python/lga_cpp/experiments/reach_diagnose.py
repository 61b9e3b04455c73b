"""Diagnostics and merging of reaching runs: ``lga reach-diagnose`` and ``lga reach-merge``.

``run_diagnose(run_dirs, options)`` goes once over the trials of the run directories (the ``--out``
of ``lga reach ... --checkpoint-every K``), each continued from its newest checkpoint with nothing
written back (``lga_cpp.reaching.diagnostics.continued_trials``), and runs the requested probes of
``lga_cpp.reaching.diagnostics`` on it: the one-epoch probes (reward gap, consistency, figures of
one trial) on the first continued epoch, then the sector tables on ``epochs`` epochs. It returns a
:class:`DiagnoseResult`: ``report()`` is what ``lga reach-diagnose`` prints, ``write(out)``
writes diagnose.json, one <probe>.txt per report and the figures.

``merge_runs(paths)`` merges the results.json of several ``lga reach`` runs of one configuration
(``lga_cpp.reaching.results.merge_results``) into a :class:`MergeResult`.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from .result import ExperimentResult, versions

CLI_ORDER = 31  # right after `lga reach`

__all__ = ["DiagnoseOptions", "DiagnoseResult", "MergeResult", "PROBES", "add_parser", "merge_runs", "run_diagnose"]

PROBES = ("sectors", "reward_gap", "consistency", "compare")  # the text reports, in this order
DEFAULT_REFERENCE = Path("docs/results/reaching/sigma_delta_10/seeds_0-4/results.json")  # the defaults' reference run
PER_SECTOR = {"reward_gap": 40, "consistency": 60}  # samples per sector unless per_sector is given


@dataclass
class DiagnoseOptions:
    """What ``lga reach-diagnose`` runs, with its options (the CLI's flags and defaults)."""

    sectors: bool = False
    reward_gap: bool = False
    consistency: bool = False
    plots: bool = False
    compare: str | None = None  # a results.json or run directory to compare against
    epochs: int = 5  # continued epochs of the sector tables
    per_sector: int | None = None  # samples per sector; None: 40 (reward gap), 60 (consistency)
    pool: int = 200_000  # random postures of the reward gap and the consistency
    postures: int = 100_000  # random postures of the reward landscape
    seed: int = 0  # the trial drawn by the figures
    window: int = 20  # epochs of the compare means

    def __post_init__(self) -> None:
        if not (self.sectors or self.reward_gap or self.consistency or self.plots or self.compare is not None):
            self.sectors = True

    def validate(self) -> None:
        for name in ("epochs", "pool", "postures", "window"):
            if getattr(self, name) < 1:
                raise ValueError(f"--{name} must be >= 1, got {getattr(self, name)}")
        if self.per_sector is not None and self.per_sector < 1:
            raise ValueError(f"--per-sector must be >= 1, got {self.per_sector}")

    def samples_per_sector(self, probe: str) -> int:
        return self.per_sector if self.per_sector is not None else PER_SECTOR[probe]

    @property
    def continues(self) -> bool:
        """Whether every trial is continued (the figures alone continue only trial ``seed``)."""
        return self.sectors or self.reward_gap or self.consistency


@dataclass
class DiagnoseResult(ExperimentResult):
    """Per probe the data of :mod:`lga_cpp.reaching.diagnostics`: ``sectors`` (per trial a
    sector_diagnosis dict, or {"trial", "error"}), ``reward_gap`` (per trial {"trial", "rows"}),
    ``consistency`` (per trial {"trial", "epoch", "spread", "rows"}), ``compare`` (per run
    directory {"run_dir", "reference", "window", "rows"}). ``write(out)``: diagnose.json,
    <probe>.txt per probe that ran and, with ``plots``, the figures."""

    json_name = "diagnose.json"

    run_dirs: list = field(default_factory=list)
    options: DiagnoseOptions = field(default_factory=DiagnoseOptions)
    sectors: list = field(default_factory=list)
    reward_gap: list = field(default_factory=list)
    consistency: list = field(default_factory=list)
    compare: list = field(default_factory=list)
    drawn: dict[str, Any] | None = field(default=None, repr=False)  # the figures' trial: record, params

    @property
    def probes(self) -> list:
        """The text probes that ran, in PROBES order."""
        o = self.options
        ran = {"sectors": o.sectors, "reward_gap": o.reward_gap, "consistency": o.consistency}
        ran["compare"] = o.compare is not None
        return [p for p in PROBES if ran[p]]

    def text(self, probe: str) -> str:
        """The report of one probe (one of PROBES), as ``lga reach-diagnose`` prints it."""
        if probe not in PROBES:
            raise ValueError(f"probe must be one of {PROBES}, got {probe!r}")
        return "".join(_format(probe, d) for d in getattr(self, probe))

    def report(self) -> str:
        """The reports of the probes that ran, one after the other (PROBES order)."""
        return "".join(self.text(p) for p in self.probes)

    def to_dict(self) -> dict:
        return {
            "experiment": "reach-diagnose",
            "run_dirs": [str(d) for d in self.run_dirs],
            "options": asdict(self.options),
            "versions": versions(),
            **{p: getattr(self, p) for p in self.probes},
        }

    def write(self, out, figures: bool = True) -> dict[str, Path]:
        """diagnose.json, ``out/<probe>.txt`` for every probe that ran and, with ``figures``, the
        figures (:meth:`write_figures`); returns the paths."""
        paths = super().write(out, figures)
        for p in self.probes:
            paths[p] = Path(out) / f"{p}.txt"
            paths[p].write_text(self.text(p))
        return paths

    def write_figures(self, data: dict | None, out) -> dict[str, Path]:
        """With ``plots``: fig_reward_landscape_seed-S.png and fig_goal_map_seed-S.png of the drawn
        trial's continued epoch, fig_model_counts.png of every trial, and with ``sectors`` also
        fig_sectors.png; returns {name: path}."""
        from ..reaching import diagnostics as dg

        if not self.options.plots or self.drawn is None:
            return {}
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        s, record, params = self.options.seed, self.drawn["record"], self.drawn["params"]
        tag = f"seed {s}, epoch {record['epoch']}"
        paths = {
            "reward_landscape": dg.plot_reward_landscape(
                record,
                out / f"fig_reward_landscape_seed-{s}.png",
                params,
                n_postures=self.options.postures,
                title=f"reward landscape, {tag}",
                joint_limits=_joint_limits(params),
            ),
            "goal_map": dg.plot_goal_map(record, out / f"fig_goal_map_seed-{s}.png", title=tag),
        }
        counts = dg.model_count_data(self.run_dirs, params.epoch_samples)
        paths["model_counts"] = dg.plot_model_counts(counts, out / "fig_model_counts.png")
        ok = [d for d in self.sectors if "error" not in d]
        if ok:
            paths["sector_curves"] = dg.plot_sectors(ok, out / "fig_sectors.png", ok[0]["from_epoch"] - 1)
        return paths


def _joint_limits(params) -> tuple[list, list]:
    """(lower, upper) of the arm of a run with these ReachingParams (docs/design/reaching.md §1)."""
    d = params.distal_limit
    return [-math.pi, -d, -d], [math.pi, d, d]


def _format(probe: str, d: dict) -> str:
    from ..reaching import diagnostics as dg

    if probe == "sectors":
        return dg.format_sector_diagnosis(d)
    if probe == "reward_gap":
        return dg.format_reward_gap(d["trial"], d["rows"])
    if probe == "consistency":
        return dg.format_latent_consistency(d["trial"], d["epoch"], d)
    return dg.format_compare(d["run_dir"], d["reference"], d["window"], d["rows"])


def _drawn_trial(run_dirs: list, seed: int) -> tuple[Path, Path]:
    """(run directory, trial directory) of trial ``seed``; ValueError unless exactly one has it."""
    found = [(d, d / "checkpoints" / f"seed-{seed}") for d in run_dirs]
    found = [(d, t) for d, t in found if t.is_dir()]
    if len(found) != 1:
        where = "none" if not found else "each of " + ", ".join(str(d) for d, _ in found)
        raise ValueError(
            f"--seed {seed}: the figures draw trial seed-{seed}, found in {where} of RUN_DIR "
            f"{', '.join(str(d) for d in run_dirs)}"
        )
    return found[0]


def run_diagnose(
    run_dirs: Sequence, options: DiagnoseOptions | None = None, emit: Callable[[str, str], None] | None = None
) -> DiagnoseResult:
    """Run the probes of ``options`` on the run directories ``run_dirs``; ``emit(probe, text)``
    receives each piece of a report as soon as it is computed (a trial's table, a run's
    comparison). The figures are drawn by the result's ``write(out)`` / ``write_figures``. Bad
    input raises ValueError naming the argument (a missing RUN_DIR, one without checkpoints, ...)."""
    from ..reaching import diagnostics as dg

    options = dataclasses.replace(options) if options is not None else DiagnoseOptions()
    options.validate()
    run_dirs = [Path(d) for d in run_dirs]
    if not run_dirs:
        raise ValueError("RUN_DIR: give at least one run directory")
    for d in run_dirs:
        if not d.is_dir():
            raise ValueError(f"RUN_DIR {d}: no such directory")
    if options.continues:
        for d in run_dirs:
            dg.trial_dirs(d)  # ValueError naming d when it has no trials
    drawn = _drawn_trial(run_dirs, options.seed)[1] if options.plots else None
    result = DiagnoseResult(run_dirs=run_dirs, options=options)

    def report(probe: str, d: dict) -> None:
        getattr(result, probe).append(d)
        if emit is not None:
            emit(probe, _format(probe, d))

    if options.compare is not None:  # quick: the epoch records only, before the continued trials
        ref = Path(options.compare)
        if not ref.exists():
            raise ValueError(f"--compare {ref}: no such results.json or run directory")
        reference = dg.epoch_records(ref)
        for d in run_dirs:
            rows = dg.compare_runs(dg.epoch_records(d), reference, options.window)
            report("compare", {"run_dir": str(d), "reference": str(ref), "window": options.window, "rows": rows})

    pools: dict = {}

    def pool_for(exp):
        """The posture pool in the trial's own joint limits (one pool per distinct limits)."""
        lower, upper = exp.joint_limits
        key = (tuple(lower), tuple(upper))
        if key not in pools:
            pools[key] = dg.random_postures(options.pool, joint_limits=(lower, upper))
        return pools[key]

    def probe(trial) -> None:
        """The probes of one continued trial: the one-epoch ones first (the experiment is then in
        the state right after the first continued epoch), then the sector tables."""
        is_drawn = trial.directory == drawn
        if trial.error is not None and (options.reward_gap or options.consistency or is_drawn):
            trial.require()
        if trial.error is None:
            exp, rec = trial.experiment, trial.records[0]
            if options.reward_gap:
                rows = dg.reward_gap(rec, exp.params, pool_for(exp), options.samples_per_sector("reward_gap"))
                gap = {"trial": trial.name, "rows": rows}
            if options.consistency:
                c = dg.latent_consistency(exp, rec, pool_for(exp), options.samples_per_sector("consistency"))
                cons = {"trial": trial.name, "epoch": trial.epoch + 1, **c}
            if is_drawn:
                result.drawn = {"record": rec, "params": exp.params}
        if options.sectors:
            if trial.error is not None:
                report("sectors", {"trial": trial.name, "error": trial.error})
            else:
                recs = trial.advance(options.epochs)
                models = trial.experiment.model_counts()
                prm = trial.experiment.params
                angles = (prm.object_angle_min, prm.object_angle_max)
                d = dg.sector_diagnosis(recs, models, trial.name, trial.epoch, angles)
                # ĥ's use of x_{t−1} at every 10th context of the last continued epoch
                d["previous_hand"] = dg.previous_hand_gain(trial.experiment, recs[-1]["context"][::10])
                report("sectors", d)
        if options.reward_gap:
            report("reward_gap", gap)
        if options.consistency:
            report("consistency", cons)

    one_epoch = options.reward_gap or options.consistency or options.plots
    if options.continues:
        for d in run_dirs:
            for trial in dg.continued_trials(d, 1 if one_epoch else options.epochs):
                probe(trial)
    elif drawn is not None:  # the figures alone: only the drawn trial is continued
        probe(dg.ContinuedTrial.load(drawn, 1))
    return result


# ------------------------------------------------------------------ merging


@dataclass
class MergeResult(ExperimentResult):
    """The merged results dict (``lga_cpp.reaching.results.merge_results``) of ``paths``.
    ``write(out)``: results.json, table.md, fig5_curves.png and fig5_arm_*.png of the first trial."""

    paths: list = field(default_factory=list)
    data: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return self.data

    def report(self) -> str:
        """The per-trial markdown table (table.md)."""
        from ..reaching.results import trial_table

        return trial_table(self.data)

    def write(self, out, figures: bool = True) -> dict[str, Path]:
        paths = super().write(out, figures)
        paths["table"] = Path(out) / "table.md"
        paths["table"].write_text(self.report())
        return paths

    def write_figures(self, data: dict, out: Path) -> dict[str, Path]:
        from ..reaching.animation import write_reaching_gif
        from ..reaching.figures import plot_arm_snapshots, plot_curves

        paths = {"curves": plot_curves(data, out / "fig5_curves.png")}
        paths.update(plot_arm_snapshots(data, out))
        gif = write_reaching_gif(data, out / "fig5_reaching.gif")
        if gif is not None:
            paths["reaching_gif"] = gif
        return paths


def merge_runs(paths: Sequence) -> MergeResult:
    """Merge the results.json of several runs of one configuration: equal configs and distinct seeds,
    else ValueError naming the file."""
    from ..reaching.results import merge_results

    paths = [Path(p) for p in paths]
    return MergeResult(paths=paths, data=merge_results(paths))


# ------------------------------------------------------------------ CLI


def _diagnose(args: argparse.Namespace) -> int:
    import sys

    options = DiagnoseOptions(
        sectors=args.sectors,
        reward_gap=args.reward_gap,
        consistency=args.consistency,
        plots=args.plots,
        compare=None if args.compare is None else str(args.compare),
        epochs=args.epochs,
        per_sector=args.per_sector,
        pool=args.pool,
        postures=args.postures,
        seed=args.seed,
        window=args.window,
    )
    streamed = len(DiagnoseResult(options=options).probes) == 1  # one report: print it as it comes

    def emit(probe: str, text: str) -> None:
        sys.stdout.write(text)
        sys.stdout.flush()

    result = run_diagnose(args.run_dirs, options, emit=emit if streamed else None)
    if not streamed:
        sys.stdout.write(result.report())
    if args.out is not None:
        paths = result.write(args.out)
    else:  # the figures go next to the drawn trial's checkpoints, as the run's own figures
        paths = result.write_figures(None, _drawn_trial(result.run_dirs, options.seed)[0]) if options.plots else {}
    for p in paths.values():
        print(f"wrote {p}", file=sys.stderr)
    return 0


def _merge(args: argparse.Namespace) -> int:
    result = merge_runs(args.results)
    result.write(args.out)
    print(result.report(), end="")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "reach-diagnose",
        help="where and why reaching fails, from the checkpoints of `lga reach`",
        description="Continue every trial of a checkpointed `lga reach` run from its newest "
        "checkpoint (nothing is written back) and report where reaching fails. Without a probe "
        "flag: --sectors. The reports go to stdout and, with --out, to DIR/<probe>.txt.",
    )
    p.add_argument(
        "run_dirs", nargs="+", type=Path, metavar="RUN_DIR", help="the --out of `lga reach ... --checkpoint-every K`"
    )
    p.add_argument(
        "--sectors",
        action="store_true",
        help="hand contact, inverse error and fit residuals by object-angle sector and radius, and "
        "what the goal NRMSE is made of (with --plots also fig_sectors.png)",
    )
    p.add_argument(
        "--reward-gap",
        action="store_true",
        help="the reward of the noise-free reach against the best hand-on-object posture, by sector",
    )
    p.add_argument(
        "--consistency",
        action="store_true",
        help="g's inverse error against the learned f, and how far f puts a true reach from the goal",
    )
    p.add_argument(
        "--plots",
        action="store_true",
        help="fig_reward_landscape_seed-S.png, fig_goal_map_seed-S.png (trial --seed) and fig_model_counts.png",
    )
    p.add_argument(
        "--compare",
        nargs="?",
        const=DEFAULT_REFERENCE,
        type=Path,
        metavar="REFERENCE",
        help=f"each trial against a reference run (a results.json or run directory; default {DEFAULT_REFERENCE})",
    )
    p.add_argument("--epochs", type=int, default=5, help="epochs to continue each trial for --sectors (default 5)")
    p.add_argument(
        "--per-sector",
        type=int,
        default=None,
        metavar="N",
        help="samples per sector, evenly spaced in the epoch (default 40 for --reward-gap, 60 for --consistency)",
    )
    p.add_argument(
        "--pool",
        type=int,
        default=200_000,
        metavar="N",
        help="random postures to search for hand-on-object (--reward-gap, --consistency; default 200000)",
    )
    p.add_argument(
        "--postures",
        type=int,
        default=100_000,
        metavar="N",
        help="random postures of the reward landscape (--plots; default 100000)",
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="the trial the figures draw (default 0)")
    p.add_argument("--window", type=int, default=20, help="epochs of the --compare means (default 20)")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="DIR",
        help="also write DIR/<probe>.txt and DIR/diagnose.json, and the figures here "
        "(default: the RUN_DIR of the drawn trial)",
    )
    p.set_defaults(func=_diagnose)

    m = sub.add_parser(
        "reach-merge",
        help="merge the results.json of `lga reach` runs of one configuration",
        description="Merge the results.json of several `lga reach` runs of one configuration (e.g. "
        "seeds 0-1 and 2-4 run as two invocations) into OUT_DIR/results.json, with table.md and "
        "the figures of the merged set. Refuses other configurations and repeated seeds.",
    )
    m.add_argument("out", type=Path, metavar="OUT_DIR")
    m.add_argument("results", nargs="+", type=Path, metavar="RESULTS.json")
    m.set_defaults(func=_merge)
