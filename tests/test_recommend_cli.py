"""`lga recommend` end to end on a tiny seeded simulated day: results.json schema, the figure."""

from __future__ import annotations

import json

import pytest

from lga_cpp.cli import main
from lga_cpp.experiments.recommend import RecommendConfig, run_recommend

ROW_KEYS = {"method", "protocol", "gauge", "solver", "n", "nctr", "ci_low", "ci_high"}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec")
    code = main(
        [
            "recommend",
            "--events",
            "3000",
            "--components",
            "2",
            "--gauge",
            "ranking",
            "--seed",
            "5",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    return code, out


def test_cli_writes_valid_results_and_a_png(run):
    code, out = run
    assert code == 0
    res = json.loads((out / "results.json").read_text())
    assert res["seed"] == 5 and res["data"]["n_events"] == 3000 and res["data"]["n_articles"] >= 20
    assert set(res["references"]) == {"in-sample", "held-out"}
    for ref in res["references"].values():
        assert set(ref) == {"random", "popularity", "oracle"}
        for v in ref.values():
            assert v["ci_low"] <= v["nctr"] <= v["ci_high"]
    rows = res["rows"]
    assert rows and all(set(r) == ROW_KEYS for r in rows)
    seen = {(r["method"], r["protocol"], r["n"]) for r in rows}
    for method in ("lga", "lga-no-cost", "blr-svd", "pca-qr", "pca-blr"):
        for protocol in ("in-sample", "held-out"):
            for n in (0, 1, 2):
                assert (method, protocol, n) in seen
    assert all(r["gauge"] == "ranking" for r in rows if r["method"].startswith("lga"))
    assert all(r["ci_low"] <= r["nctr"] <= r["ci_high"] for r in rows)
    assert {"total_s", "load", "in-sample", "held-out"} <= set(res["timings"])
    assert "lga_cpp" in res["versions"]
    h = res["timings"]["held-out"]
    assert h["n_fit_events"] == 2000 and h["n_eval_events"] == 1000
    png = (out / "fig3_nctr.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_bad_configs_raise_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="unknown protocol 'loo'"):
        run_recommend(RecommendConfig(protocols=("loo",), out=str(tmp_path)))
    with pytest.raises(ValueError, match="unknown method 'knn'"):
        run_recommend(RecommendConfig(methods=("lga", "knn"), out=str(tmp_path)))
    with pytest.raises(ValueError, match="unknown gauge"):
        run_recommend(RecommendConfig(gauges=("none",), out=str(tmp_path)))
    assert main(["recommend", "--methods", "knn", "--out", str(tmp_path), "--quiet"]) == 2
