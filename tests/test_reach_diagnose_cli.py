"""`lga reach-diagnose` and `lga reach-merge` on a tiny checkpointed run: the probes of one pass equal
the probes run alone, the reports go to stdout and DIR/<probe>.txt, figures are written, and bad
input ends in `lga COMMAND: error: ...` with exit status 2."""

from __future__ import annotations

import json
import shutil

import pytest
from _reaching_run import tiny_run

from lga_cpp.cli import build_parser, main
from lga_cpp.experiments.reach_diagnose import DiagnoseOptions, DiagnoseResult, MergeResult, merge_runs, run_diagnose
from lga_cpp.experiments.result import ExperimentResult

SMALL = ["--pool", "5000", "--per-sector", "5"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    tiny_run(out)
    return out


def _lga(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def test_sub_commands_are_discovered():
    names = build_parser()._subparsers._group_actions[0].choices
    assert "reach-diagnose" in names and "reach-merge" in names


def test_default_probe_is_sectors_and_out_holds_stdout(run, tmp_path, capsys):
    rc, out, _ = _lga(capsys, "reach-diagnose", run, "--epochs", "2")
    assert rc == 0 and out.startswith("seed-0: epochs 7-8, hand contact ")
    assert out.count("   object angle ") == 2 and out.count("|dh/dx_(t-1)| / |dh/do| ") == 2
    rc, out2, err = _lga(capsys, "reach-diagnose", run, "--sectors", "--epochs", "2", "--out", tmp_path)
    assert rc == 0 and out2 == out and (tmp_path / "sectors.txt").read_text() == out
    assert f"wrote {tmp_path / 'sectors.txt'}" in err
    result = run_diagnose([run], DiagnoseOptions(epochs=2))
    assert isinstance(result, DiagnoseResult) and isinstance(result, ExperimentResult)
    assert result.text("sectors") == result.report() == out and result.probes == ["sectors"]
    assert json.loads((tmp_path / "diagnose.json").read_text())["sectors"] == json.loads(json.dumps(result.sectors))


def test_one_pass_equals_each_probe_alone(run, tmp_path, capsys):
    # The one-epoch probes run on the first continued epoch, the sector tables on all of them: the
    # reports of one pass are those of each probe run alone.
    alone = {}
    for flag, name in (("--sectors", "sectors"), ("--reward-gap", "reward_gap"), ("--consistency", "consistency")):
        rc, alone[name], _ = _lga(capsys, "reach-diagnose", run, flag, "--epochs", "2", *SMALL)
        assert rc == 0
    rc, out, _ = _lga(
        capsys, "reach-diagnose", run, "--sectors", "--reward-gap", "--consistency", "--epochs", "2", *SMALL,
        "--out", tmp_path,
    )  # fmt: skip
    assert rc == 0
    for name, text in alone.items():
        assert (tmp_path / f"{name}.txt").read_text() == text
    assert out == alone["sectors"] + alone["reward_gap"] + alone["consistency"]  # one report after the other
    data = json.loads((tmp_path / "diagnose.json").read_text())
    assert [d["trial"] for d in data["sectors"]] == ["seed-0", "seed-1"] and len(data["consistency"]) == 2
    assert data["reward_gap"][1]["rows"][0]["n"] == 5 and data["options"]["pool"] == 5000
    assert alone["reward_gap"].count("reward of the noise-free reach") == 2
    assert alone["consistency"].splitlines()[0].startswith("seed-0: epoch 7, latent spread ")


def test_per_sector_defaults_differ_per_probe(run, capsys):
    small = ["--pool", "3000"]
    _, gap, _ = _lga(capsys, "reach-diagnose", run, "--reward-gap", *small)
    _, cons, _ = _lga(capsys, "reach-diagnose", run, "--consistency", *small)
    gap_n = [int(line.split("deg")[1].split()[0]) for line in gap.splitlines() if "deg" in line]
    cons_n = [int(line.split("deg")[1].split()[0]) for line in cons.splitlines() if "deg" in line]
    assert max(gap_n) == 40 and max(cons_n) == 60  # 500 samples per epoch: sectors have more


def test_plots_write_the_figures(run, tmp_path, capsys):
    rc, out, err = _lga(
        capsys, "reach-diagnose", run, "--plots", "--sectors", "--seed", "1", "--epochs", "2", "--postures", "3000",
        "--out", tmp_path,
    )  # fmt: skip
    assert rc == 0 and out.startswith("seed-0: epochs 7-8")
    names = ["fig_reward_landscape_seed-1.png", "fig_goal_map_seed-1.png", "fig_model_counts.png", "fig_sectors.png"]
    for name in names:
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"wrote {tmp_path / name}" in err
    # Without --out the figures go next to the checkpoints of the drawn trial's run, nothing else.
    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    rc, out, _ = _lga(capsys, "reach-diagnose", copy, "--plots", "--seed", "1", "--postures", "3000")
    added = {p.name for p in copy.iterdir()} - {p.name for p in run.iterdir()}
    assert rc == 0 and out == "" and added == set(names[:3])
    rc, _, err = _lga(capsys, "reach-diagnose", run, "--plots", "--seed", "7", "--out", tmp_path)
    assert rc == 2 and err.startswith("lga reach-diagnose: error: --seed 7: ") and "seed-7" in err


def test_compare_reports_the_reference_against_itself_as_equal(run, capsys):
    for ref in (run, run / "results.json"):
        rc, out, _ = _lga(capsys, "reach-diagnose", run, "--compare", ref, "--window", "3")
        lines = out.splitlines()
        assert rc == 0 and lines[0] == f"{run} (reference {ref}; means over the last 3 epochs)"
        assert [line.split()[:2] for line in lines[2:]] == [["0", "6"], ["1", "6"]]
        for line in lines[2:]:
            cells = line.split()[2:]
            assert cells[0::2] == [c.strip("()") for c in cells[1::2]]
    rc, _, err = _lga(capsys, "reach-diagnose", run, "--compare", run / "nothing.json")
    assert (
        rc == 2
        and err
        == f"lga reach-diagnose: error: --compare {run / 'nothing.json'}: no such results.json or run directory\n"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["{tmp}/missing"], "RUN_DIR {tmp}/missing: no such directory"),
        (["{tmp}"], "RUN_DIR {tmp}: no checkpoints/seed-*/"),
        (["{run}", "--epochs", "0"], "--epochs must be >= 1, got 0"),
        (["{run}", "--reward-gap", "--pool", "0"], "--pool must be >= 1, got 0"),
        (["{run}", "--consistency", "--per-sector", "0"], "--per-sector must be >= 1, got 0"),
        (["{run}", "--compare", "{run}", "--window", "0"], "--window must be >= 1, got 0"),
    ],
)
def test_bad_input_is_one_error_line_and_status_2(run, tmp_path, capsys, monkeypatch, args, message):
    monkeypatch.delenv("LGA_TRACEBACK", raising=False)
    fill = {"tmp": tmp_path, "run": run}
    rc, out, err = _lga(capsys, "reach-diagnose", *[a.format(**fill) for a in args])
    assert rc == 2 and out == "" and err.startswith("lga reach-diagnose: error: " + message.format(**fill))
    assert err.count("\n") == 1


