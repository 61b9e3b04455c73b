"""lga_cpp.ReachingExperiment and run_reaching: determinism, learning, state, parameters."""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest

import lga_cpp
from lga_cpp.experiments.reaching import run_reaching, run_trial
from lga_cpp.reaching.config import ReachingConfig, make_params
from lga_cpp.reaching.results import summarise_trial

# A reduced consolidation keeps the tests fast; the shipped default stays the paper's (checked below).
FAST = dict(epoch_samples=500, replay_size=2000, replay_passes=2)


def test_config_defaults_equal_the_cpp_defaults_and_the_paper():
    cfg = ReachingConfig()
    cpp = lga_cpp.ReachingParams()
    for name in lga_cpp.ReachingParams.field_names:
        assert getattr(cfg, name) == pytest.approx(getattr(cpp, name)), name
    assert (cfg.samples, cfg.trials, cfg.epoch_samples, cfg.replay_size, cfg.replay_passes) == (
        10**6,
        5,
        1000,
        10_000,
        10,
    )
    assert (cfg.eta_d, cfg.eta_c, cfg.epsilon, cfg.gb_eta, cfg.gb_sigma) == (0.015, 0.005, 0.05, 0.02, 0.15)
    assert (cfg.radius_h, cfg.radius_f, cfg.radius_ec, cfg.radius_ea) == (2.0, 0.25, 0.5, 0.5)
    assert cfg.consolidation is True
    # The turned scene with its home posture and the distal limits ±3π/4 (docs/design/reaching.md §1)
    assert (cfg.object_angle_min, cfg.object_angle_max) == (-math.pi / 2, math.pi / 2)
    assert (cfg.home_q1, cfg.home_q2, cfg.home_q3) == (-math.pi / 4, math.pi / 4, math.pi / 4)  # hand at 0°
    assert cfg.distal_limit == 3 * math.pi / 4 and cfg.object_angle_exponent == 0.5
    # the hand disk brighter than the segments, with the scene's C (docs/design/reaching.md §2, §3)
    assert cfg.hand_intensity == 1.0 and cfg.reward_normaliser == lga_cpp.REACHING_REWARD_NORMALISER == 0.8564
    assert cfg.gb_replay_passes == 0  # g is not consolidated (the paper; an option, see docs/reaching.md)
    # fast-changing exploratory noise (docs/design/reaching.md §14); GoalBabbling's own default stays 0.1
    assert cfg.gb_sigma_delta_ratio == lga_cpp.REACHING_SIGMA_DELTA_RATIO == 10.0
    # the paper's radius of g (docs/design/reaching.md §14); GoalBabbling's own default stays 0.06
    assert cfg.gb_radius == lga_cpp.GoalBabbling.PAPER_RADIUS == 0.15
    assert lga_cpp.ReachingParams().gb_radius == 0.15


def test_config_fields_are_the_cpp_fields_in_order_with_the_same_defaults():
    # ReachingConfig mirrors lga_cpp.ReachingParams (generated from one list in C++): the same names in
    # the same order (plus the driver's samples and trials), each default equal and of the same type.
    fields = [f for f in dataclasses.fields(ReachingConfig) if f.name not in {"samples", "trials"}]
    assert [f.name for f in fields] == list(lga_cpp.ReachingParams.field_names)
    cpp = lga_cpp.ReachingParams()
    for f in fields:
        assert f.default == getattr(cpp, f.name), f.name
        assert type(f.default) is type(getattr(cpp, f.name)), f.name


def test_short_run_is_deterministic_and_goal_detection_improves():
    cfg = ReachingConfig(samples=30 * 500, trials=1, **FAST)
    a = run_reaching(cfg, seed=3)
    b = run_reaching(cfg, seed=3)
    ea, eb = a.trials[0]["epochs"], b.trials[0]["epochs"]
    assert len(ea) == 30
    assert ea == eb  # bit-identical metrics (floats compared exactly)
    goal = [e["goal_nrmse"] for e in ea]
    assert np.mean(goal[-5:]) < goal[0] - 0.1, goal
    assert all(0.0 <= e["hand_contact"] <= e["arm_contact"] + 1e-12 <= 1.0 + 1e-12 for e in ea)
    assert ea[-1]["samples"] == 15_000 and ea[-1]["models"]["ec"] > ea[0]["models"]["ec"]
    s = summarise_trial(a.trials[0])
    assert s["epochs"] == 30 and s["final"]["goal_nrmse"] == ea[-1]["goal_nrmse"]
    c = run_reaching(dataclasses.replace(cfg, samples=4 * 500), seed=4)
    assert c.trials[0]["epochs"][0] != ea[0]  # another seed, another run


