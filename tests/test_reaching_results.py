"""merge_results / trial_table: merged trials, summaries recomputed, refusal of mixed configs and
repeated seeds."""

from __future__ import annotations

import json

import pytest

from lga_cpp.reaching.results import merge_results, trial_table


def _run(path, seeds, radius=0.06):
    def ep(k, h):
        return {
            "epoch": k,
            "samples": 1000 * k,
            "self_nrmse": 0.2,
            "goal_nrmse": 0.1,
            "self_pc1_nrmse": 0.5,
            "goal_pc1_nrmse": 0.5,
            "hand_contact": h,
            "arm_contact": h,
            "mean_reward": 0.9,
            "models": {"h": 1, "f": 2, "ec": 3, "ea": 4, "g": 5},
        }

    data = {
        "config": {"gb_radius": radius, "epoch_samples": 1000, "trials": len(seeds)},
        "timings": {"wall_s": 1.0},
        "versions": {"lga_cpp": "x"},
        "trials": [{"seed": s, "epochs": [ep(1, 0.4), ep(2, 0.6 + 0.1 * s), ep(3, 0.95)]} for s in seeds],
    }
    path.write_text(json.dumps(data))
    return path


def test_merge_two_runs(tmp_path):
    a, b = _run(tmp_path / "a.json", [2, 3]), _run(tmp_path / "b.json", [0])
    m = merge_results([a, b])
    assert [t["seed"] for t in m["trials"]] == [0, 2, 3]
    assert m["config"]["trials"] == 3 and [r["seeds"] for r in m["runs"]] == [[2, 3], [0]]
    s = {x["seed"]: x for x in m["summary"]}
    assert s[0]["hand_contact_first_above_50"] == 2 and s[0]["hand_contact_first_above_90"] == 3
    assert s[3]["hand_contact_first_above_50"] == 2 and s[3]["hand_contact_first_above_90"] == 3
    t = trial_table(m)
    assert t.count("\n") == 2 + 3 and "| 2 | 3 |" in t


def test_merge_refuses_mixed_configs_and_repeated_seeds(tmp_path):
    a, b = _run(tmp_path / "a.json", [0]), _run(tmp_path / "b.json", [1], radius=0.15)
    with pytest.raises(ValueError, match=r"b.json: another configuration .*gb_radius"):
        merge_results([a, b])
    with pytest.raises(ValueError, match="seed 0 appears twice"):
        merge_results([a, a])
    with pytest.raises(ValueError, match="at least one"):
        merge_results([])


def test_merge_reads_a_field_an_older_results_json_lacks_as_its_default(tmp_path):
    # gb_replay_passes was added later; an older results.json (without it) ran with 0.
    old = _run(tmp_path / "old.json", [0])
    new = tmp_path / "new.json"
    d = json.loads(_run(new, [1]).read_text())
    d["config"]["gb_replay_passes"] = 0
    new.write_text(json.dumps(d))
    m = merge_results([old, new])
    assert m["config"]["gb_replay_passes"] == 0 and [t["seed"] for t in m["trials"]] == [0, 1]
    d["config"]["gb_replay_passes"] = 10
    new.write_text(json.dumps(d))
    with pytest.raises(ValueError, match=r"new.json: another configuration .*gb_replay_passes"):
        merge_results([old, new])


def test_compare_reads_finished_and_stopped_runs(tmp_path, capsys):
    # A finished variant (results.json) and a stopped one (checkpoints only) against a reference.
    from lga_cpp.cli import main
    from lga_cpp.reaching.checkpoint import save_rotating

    ref = _run(tmp_path / "results.json", [0, 1])
    (tmp_path / "done").mkdir()
    _run(tmp_path / "done" / "results.json", [1])
    stopped = json.loads(ref.read_text())["trials"][0]["epochs"][:2]
    save_rotating(tmp_path / "stopped" / "checkpoints" / "seed-0", 2, {"seed": 0, "epochs": stopped}, b"x")
    args = [str(tmp_path / "done"), str(tmp_path / "stopped"), "--compare", str(ref), "--window", "2"]
    assert main(["reach-diagnose", *args]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2].split()[:2] == ["1", "3"] and "0.825 (0.825)" in out[2]  # mean of 0.7, 0.95 at epochs 2-3
    assert out[5].split()[:2] == ["0", "2"] and "0.500 (0.500)" in out[5]  # mean of 0.4, 0.6 at epochs 1-2
    assert main(["reach-diagnose", str(tmp_path / "done"), "--compare", str(tmp_path / "nothing.json")]) == 2


def test_summary_pools_the_sectors_of_the_last_100_epochs():
    import numpy as np

    from lga_cpp.reaching.results import summarise_trial

    def ep(k, n, hits):
        return {
            "epoch": k,
            "samples": k,
            "hand_contact": sum(hits) / sum(n),
            "arm_contact": 1.0,
            "sector_samples": n,
            "sector_hand_contacts": hits,
            "models": {"h": 1, "f": 2, "ec": 3, "ea": 4, "g": 5},
        }

    # 150 epochs; over the last 100, sector 0 has 150 contacts in 300 samples (0.5) and sector 1
    # 450 in 500 (0.9); the first 50 (no contact) are left out.
    epochs = [ep(k, [1, 1], [0, 0]) for k in range(1, 51)]
    epochs += [ep(k, [3, 10], [1, 9]) if k % 2 else ep(k, [3, 0], [2, 0]) for k in range(51, 151)]
    s = summarise_trial({"seed": 0, "epochs": epochs})
    assert s["last100"]["sector_hand_contact"] == pytest.approx([0.5, 0.9])
    assert s["last100"]["sector_share"] == pytest.approx([300 / 800, 500 / 800])
    assert s["last100"]["hand_contact_sector_min"] == pytest.approx(0.5)
    assert s["last100_mean"]["hand_contact"] == pytest.approx(np.mean([e["hand_contact"] for e in epochs[50:]]))
    t = trial_table({"summary": [s]})
    assert "| 0 | 150 |" in t and " / 0.500 |" in t
