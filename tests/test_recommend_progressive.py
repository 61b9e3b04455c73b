"""The progressive protocol: refit on all earlier blocks from merged statistics, score the next block."""

from __future__ import annotations

import numpy as np
import pytest

from lga_cpp.cli import main
from lga_cpp.experiments.recommend import RecommendConfig, run_recommend
from lga_cpp.recommend import RecommenderMethods, log_nctr, model_recommend
from lga_cpp.recommend.log import read_log
from lga_cpp.recommend.progressive import time_blocks


def test_time_blocks():
    ts = np.array([100, 100, 150, 250, 260, 700])
    assert time_blocks(ts, 100) == [(0, 3), (3, 5), (5, 6)]  # [100,200) [200,300) (empty ones dropped) [700,800)
    assert time_blocks(ts, 1000) == [(0, 6)]
    assert time_blocks(np.zeros(0), 10) == []
    with pytest.raises(ValueError, match="timestamps must be non-decreasing"):
        time_blocks(np.array([2, 1]), 10)
    with pytest.raises(ValueError, match="seconds must be a number > 0, got 0"):
        time_blocks(ts, 0)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("prog")
    config = RecommendConfig(
        events=4000,
        components=2,
        protocols=("progressive", "held-out"),
        refit_every=21600.0,
        methods=("lga", "blr-svd", "pca-blr"),
        gauges=("ranking",),
        seed=3,
        out=str(out),
        plot=False,
        quiet=True,
    )
    return config, run_recommend(config)


def test_progressive_equals_refitting_on_every_earlier_block(run):
    config, result = run
    log = read_log(result.data["file"])
    blocks = time_blocks(log.timestamps, config.refit_every)
    assert len(blocks) == 4 and result.timings["progressive"]["n_refits"] == 3
    scored = log.subset(np.arange(blocks[1][0], len(log)))
    assert result.timings["progressive"]["n_eval_events"] == len(scored)
    # refit by hand on the raw events before each block: the merged statistics give the same choices
    chosen = {("blr-svd", 1): [], ("lga", 2): [], ("pca-blr", 1): []}
    for lo, hi in blocks[1:]:
        model = RecommenderMethods(n_components=2, methods=config.methods, gauges=("ranking",), random_state=3)
        model.fit(log.subset(np.arange(0, lo)))
        block = log.subset(np.arange(lo, hi))
        for method, n in chosen:
            key = next(k for k in model.policies_ if k[0] == method and k[3] == n)
            chosen[(method, n)].append(
                model_recommend(model.policies_[key], block.pool_indptr, block.pool_indices, contexts=block.contexts)
            )
    rows = {(r["method"], r["n"]): r for r in result.rows if r["protocol"] == "progressive"}
    for key, parts in chosen.items():
        want = log_nctr(scored, np.concatenate(parts))
        assert rows[key]["nctr"] == pytest.approx(want.nctr, rel=1e-12), key
        assert rows[key]["ci_low"] < want.nctr < rows[key]["ci_high"]
    refs = result.references["progressive"]
    assert refs["random"]["ci_low"] < 1.0 < refs["random"]["ci_high"]
    assert refs["oracle"]["nctr"] > refs["popularity"]["nctr"]


def test_cli_protocol_all_and_refit_every(tmp_path, capsys):
    code = main(
        [
            "recommend",
            "--events",
            "2000",
            "--components",
            "1",
            "--methods",
            "blr-svd",
            "--protocol",
            "all",
            "--refit-every",
            "43200",
            "--ridge",
            "auto",
            "--out",
            str(tmp_path),
            "--no-plot",
            "--quiet",
        ]
    )
    assert code == 0
    import json

    res = json.loads((tmp_path / "results.json").read_text())
    assert res["config"]["protocols"] == ["in-sample", "held-out", "progressive"]
    assert {r["protocol"] for r in res["rows"]} == {"in-sample", "held-out", "progressive"}
    search = res["fits"]["held-out"]["ridge_search"]
    assert search["chosen"] in search["grid"] and len(search["validation"]) == len(search["grid"])
    assert len(res["fits"]["progressive"]["ridge_per_refit"]) == 1
    with pytest.raises(SystemExit):
        main(["recommend", "--ridge", "lots", "--out", str(tmp_path)])
    assert "must be a number >= 0 or 'auto'" in capsys.readouterr().err
    with pytest.raises(ValueError, match="refit_every must be a number of seconds > 0"):
        run_recommend(RecommendConfig(events=100, refit_every=0.0, out=str(tmp_path), quiet=True))
