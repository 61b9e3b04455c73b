"""The Open Bandit Dataset reader on fixtures written in OBD's exact layout (unnamed index column,
hashed user features, user-item affinities, item_context.csv)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lga_cpp import ParseError
from lga_cpp.cli import main
from lga_cpp.recommend.obd import is_obd_file, read_obd

K = 5  # items
USERS = [
    ("81ce123cbb5bd8ce818f60fb3586bba5", "03a5648a76832f83c859d46bc06cb64a", "7bc94a2da491829b", "c39b0c7dd5d4eb9a"),
    ("cef3390ed299c09874189c387777674a", "03a5648a76832f83c859d46bc06cb64a", "2d03db5543b14483", "c39b0c7dd5d4eb9a"),
    ("81ce123cbb5bd8ce818f60fb3586bba5", "2723d2eb8bba04e0362098011fa3997b", "7bc94a2da491829b", "9bde591ffaab8d54"),
]


def header(k=K):
    cols = ["", "timestamp", "item_id", "position", "click", "propensity_score"]
    cols += [f"user_feature_{j}" for j in range(4)] + [f"user-item_affinity_{j}" for j in range(k)]
    return ",".join(cols)


def row(i, second, item, pos, click, user, aff):
    ts = f"2019-11-24 00:00:{second:02d}.{7365 + i:06d}+00:00"
    return ",".join([str(i), ts, str(item), str(pos), str(click), "0.2", *USERS[user], *(f"{a:.1f}" for a in aff)])


ROWS = [  # (second, item, position, click, user, affinities)
    (0, 3, 1, 0, 0, [0, 0, 0, 2, 0]),
    (0, 1, 2, 1, 0, [0, 0, 0, 2, 0]),
    (1, 4, 3, 0, 1, [1, 0, 0, 0, 0]),
    (2, 0, 1, 1, 2, [0, 0, 0, 0, 0]),
    (2, 2, 2, 0, 2, [0, 0, 0, 0, 0]),
    (3, 4, 1, 0, 1, [1, 0, 0, 0, 3]),
]


def write(tmp_path, rows=ROWS, extra_lines=(), context=True, name="all.csv"):
    d = tmp_path / "random" / "all"
    d.mkdir(parents=True, exist_ok=True)
    lines = [header()] + [row(i, *r) for i, r in enumerate(rows)] + list(extra_lines)
    (d / name).write_text("\n".join(lines) + "\n")
    if context:
        ctx = [",item_id,item_feature_0,item_feature_1,item_feature_2,item_feature_3"]
        ctx += [f"{j},{j},{-0.5 + 0.1 * j:.6f},{'a' * 8 + str(j)},{'b' * 8},{'c' * 7 + str(j % 2)}" for j in range(K)]
        (d / "item_context.csv").write_text("\n".join(ctx) + "\n")
    return d / name


def test_reads_the_layout(tmp_path):
    path = write(tmp_path)
    assert is_obd_file(path)
    log = read_obd(path)
    assert len(log) == 6 and log.n_articles == K and log.article_names[0] == "item-0"
    np.testing.assert_array_equal(log.displayed, [3, 1, 4, 0, 2, 4])
    np.testing.assert_array_equal(log.clicks, [0, 1, 0, 1, 0, 0])
    assert np.all(log.pool_sizes == K)  # the pool is every item
    assert log.timestamps[0] == 1574553600 and log.timestamps[-1] == 1574553603
    # columns: constant, user features (2 + 2 + 2 + 2 distinct values), positions (3), affinities (5)
    assert log.n_features == 1 + 8 + 3 + K
    X = log.contexts.toarray()
    assert np.all(X[:, 0] == 1) and np.all(X.sum(axis=1) == 1 + 4 + 1 + np.array([1, 1, 1, 0, 0, 2]))
    names = log.feature_names
    assert X[2, names.index("position=3")] == 1 and X[5, names.index("affinity_4>0")] == 1
    assert X[0, names.index(f"user_feature_0={USERS[0][0]}")] == 1
    # without affinities and one position at a time
    p1 = read_obd(path, affinity="none", position=1)
    assert len(p1) == 3 and p1.n_features == 1 + 8 and not any(n.startswith("position") for n in p1.feature_names)


def test_bad_rows_name_file_and_line(tmp_path):
    path = write(tmp_path, extra_lines=["9,2019-11-24 00:00:05+00:00,2,4,0,0.2," + ",".join(USERS[0]) + ",0,0,0,0,0"])
    with pytest.raises(ParseError, match=r"all\.csv:8: position must be 1, 2 or 3, got 4") as e:
        read_obd(path)
    assert e.value.line == 8 and e.value.file == str(path)
    log = read_obd(path, skip_malformed=True)
    assert len(log) == 6 and log.n_malformed == 1
    short = write(tmp_path, extra_lines=["9,2019-11-24 00:00:05+00:00,2,1"], name="short.csv")
    with pytest.raises(ParseError, match=r"short\.csv:8: 4 fields, the header has 15"):
        read_obd(short)
    bad_ts = write(tmp_path, extra_lines=["9,yesterday,2,1,0,0.2," + ",".join(USERS[0]) + ",0,0,0,0,0"], name="ts.csv")
    with pytest.raises(ParseError, match=r"ts\.csv:8: Invalid isoformat string"):
        read_obd(bad_ts)
    big = write(tmp_path, rows=ROWS + [(4, 7, 1, 0, 0, [0] * K)], name="big.csv")
    with pytest.raises(ValueError, match="item_id 7 is outside the 5 items"):
        read_obd(big)
    with pytest.raises(ValueError, match="affinity must be one of"):
        read_obd(path, affinity="raw")
    (tmp_path / "r6b.txt").write_text("1317513291 id-560620 0 |user 1 9 |id-552077 |id-560620\n")
    assert not is_obd_file(tmp_path / "r6b.txt")
    with pytest.raises(ParseError, match="r6b.txt:1: not an OBD header"):
        read_obd(tmp_path / "r6b.txt")


def test_lga_recommend_reads_obd_by_its_header(tmp_path, capsys):
    rng = np.random.default_rng(0)
    rows = [
        (s % 60, int(rng.integers(K)), int(rng.integers(1, 4)), int(rng.random() < 0.3), int(rng.integers(3)), [0] * K)
        for s in range(300)
    ]
    path = write(tmp_path, rows=rows)
    out = tmp_path / "out"
    args = ["recommend", "--data", str(path), "--components", "1", "--methods", "lga", "blr-svd"]
    assert main(args + ["--protocol", "in-sample", "--out", str(out), "--no-plot", "--quiet"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["data"]["source"] == "obd" and res["data"]["n_events"] == 300 and res["data"]["n_articles"] == K
    assert res["references"]["in-sample"]["oracle"] is None and res["rows"]
    # --format forces the reader: an OBD file read as R6B fails with the R6B reader's message
    assert main(args + ["--format", "r6b", "--out", str(out), "--no-plot", "--quiet"]) == 2
    assert "all.csv" in capsys.readouterr().err
    # --obd-affinity none / --obd-position p reach the reader: fewer context columns, fewer events
    out2 = tmp_path / "out2"
    extra = ["--protocol", "in-sample", "--out", str(out2), "--no-plot", "--quiet"]
    assert main(args + extra + ["--obd-affinity", "none", "--obd-position", "2"]) == 0
    res2 = json.loads((out2 / "results.json").read_text())
    assert res2["data"]["n_events"] == sum(1 for r in rows if r[2] == 2)
    assert res2["data"]["features_seen"] < res["data"]["features_seen"]
    with pytest.raises(SystemExit):
        main(args + extra + ["--obd-position", "4"])
    assert "--obd-position" in capsys.readouterr().err
