"""lga_cpp.reaching.diagnostics: the continued trials of a run directory (nothing written back), the
probes' known properties (sector counts add up to the samples, d_any <= d_true, a run compared with
itself is equal), the reward landscape peaks at the object, and the figures are written."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _reaching_run import tiny_run

import lga_cpp
from lga_cpp.reaching.checkpoint import list_checkpoints, save_rotating
from lga_cpp.reaching.config import ReachingConfig, make_params
from lga_cpp.reaching.diagnostics import (
    ContinuedTrial,
    compare_runs,
    continued_trials,
    epoch_records,
    format_compare,
    format_latent_consistency,
    format_reward_gap,
    format_sector_diagnosis,
    latent_consistency,
    pick_contexts,
    plot_goal_map,
    plot_model_counts,
    plot_reward_landscape,
    plot_sectors,
    random_postures,
    reward_gap,
    reward_landscape,
    sector_diagnosis,
    trial_dirs,
    window_mean,
)
from lga_cpp.reaching.metrics import object_sectors


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    tiny_run(out)
    return out


@pytest.fixture(scope="module")
def pool():
    return random_postures(20_000)


def _bytes_of(run):
    return {p: p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}


def test_continued_trials_continue_every_trial_and_write_nothing_back(run):
    before = _bytes_of(run)
    trials = list(continued_trials(run, 2))
    assert [t.name for t in trials] == ["seed-0", "seed-1"]
    for t in trials:
        assert t.error is None and t.epoch == 6 and [r["epoch"] for r in t.records] == [7, 8]
        first = t.records[0]
        assert [r["epoch"] for r in t.advance(3)] == [7, 8, 9] and t.records[0] is first
        assert t.experiment.epochs == 9
    again = ContinuedTrial.load(run / "checkpoints" / "seed-1", 3)
    assert np.array_equal(again.records[2]["goal"], trials[1].records[2]["goal"])  # deterministic
    assert _bytes_of(run) == before
    with pytest.raises(ValueError, match="epochs must be >= 1"):
        next(continued_trials(run, 0))


def test_trial_dirs_and_torn_checkpoints_are_named(tmp_path, run):
    with pytest.raises(ValueError, match=r"RUN_DIR .*nowhere: no such directory"):
        trial_dirs(tmp_path / "nowhere")
    with pytest.raises(ValueError, match=r"no checkpoints/seed-\*/"):
        trial_dirs(tmp_path)
    torn = tmp_path / "checkpoints" / "seed-0"
    torn.mkdir(parents=True)
    src = list_checkpoints(run / "checkpoints" / "seed-0")[0]
    (torn / src.name).write_bytes(src.read_bytes()[:-10])
    (t,) = continued_trials(tmp_path)
    assert t.experiment is None and "no valid checkpoint" in t.error and "torn" in t.error
    with pytest.raises(ValueError, match="seed-0: no valid checkpoint"):
        t.require()


def test_sector_counts_add_up_to_the_samples(run):
    t = next(continued_trials(run, 2))
    d = sector_diagnosis(t.records, t.experiment.model_counts(), t.name, t.epoch)
    n = [r["n"] for r in d["sectors"]]
    assert sum(n) == d["samples"] == 1000 and 0 < sum(r["n"] for r in d["radii"]) <= 1000
    contact = np.concatenate([r["hand_contact"] for r in t.records]).mean()
    weighted = sum(r["n"] * r["hand_contact"] for r in d["sectors"] if r["n"]) / 1000
    assert weighted == pytest.approx(contact) and d["hand_contact"] == pytest.approx(contact)
    assert d["models"] == t.experiment.model_counts()
    text = format_sector_diagnosis(d).splitlines()
    assert text[0].startswith("seed-0: epochs 7-8, hand contact ") and f"models {d['models']}" in text[0]
    assert text[1].startswith(f"   goal NRMSE {d['goal_nrmse']:.3f} (affine in x*)")
    assert len(text) == 3 + 6 + 1 + len(d["radii"]) and text[3].split()[:3] == ["0-", "30", "deg"]
    assert format_sector_diagnosis({"trial": "seed-9", "error": "x: no valid checkpoint"}) == "x: no valid checkpoint\n"


def test_reward_gap_samples_evenly_per_sector(run, pool):
    t = next(continued_trials(run, 1))
    rec = t.records[0]
    rows = reward_gap(rec, t.experiment.params, pool, per_sector=4)
    prm = t.experiment.params
    angles = (prm.object_angle_min, prm.object_angle_max)  # the object region's sectors
    counts = np.bincount(object_sectors(rec["object"], 6, *angles), minlength=6)
    assert [r["sector"] for r in rows] == [k for k in range(6) if counts[k]]
    for r in rows:
        assert r["n"] == min(4, counts[r["sector"]]) and 0.0 <= r["hand"] + r["arm_only"] <= 1.0
        assert 0.0 <= r["r_reach"] <= 1.1
    all_rows = reward_gap(rec, t.experiment.params, pool, per_sector=10**6)
    assert [r["n"] for r in all_rows] == [int(c) for c in counts if c]
    hc = rec["hand_contact"] > 0
    sector = object_sectors(rec["object"], 6, *angles)
    assert [r["hand"] for r in all_rows] == pytest.approx([hc[sector == r["sector"]].mean() for r in all_rows])
    text = format_reward_gap("seed-0", rows).splitlines()
    assert text[0] == "seed-0: reward of the noise-free reach and the best hand-on-object reward minus it"
    assert len(text) == 2 + len(rows)
    # the labels are the region's sectors (the turned scene: -90° ... 90°), 30° each
    edges = np.degrees(np.linspace(*angles, 7))
    for r, line in zip(rows, text[2:]):
        assert (r["from_deg"], r["to_deg"]) == pytest.approx((edges[r["sector"]], edges[r["sector"] + 1]))
        assert line.startswith(f"   {r['from_deg']:4.0f}-{r['to_deg']:3.0f} deg")
    with pytest.raises(ValueError, match="per_sector must be >= 1"):
        reward_gap(rec, t.experiment.params, pool, per_sector=0)


def test_latent_consistency_any_posture_is_at_least_as_close_as_a_true_reach(run, pool):
    t = next(continued_trials(run, 1))
    c = latent_consistency(t.experiment, t.records[0], pool, per_sector=5)
    assert c["spread"] > 0 and c["rows"]
    for r in c["rows"]:
        assert 1 <= r["n"] <= 5 and r["d_inv"] >= 0
        assert np.isnan(r["d_true"]) or r["d_any"] <= r["d_true"] + 1e-12
    text = format_latent_consistency(t.name, t.epoch + 1, c).splitlines()
    assert text[0] == f"seed-0: epoch 7, latent spread {c['spread']:.3f}" and len(text) == 2 + len(c["rows"])
    prm = t.experiment.params
    edges = np.degrees(np.linspace(prm.object_angle_min, prm.object_angle_max, 7))
    for r, line in zip(c["rows"], text[2:]):
        assert (r["from_deg"], r["to_deg"]) == pytest.approx((edges[r["sector"]], edges[r["sector"] + 1]))
        assert line.startswith(f"   {r['from_deg']:4.0f}-{r['to_deg']:3.0f} deg")


def test_compare_of_a_run_with_itself_is_equal(run):
    records = epoch_records(run)
    assert sorted(records) == [0, 1] and epoch_records(run / "results.json") == records
    assert _checkpoint_records(run) == records  # the newest checkpoints of a finished run hold its records
    rows = compare_runs(records, records, window=3)
    assert [r["seed"] for r in rows] == [0, 1] and all(r["epoch"] == 6 for r in rows)
    for r in rows:
        assert r["run"] == r["reference"]
        assert r["run"][0] == pytest.approx(np.mean([e["hand_contact"] for e in records[r["seed"]][3:]]))
    text = format_compare(run, run / "results.json", 3, rows).splitlines()
    assert text[0] == f"{run} (reference {run / 'results.json'}; means over the last 3 epochs)"
    for line in text[2:]:
        cells = line.split()[2:]
        assert cells[0::2] == [c.strip("()") for c in cells[1::2]]
    missing = compare_runs(records, {0: records[0]}, window=3)
    assert np.isnan(missing[1]["reference"]).all()
    with pytest.raises(ValueError, match="window must be >= 1"):
        compare_runs(records, records, window=0)


def _checkpoint_records(run):
    from lga_cpp.reaching.checkpoint import latest_checkpoint

    return {int(d.name.split("-")[1]): latest_checkpoint(d)[0].meta["epochs"] for d in trial_dirs(run)}


def test_epoch_records_of_a_stopped_run_come_from_its_checkpoints(tmp_path):
    eps = [{"epoch": k, "hand_contact": h, "self_nrmse": 0.2, "goal_nrmse": 0.1} for k, h in ((1, 0.4), (2, 0.6))]
    save_rotating(tmp_path / "checkpoints" / "seed-3", 2, {"seed": 3, "epochs": eps}, b"x")
    assert epoch_records(tmp_path) == {3: eps}
    assert window_mean(eps, 2, 2) == pytest.approx((0.5, 0.2, 0.1))
    assert np.isnan(window_mean(eps, 9, 2)).all()  # no epoch in the window
    with pytest.raises(ValueError, match="neither results.json nor checkpoints"):
        epoch_records(tmp_path / "checkpoints")
    with pytest.raises(ValueError, match="nothing.json: no such results.json or run directory"):
        epoch_records(tmp_path / "nothing.json")


def test_reward_landscape_peaks_at_the_object():
    objects = np.array([[0.6, 0.3], [-0.2, 0.7]])
    L, edges = reward_landscape(objects, ReachingConfig(), n_postures=30_000, grid=20, seed=1)
    assert L.shape == (2, 20, 20) and edges[0] == -1.0 and edges[-1] == 1.0
    centres = 0.5 * (edges[:-1] + edges[1:])
    for land, o in zip(L, objects):
        row, col = np.unravel_index(np.nanargmax(land), land.shape)
        best = np.array([centres[col], centres[::-1][row]])  # row 0 is the top (largest y)
        assert np.linalg.norm(best - o) < 0.15, (best, o)
        assert np.nanmin(land) >= 0.0 and np.nanmax(land) <= 1.1
    assert np.isnan(L[0, 0, 0])  # corner (|hand| > 1)
    # the shoulder cell: reached with today's distal limits ±3π/4, not with ±π/2 (radius ≥ 1/3)
    assert np.isfinite(L[0, 10, 10])
    narrow = ([-np.pi, -np.pi / 2, -np.pi / 2], [np.pi, np.pi / 2, np.pi / 2])
    Ln, _ = reward_landscape(objects[:1], ReachingConfig(), n_postures=30_000, grid=20, seed=1, joint_limits=narrow)
    assert np.isnan(Ln[0, 10, 10])
    with pytest.raises(ValueError, match="n_postures must be >= 1"):
        reward_landscape(objects, ReachingConfig(), n_postures=0)


def test_figures_of_a_short_run(tmp_path):
    cfg = ReachingConfig(epoch_samples=250, replay_size=500, replay_passes=1)
    exp = lga_cpp.ReachingExperiment(make_params(cfg), seed=3)
    recs = [exp.run_epoch() for _ in range(3)]
    rec = recs[-1]
    worst, best = pick_contexts(rec)
    miss = np.linalg.norm(rec["inverse_hand"] - rec["object"], axis=1)
    assert miss[worst] >= miss[best]
    p1 = plot_reward_landscape(rec, tmp_path / "land.png", cfg, n_postures=5000, grid=16)
    p2 = plot_goal_map(rec, tmp_path / "goal.png")
    data = {
        "config": {"epoch_samples": 250},
        "trials": [{"seed": 3, "epochs": [{"epoch": r["epoch"], "models": dict(r["models"])} for r in recs]}],
    }
    p3 = plot_model_counts(data, tmp_path / "models.png")
    d = sector_diagnosis(recs[1:], exp.model_counts(), "seed-3", 1)
    p4 = plot_sectors([d, dict(d, trial="again")], tmp_path / "sectors.png", 1)
    for p in (p1, p2, p3, p4):
        b = p.read_bytes()
        assert b[:8] == b"\x89PNG\r\n\x1a\n" and len(b) > 5000, p
    json.dumps(d)  # plain data


def test_posture_pool_spans_the_joint_limits_it_is_given():
    d = ReachingConfig().distal_limit
    Q, H = random_postures(5000, seed=1)  # default: today's limits (distal ±3π/4)
    assert np.abs(Q[:, 1:]).max() > np.pi / 2 + 0.1 and np.abs(Q[:, 1:]).max() <= d
    narrow = ([-np.pi, -np.pi / 2, -np.pi / 2], [np.pi, np.pi / 2, np.pi / 2])
    Qn, Hn = random_postures(5000, seed=1, joint_limits=narrow)
    assert np.abs(Qn[:, 1:]).max() <= np.pi / 2
    np.testing.assert_allclose(Hn, lga_cpp.PlanarArm().hand(Qn))
    exp = lga_cpp.ReachingExperiment(make_params(ReachingConfig(distal_limit=1.0)), 0)
    Qe, _ = random_postures(2000, joint_limits=exp.joint_limits)
    assert np.abs(Qe[:, 1:]).max() <= 1.0
    with pytest.raises(ValueError):
        random_postures(10, joint_limits=([0.0, 0.0, 0.0], [-1.0, -1.0, -1.0]))


class _LinearGoal:
    """A stand-in experiment whose goal detection is ĥ(c) = J_o o + J_x x_{t−1} + 0.3 ε₁."""

    def __init__(self, jo, jx):
        self.jo, self.jx = np.asarray(jo), np.asarray(jx)

    def goal(self, c):
        return self.jo @ c[:2] + self.jx @ c[2:4] + 0.3 * c[4]


def test_previous_hand_gain_of_a_known_linear_goal_detection():
    from lga_cpp.reaching.diagnostics import previous_hand_gain

    jo = np.array([[0.0, -1.2], [1.1, 0.1]])
    jx = np.array([[-0.1, 0.4], [-0.2, 0.0]])
    C = np.random.default_rng(0).uniform(-1, 1, (7, 6))
    d = previous_hand_gain(_LinearGoal(jo, jx), C)
    np.testing.assert_allclose(d["gain"], np.linalg.solve(jo, jx), atol=1e-8)
    assert d["ratio"] == pytest.approx(np.linalg.norm(jx) / np.linalg.norm(jo), rel=1e-8) and d["contexts"] == 7
    zero = previous_hand_gain(_LinearGoal(jo, np.zeros((2, 2))), C)
    assert zero["ratio"] < 1e-9 and np.abs(zero["gain"]).max() < 1e-9
    assert np.isnan(previous_hand_gain(_LinearGoal(np.zeros((2, 2)), jx), C)["gain"]).all()  # J_o singular
    with pytest.raises(ValueError, match="contexts must be a non-empty"):
        previous_hand_gain(_LinearGoal(jo, jx), np.zeros((0, 6)))
    with pytest.raises(ValueError, match="step must be"):
        previous_hand_gain(_LinearGoal(jo, jx), C, step=0.0)


def test_previous_hand_gain_of_a_trial_matches_its_goal_detection(run):
    # x̂* ≈ D(o + A x_{t−1}): moving x_{t−1} by Δ and o by −AΔ leaves ĥ unchanged to first order,
    # so what remains shrinks with Δ², while moving x_{t−1} alone changes ĥ in proportion to Δ.
    from lga_cpp.reaching.diagnostics import previous_hand_gain

    t = next(continued_trials(run, 1))
    exp = t.experiment
    c = np.asarray(t.records[0]["context"])[100].copy()
    a = np.asarray(previous_hand_gain(exp, c[None, :])["gain"])
    g0 = np.asarray(exp.goal(c))

    def change(delta, compensate):
        moved = c.copy()
        moved[2:4] += delta
        if compensate:
            moved[:2] -= a @ delta
        return np.linalg.norm(np.asarray(exp.goal(moved)) - g0)

    big, small = np.array([1e-4, -2e-4]), np.array([1e-5, -2e-5])
    assert change(small, False) > 1e-9  # ĥ does depend on x_{t−1} here
    assert change(small, True) < 1e-2 * change(small, False)
    assert change(big, True) > 30 * change(small, True)  # second order
    assert change(big, False) == pytest.approx(10 * change(small, False), rel=1e-3)  # first order
