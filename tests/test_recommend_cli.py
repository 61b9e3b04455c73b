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


def test_cli_reads_data_pass_by_pass_or_in_memory(tmp_path, capsys):
    from lga_cpp import simulate_r6b

    day = tmp_path / "day.txt"
    simulate_r6b(str(day), 2000, seed=6)
    held = {}
    for flags in (["--batch-size", "300"], ["--in-memory"]):
        out = tmp_path / flags[0].strip("-")
        args = ["recommend", "--data", str(day), "--components", "1", "--methods", "lga", "blr-svd"]
        assert main([*args, *flags, "--no-plot", "--out", str(out), "--quiet"]) == 0
        res = json.loads((out / "results.json").read_text())
        held[flags[0]] = res["data"]["events_held"], [r["nctr"] for r in res["rows"]]
    assert held["--batch-size"][0] == "one batch at a time" and held["--in-memory"][0] == "all"
    assert held["--batch-size"][1] == pytest.approx(held["--in-memory"][1], rel=1e-12)
    assert main(["recommend", "--data", str(day), "--batch-size", "0", "--out", str(tmp_path / "x"), "--quiet"]) == 2
    assert "batch_size must be >= 1, got 0" in capsys.readouterr().err