def test_a_trial_without_a_valid_checkpoint(run, tmp_path, capsys):
    # --sectors names it and goes on with the other trials; the one-epoch probes refuse.
    bad = tmp_path / "bad"
    (bad / "checkpoints" / "seed-0").mkdir(parents=True)
    (bad / "checkpoints" / "seed-0" / "ckpt-00000001.lgack").write_bytes(b"LGACKPT1 torn")
    rc, out, _ = _lga(capsys, "reach-diagnose", bad, run, "--epochs", "1")
    lines = out.splitlines()
    assert rc == 0 and "seed-0: no valid checkpoint" in lines[0] and lines[1].startswith("seed-0: epochs 7-7")
    rc, _, err = _lga(capsys, "reach-diagnose", bad, run, "--reward-gap", *SMALL)
    assert rc == 2 and "seed-0: no valid checkpoint" in err


def test_merge_joins_trials_and_refuses_other_configs(tmp_path, capsys):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    tiny_run(a, trials=1, seed=0)
    tiny_run(b, trials=1, seed=1)
    tiny_run(c, trials=1, seed=2, gb_sigma=0.3)
    rc, out, _ = _lga(capsys, "reach-merge", tmp_path / "m", b / "results.json", a / "results.json")
    assert rc == 0 and out == (tmp_path / "m" / "table.md").read_text() and out.count("\n") == 2 + 2
    merged = json.loads((tmp_path / "m" / "results.json").read_text())
    trials = {s: json.loads((d / "results.json").read_text())["trials"][0] for s, d in ((0, a), (1, b))}
    assert [t["seed"] for t in merged["trials"]] == [0, 1] and merged["trials"] == [trials[0], trials[1]]
    result = merge_runs([b / "results.json", a / "results.json"])
    assert isinstance(result, MergeResult) and isinstance(result, ExperimentResult)
    assert merged == result.to_dict() and result.report() == out
    assert (tmp_path / "m" / "fig5_curves.png").exists() and (tmp_path / "m" / "fig5_arm_late.png").exists()
    assert (tmp_path / "m" / "fig5_reaching.gif").read_bytes()[:6] == b"GIF89a"  # redrawn from the snapshots
    rc, _, err = _lga(capsys, "reach-merge", tmp_path / "n", a / "results.json", c / "results.json")
    assert rc == 2 and err.startswith(f"lga reach-merge: error: {c / 'results.json'}: another configuration")
    assert "gb_sigma" in err and not (tmp_path / "n").exists()
    rc, _, err = _lga(capsys, "reach-merge", tmp_path / "n", a / "results.json", a / "results.json")
    assert rc == 2 and "seed 0 appears twice" in err