def test_epoch_arrays_and_state_round_trip():
    p = make_params(ReachingConfig(**FAST))
    e = lga_cpp.ReachingExperiment(p, seed=8)
    r = e.run_epoch()
    n = 500
    assert r["context"].shape == (n, 6) and r["goal"].shape == (n, 2) and r["inverse_action"].shape == (n, 3)
    assert r["hand_contact"].dtype == np.bool_ and r["hand_contact"].shape == (n,)
    np.testing.assert_array_equal(r["context"][:, :2], r["object"])
    np.testing.assert_array_equal(r["context"][1:, 2:4], r["hand"][:-1])
    # The goal of the record is ĥ(c) of the model used at that time: for the last sample, after the
    # epoch's updates, it differs only a little from the current ĥ.
    assert np.linalg.norm(e.goal(r["context"][-1]) - r["goal"][-1]) < 0.1
    state = e.save()
    f = lga_cpp.ReachingExperiment.from_bytes(state)
    g = pickle.loads(pickle.dumps(e))
    r1, r2, r3 = e.run_epoch(), f.run_epoch(), g.run_epoch()
    for k in ("reward", "goal", "outcome", "inverse_action"):
        np.testing.assert_array_equal(r1[k], r2[k])
        np.testing.assert_array_equal(r1[k], r3[k])
    with pytest.raises(ValueError, match="ReachingExperiment"):
        f.load(state[: len(state) // 3])


@pytest.mark.parametrize(
    "override,match",
    [
        ({"object_r_min": -0.2}, "object_r_min"),
        ({"radius_h": 0.0}, "radius_h"),
        ({"latent_dim": 3}, "latent_dim must be 2"),
        ({"epoch_samples": 0}, "epoch_samples"),
        ({"samples": 0}, "samples must be a positive"),
        ({"samples": 10, "epoch_samples": 100}, "at least one epoch"),
        ({"trials": 0}, "trials"),
        ({"distal_limit": 0.0}, "distal_limit"),
        ({"object_angle_exponent": -1.0}, "object_angle_exponent"),
        ({"hand_intensity": -0.5}, "hand_intensity must be finite and >= 0"),
    ],
)
def test_bad_parameters_raise(override, match):
    with pytest.raises(ValueError, match=match):
        run_reaching(ReachingConfig(**{"samples": 1000, "trials": 1, **override}))


def test_bad_driver_arguments_raise(tmp_path):
    cfg = ReachingConfig(samples=500, trials=1, **FAST)
    with pytest.raises(ValueError, match="workers"):
        run_reaching(cfg, workers=0)
    with pytest.raises(ValueError, match="output directory"):
        run_reaching(cfg, checkpoint_every=1)
    with pytest.raises(ValueError, match="context|c must have"):
        lga_cpp.ReachingExperiment().goal(np.zeros(5))


def test_parallel_workers_and_dask_give_the_serial_results():
    from dask.distributed import LocalCluster

    cfg = ReachingConfig(samples=1000, trials=2, epoch_samples=250, replay_size=500, replay_passes=1)
    ref = run_reaching(cfg, seed=1)
    par = run_reaching(cfg, seed=1, workers=2)
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        dsk = run_reaching(cfg, seed=1, scheduler=cluster.scheduler_address)
    for other in (par, dsk):
        assert [t["seed"] for t in other.trials] == [1, 2]
        assert [t["epochs"] for t in other.trials] == [t["epochs"] for t in ref.trials]


def test_resume_from_a_checkpoint_that_predates_a_config_field(tmp_path):
    # A checkpoint written before gb_replay_passes existed (no such key in its config) belongs to a
    # run with gb_replay_passes = 0: resuming it continues that run exactly.
    from lga_cpp.reaching.checkpoint import latest_checkpoint, list_checkpoints, save_rotating

    cfg = ReachingConfig(samples=2 * 250, trials=1, epoch_samples=250, replay_size=500, replay_passes=1)
    ck = tmp_path / "ck"
    run_trial(cfg, 5, str(ck), checkpoint_every=1)
    old, _ = latest_checkpoint(ck)
    del old.meta["config"]["gb_replay_passes"]
    for p in list_checkpoints(ck):
        p.unlink()
    save_rotating(ck, old.epoch, old.meta, old.state)
    longer = dataclasses.replace(cfg, samples=3 * 250)
    resumed = run_trial(longer, 5, str(ck), checkpoint_every=1, resume=True)
    assert resumed["timings"]["resumed_from_epoch"] == 2
    assert resumed["epochs"] == run_trial(longer, 5)["epochs"]
    with pytest.raises(ValueError, match="another configuration"):
        run_trial(dataclasses.replace(longer, gb_replay_passes=1), 5, str(ck), checkpoint_every=1, resume=True)


def test_distal_limit_bounds_the_executed_actions_and_the_clipped_share():
    cfg = ReachingConfig(samples=2 * 250, trials=1, epoch_samples=250, replay_size=500, replay_passes=1)
    for limit in (math.pi / 4, 3 * math.pi / 4):
        c = dataclasses.replace(cfg, distal_limit=limit)
        exp = lga_cpp.ReachingExperiment(make_params(c), 4)
        lower, upper = exp.joint_limits
        np.testing.assert_allclose(lower, [-math.pi, -limit, -limit])
        np.testing.assert_allclose(upper, [math.pi, limit, limit])
        a = exp.run_epoch()["action"]
        assert np.all(np.abs(a[:, 1:]) <= limit + 1e-15)
    tight = run_trial(dataclasses.replace(cfg, distal_limit=math.pi / 4), 4)["epochs"]
    wide = run_trial(dataclasses.replace(cfg, distal_limit=3 * math.pi / 4), 4)["epochs"]
    # a_home = (., π/4, π/4) lies on the limits ±π/4: most explored actions leave them there.
    assert all(e["clipped_share"] > 0.5 for e in tight), tight
    assert all(e["clipped_share"] < 0.1 for e in wide), wide
    assert all(sum(e["sector_samples"]) == 250 for e in wide)


def _tag(t: str) -> bytes:
    import struct

    return struct.pack("<Q", len(t)) + t.encode()


def _params_span(state: bytes) -> tuple[int, int]:
    """Where the params of a format-4 state start and end (they follow the tag)."""
    assert state.startswith(_tag("ReachingExperiment/4"))
    sizes = [1 if isinstance(getattr(ReachingConfig(), n), bool) else 8 for n in lga_cpp.ReachingParams.field_names]
    p0 = len(_tag("ReachingExperiment/4"))
    return p0, p0 + sum(sizes)


def _as_format_3(state: bytes) -> bytes:
    """A format-4 state of an experiment with the legacy hand_intensity (0.5), rewritten as the
    format-3 state the same experiment gave before the field existed: tag ReachingExperiment/3,
    without the last double of the params."""
    p0, p1 = _params_span(state)
    return _tag("ReachingExperiment/3") + state[p0 : p1 - 8] + state[p1:]


def _as_format_2(state: bytes) -> bytes:
    """A format-4 state of an experiment with the legacy distal_limit, object_angle_exponent and
    hand_intensity, rewritten as the format-2 state the same experiment gave before those fields
    existed: tags ReachingExperiment/2 and ObjectMotion/1, without the three fields."""
    p0, p1 = _params_span(state)  # the new fields are the last three doubles of the params
    om = p1 + 8  # after the seed: ObjectMotion/2, then r_min, r_max, angle_min, angle_max, speed, angle_exponent
    assert state[om:].startswith(_tag("ObjectMotion/2"))
    body = om + len(_tag("ObjectMotion/2"))
    return (
        _tag("ReachingExperiment/2")
        + state[p0 : p1 - 24]
        + state[p1:om]
        + _tag("ObjectMotion/1")
        + state[body : body + 40]
        + state[body + 48 :]
    )


def test_a_state_of_format_3_loads_with_the_hand_at_the_arms_intensity():
    # A state saved before hand_intensity existed drew the hand at the segments' 0.5.
    cfg = ReachingConfig(**FAST, hand_intensity=0.5)
    exp = lga_cpp.ReachingExperiment(make_params(cfg), 3)
    exp.run_epoch()
    old = _as_format_3(exp.save())
    loaded = lga_cpp.ReachingExperiment.from_bytes(old)
    assert loaded.params.hand_intensity == 0.5
    assert loaded.save() == exp.save()
    np.testing.assert_array_equal(loaded.run_epoch()["goal"], exp.run_epoch()["goal"])
    bright = lga_cpp.ReachingExperiment(make_params(dataclasses.replace(cfg, hand_intensity=1.0)), 3)
    with pytest.raises(ValueError, match="different ReachingParams"):
        bright.load(old)


def test_a_state_of_format_2_loads_with_the_legacy_arm_and_motion():
    # A state saved before distal_limit and object_angle_exponent existed is one of the ±π/2 arm
    # and the uniform target angle: it loads with those values, and only into such an experiment.
    cfg = ReachingConfig(**FAST, distal_limit=math.pi / 2, object_angle_exponent=1.0, hand_intensity=0.5)
    exp = lga_cpp.ReachingExperiment(make_params(cfg), 2)
    exp.run_epoch()
    old = _as_format_2(exp.save())
    loaded = lga_cpp.ReachingExperiment.from_bytes(old)
    assert loaded.params.distal_limit == math.pi / 2 and loaded.params.object_angle_exponent == 1.0
    assert loaded.save() == exp.save()
    np.testing.assert_array_equal(loaded.run_epoch()["goal"], exp.run_epoch()["goal"])
    wide = lga_cpp.ReachingExperiment(make_params(dataclasses.replace(cfg, distal_limit=3 * math.pi / 4)), 2)
    with pytest.raises(ValueError, match="different ReachingParams"):
        wide.load(old)


@pytest.mark.parametrize("hand_intensity", [0.5, 1.0])
def test_experiment_reward_is_the_loops_reward(hand_intensity):
    # The probes' reward (experiment_reward) scores the executed actions exactly as the C++ loop did.
    from lga_cpp.reaching.perception import experiment_reward

    cfg = ReachingConfig(**FAST, hand_intensity=hand_intensity, reward_normaliser=0.7)
    exp = lga_cpp.ReachingExperiment(make_params(cfg), 5)
    rec = exp.run_epoch()
    for params in (cfg, exp.params):
        r = experiment_reward(params).rewards(rec["action"], rec["object"])
        np.testing.assert_array_equal(r, rec["reward"])
    other = dataclasses.replace(cfg, hand_intensity=1.5 - hand_intensity)
    assert not np.array_equal(experiment_reward(other).rewards(rec["action"], rec["object"]), rec["reward"])
