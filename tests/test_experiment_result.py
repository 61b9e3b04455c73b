"""The one result type of the drivers: to_dict() (the JSON record, its keys as the files have them),
write(out) (atomic JSON and the figures, the paths returned) and report(); the provenance helper."""

from __future__ import annotations

import json

import pytest

from lga_cpp.experiments.demo import DemoConfig, DemoResult, run_demo
from lga_cpp.experiments.reaching import ReachingResult, run_reaching
from lga_cpp.experiments.recommend import RecommendConfig, RecommendResult, run_recommend
from lga_cpp.experiments.result import ExperimentResult, versions, write_json
from lga_cpp.reaching.config import ReachingConfig


def _written(paths) -> dict:
    data = json.loads(paths["results"].read_text())
    assert not list(paths["results"].parent.glob("*.tmp"))  # written through a renamed temporary file
    return data


def test_versions_name_the_package_and_the_numerical_libraries():
    import lga_cpp

    v = versions()
    assert set(v) == {"lga_cpp", "python", "numpy", "scipy", "scikit-learn", "platform"}
    assert v["lga_cpp"] == lga_cpp.__version__


def test_write_json_replaces_the_file_atomically(tmp_path):
    path = tmp_path / "r.json"
    path.write_text("old")
    import numpy as np

    assert write_json({"a": np.int64(3), "b": [np.float64(0.5)]}, path) == path
    assert json.loads(path.read_text()) == {"a": 3, "b": [0.5]}
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]
    with pytest.raises(TypeError, match="abstract"):
        ExperimentResult()  # a driver's result must say what it records and reports


def test_demo_result(tmp_path):
    result = run_demo(DemoConfig(n_events=3000, n_features=4, n_actions=3, true_rank=2))
    assert isinstance(result, DemoResult) and isinstance(result, ExperimentResult)
    paths = result.write(tmp_path)
    assert set(paths) == {"results"} and paths["results"].name == "demo.json"
    data = _written(paths)
    assert data == json.loads(json.dumps(result.to_dict()))
    assert set(data) == {"config", "singular_values", "fit_rmse", "rows", "timings"}
    assert [r["n"] for r in data["rows"]] == list(range(len(data["rows"])))
    assert result.report().startswith("batch LGA demo: 3000 events")


def test_recommend_result(tmp_path):
    config = RecommendConfig(
        events=2000,
        components=1,
        methods=("lga", "blr-svd"),
        gauges=("ranking",),
        protocols=("in-sample",),
        out=str(tmp_path),
        quiet=True,
    )
    result = run_recommend(config)
    assert isinstance(result, RecommendResult) and isinstance(result, ExperimentResult)
    assert not (tmp_path / "results.json").exists()  # run_recommend computes; write() writes
    paths = result.write(figures=False)  # into config.out
    assert set(paths) == {"results"}
    data = _written(paths)
    assert set(data) == {
        "experiment",
        "config",
        "seed",
        "data",
        "rows",
        "references",
        "fits",
        "timings",
        "versions",
        "nctr_definition",
    }
    assert data["experiment"] == "recommend" and data["config"]["methods"] == ["lga", "blr-svd"]
    assert {(r["method"], r["n"]) for r in data["rows"]} == {("lga", 0), ("lga", 1), ("blr-svd", 0), ("blr-svd", 1)}
    assert "nCTR, in-sample (2000 events scored)" in result.report()
    assert set(result.write(tmp_path / "again")) == {"results", "figure"}  # config.plot: the figure too


def test_reaching_result(tmp_path):
    cfg = ReachingConfig(samples=500, trials=1, epoch_samples=250, replay_size=1000, replay_passes=2)
    result = run_reaching(cfg, seed=2)
    assert isinstance(result, ReachingResult) and isinstance(result, ExperimentResult)
    paths = result.write(tmp_path, figures=False)
    assert set(paths) == {"results", "table"}  # the per-trial table is text, written without figures too
    assert paths["table"].read_text().startswith("| seed |")
    data = _written(paths)
    assert set(data) == {"experiment", "config", "seed", "timings", "versions", "summary", "trials"}
    assert data["trials"][0]["epochs"] == json.loads(json.dumps(result.trials[0]["epochs"]))
    assert result.report().startswith("seed 2: epochs 2")
