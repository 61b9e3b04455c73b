"""Vowpal Wabbit, the peer a practitioner would pick, against LGA and BLR-SVD on the same simulated
file and the same time-ordered held-out split (docs/design/recommender.md; ``pip install lga_cpp[peers]``).

VW models, trained by VW's own file parser (one ``-d`` pass, C++) on the fit part:
  * regression ``-q ua``:       one line per logged event ``"{r} |u u1 u9 ... |a id-NNN"``;
  * low rank ``--lrq ua{n} --lrqdropout`` for n ∈ {2, 5, 10} (same lines);
  * contextual bandit ``--cb_adf -q UA``: ``shared |U u1 u9 ...`` and one ``|A id-NNN`` line per pool
    article, the logged one carrying ``0:{-r}:{1/|A(t)|}``; predictions are costs (greedy = argmin).
Greedy action = argmax of the prediction over the pool. All of these models are affine in the
binary user features for a fixed article (-q ua, the lrq latent products and cb_adf's regressor
have no user×user terms), so their exact (unclipped) scores are read from VW by probing it once per
(feature, article) and the greedy policy over the scored part runs in lga_cpp's C++ loop; the
probe is checked against VW's own predict on sampled visits (``probe_agreement``: the fraction of
sampled visits on which both pick the same article; VW clips predictions to the label range, which
only creates ties).

Printed: nCTR (95% CI) and wall time of every VW model beside LGA's and BLR-SVD's at the same n,
and the ratio  (reading + exact fit of every method + evaluating all methods for n = 0..20) /
(VW's single ``-q ua`` pass over the same events).

    PYTHONPATH=python python3 bench/compare_vw.py --events 1607525 --out /tmp/vw
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from recommend_steps import machine_peaks, run_steps, step_table, step_work

from lga_cpp.recommend import (
    RecommenderMethods,
    log_nctr,
    model_recommend,
    model_recommend_many,
    random_policy,
    split_log,
)
from lga_cpp.recommend.log import read_log


def vw_lines(log, namespace_u="u", namespace_a="a"):
    """One VW regression line per event: "{r} |u u1 u9 ... |a id-NNN" (a generator)."""
    X = log.contexts
    names = log.article_names
    for t in range(len(log)):
        f = " ".join(f"u{j + 1}" for j in X.indices[X.indptr[t] : X.indptr[t + 1]])
        yield f"{int(log.clicks[t])} |{namespace_u} {f} |{namespace_a} {names[log.displayed[t]]}\n"


def vw_cb_lines(log):
    """cb_adf multi-line examples (blank line separated), one list of lines per event (a generator)."""
    X = log.contexts
    names = log.article_names
    for t in range(len(log)):
        out = []
        out.append("shared |U " + " ".join(f"u{j + 1}" for j in X.indices[X.indptr[t] : X.indptr[t + 1]]) + "\n")
        pool = log.pool_indices[log.pool_indptr[t] : log.pool_indptr[t + 1]]
        p = 1.0 / pool.shape[0]
        for a in pool:
            if a == log.displayed[t]:
                out.append(f"0:{-log.clicks[t]:g}:{p:.6g} |A {names[a]}\n")
            else:
                out.append(f"|A {names[a]}\n")
        out.append("\n")
        yield "".join(out)


def probe_affine(ws, log, cb=False, eps=0.01, n_candidates=500, seed=0):
    """(W, bias, n_clipped) with score(c, a) = Σ_{j ∈ c} W[j, a] + bias[a], read from a trained VW
    workspace (exact for a model linear in the user features; regression: score = prediction,
    cb_adf: score = −cost).

    VW clips regression predictions to the label range [0, 1], so the probes stay inside it: for
    each article a base context c*(a) is picked among visits of `log` (the one predicted closest to
    1/2), and each feature j is perturbed by ±eps around it:
    W[j, a] = ±(pred(c* with x_j ± eps) − pred(c*)) / eps, bias[a] = pred(c*) − Σ_{j ∈ c*} W[j, a].
    n_clipped counts articles without an unclipped base (their W may be off)."""
    names = log.article_names
    m, p = len(names), log.n_features
    X = log.contexts

    def fmt(vals):
        return " ".join(f"u{j + 1}" if v == 1.0 else f"u{j + 1}:{v:g}" for j, v in vals.items() if v != 0.0)

    def pred_all(vals):  # scores of every article for one context
        u = fmt(vals)
        if cb:
            return -np.asarray(ws.predict(["shared |U " + u] + [f"|A {nm}" for nm in names]), dtype=float)
        return np.array([ws.predict(f"|u {u} |a {nm}") for nm in names], dtype=float)

    rng = np.random.default_rng(seed)
    cand = rng.choice(len(log), size=min(n_candidates, len(log)), replace=False)
    ctx = [{int(j): 1.0 for j in X.indices[X.indptr[t] : X.indptr[t + 1]]} for t in cand]
    if cb:
        bases = [ctx[0]] * m
        clipped = 0
    else:
        P = np.array([pred_all(c) for c in ctx])  # (n_candidates, m)
        best = np.argmin(np.abs(P - 0.5), axis=0)
        bases = [ctx[k] for k in best]
        clipped = int(np.sum((P[best, np.arange(m)] <= 0.0) | (P[best, np.arange(m)] >= 1.0)))
    W = np.zeros((p, m))
    bias = np.zeros(m)
    cache = {}
    for a in range(m):
        base = bases[a]
        key = tuple(sorted(base))
        if key not in cache:
            b0 = pred_all(base)
            cols = np.zeros((p, m))
            for j in range(p):
                v = dict(base)
                if j in base:
                    v[j] = 1.0 - eps
                    cols[j] = (b0 - pred_all(v)) / eps
                else:
                    v[j] = eps
                    cols[j] = (pred_all(v) - b0) / eps
            cache[key] = (b0, cols)
        b0, cols = cache[key]
        W[:, a] = cols[:, a]
        bias[a] = b0[a] - sum(cols[j, a] for j in base)
    return W, bias, clipped


def direct_choices(ws, log, rows, cb=False):
    """VW's own greedy choice (predict every pool article) on visits `rows`."""
    X = log.contexts
    names = log.article_names
    out = []
    for t in rows:
        u = " ".join(f"u{j + 1}" for j in X.indices[X.indptr[t] : X.indptr[t + 1]])
        pool = log.pool_indices[log.pool_indptr[t] : log.pool_indptr[t + 1]]
        if cb:
            s = -np.asarray(ws.predict(["shared |U " + u] + [f"|A {names[a]}" for a in pool]), dtype=float)
        else:
            s = np.array([ws.predict(f"|u {u} |a {names[a]}") for a in pool])
        best = s.max()
        out.append(int(min(a for a, v in zip(pool, s) if v == best)))  # ties to the lowest index
    return np.array(out)


def run_vw(name, args, train_file, eval_log, work, cb=False, n_check=300, seed=0):
    import vowpalwabbit

    model = os.path.join(work, f"{name.replace(' ', '_')}.model")
    t0 = time.perf_counter()
    ws = vowpalwabbit.Workspace(f"-d {train_file} {args} --quiet -f {model}")
    ws.finish()
    train_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    ws = vowpalwabbit.Workspace(f"-i {model} -t --quiet")
    W, b, clipped = probe_affine(ws, eval_log, cb=cb, seed=seed)
    chosen = model_recommend(_Aff(W, b), eval_log.pool_indptr, eval_log.pool_indices, contexts=eval_log.contexts)
    eval_s = time.perf_counter() - t0
    rows = np.random.default_rng(seed).choice(len(eval_log), size=min(n_check, len(eval_log)), replace=False)
    agree = float(np.mean(direct_choices(ws, eval_log, rows, cb=cb) == chosen[rows]))
    ws.finish()
    r = log_nctr(eval_log, chosen)
    return {
        "model": f"VW {name}",
        "args": args,
        "nctr": r.nctr,
        "ci_low": r.ci_low,
        "ci_high": r.ci_high,
        "train_s": train_s,
        "eval_s": eval_s,
        "probe_agreement": agree,
        "probe_clipped_bases": clipped,
    }


class _Aff:
    def __init__(self, W, b):
        self.W_, self.bias_ = W, b


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", help="an R6B file (default: simulate --events events with --seed)")
    ap.add_argument("--events", type=int, default=1_607_525)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fit-fraction", type=float, default=2.0 / 3.0)
    ap.add_argument("--ns", type=int, nargs="+", default=[2, 5, 10])
    ap.add_argument("--components", type=int, default=20)
    ap.add_argument("--out", default="out/compare_vw")
    ap.add_argument("--no-cb", action="store_true", help="skip the (slow to write) cb_adf model")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    path = args.data
    if path is None:
        from lga_cpp.recommend.simulator import simulate_r6b

        path = os.path.join(args.out, f"sim_seed{args.seed}_{args.events}.txt")
        if not os.path.exists(path):
            print(f"simulating {args.events} events (seed {args.seed}) -> {path}", file=sys.stderr)
            simulate_r6b(path, args.events, seed=args.seed)

    # ---- LGA side: reading + exact fit of every method + evaluating all methods, n = 0..N ----
    t_all = time.perf_counter()
    t0 = time.perf_counter()
    log = read_log(path)
    read_s = time.perf_counter() - t0
    fit_log, eval_log = split_log(log, "held-out", args.fit_fraction)
    n_fit = len(fit_log)
    t0 = time.perf_counter()
    model = RecommenderMethods(n_components=args.components, solvers=("exact",), gauges=("ranking",)).fit(fit_log)
    fit_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    keys = list(model.policies_)
    # every policy (and popularity) on one shared C++ visit plan: the nested families (LGA, BLR-SVD)
    # from their low-rank factors, the others as model_recommend
    chosen = model_recommend_many(
        [model.policies_[k] for k in keys] + [model.popularity_],
        eval_log.pool_indptr,
        eval_log.pool_indices,
        eval_log.contexts,
    )
    res = {key: log_nctr(eval_log, chosen[k]) for k, key in enumerate(keys)}
    pop = log_nctr(eval_log, chosen[-1])
    del chosen
    rnd = log_nctr(eval_log, random_policy(eval_log, args.seed))
    eval_s = time.perf_counter() - t0
    lga_total = time.perf_counter() - t_all
    model.statistics_ = None  # free the statistics (G ≈ 1.25 GB for a full day) before the next fit
    model.models_ = None

    # ---- VW side ----
    t0 = time.perf_counter()
    train_file = os.path.join(args.out, "fit.vw")
    with open(train_file, "w") as f:
        f.writelines(vw_lines(fit_log))
    convert_s = time.perf_counter() - t0
    vw_rows = [run_vw("-q ua", "-q ua", train_file, eval_log, args.out, seed=args.seed)]
    for n in args.ns:
        vw_rows.append(
            run_vw(
                f"--lrq ua{n} --lrqdropout", f"--lrq ua{n} --lrqdropout", train_file, eval_log, args.out, seed=args.seed
            )
        )
    cb_convert_s = None
    if not args.no_cb:
        t0 = time.perf_counter()
        cb_file = os.path.join(args.out, "fit_cb.vw")
        with open(cb_file, "w") as f:
            f.writelines(vw_cb_lines(fit_log))
        cb_convert_s = time.perf_counter() - t0
        vw_rows.append(run_vw("--cb_adf -q UA", "--cb_adf -q UA", cb_file, eval_log, args.out, cb=True, seed=args.seed))

    # ---- full-day pass for the ratio: VW's single -q ua pass over all events of the file ----
    full_file = os.path.join(args.out, "all.vw")
    with open(full_file, "w") as f:
        f.writelines(vw_lines(log))
    import vowpalwabbit

    t0 = time.perf_counter()
    ws = vowpalwabbit.Workspace(f"-d {full_file} -q ua --quiet")
    ws.finish()
    vw_pass_s = time.perf_counter() - t0

    # ---- LGA over the whole file (reading + exact fit + evaluating all methods) for the ratio ----
    del log, fit_log
    peaks = machine_peaks()
    lga_full_s, step_s, full, mfull = run_steps(path, args.components)
    steps = step_table(step_s, step_work(full, mfull, os.path.getsize(path), len(mfull.policies_)), peaks)

    def at(method, n):
        r = res.get((method, "ranking" if method.startswith("lga") else None, "exact", n))
        return f"{r.nctr:6.3f} [{r.ci_low:5.3f}, {r.ci_high:5.3f}]" if r else "   -"

    print(f"file {path}: {len(full)} events, held-out: fit {n_fit}, scored {len(eval_log)}")
    print(f"references: random {rnd.nctr:.3f}, popularity {pop.nctr:.3f} [{pop.ci_low:.3f}, {pop.ci_high:.3f}]")
    print(
        f"lga_cpp: read {read_s:.2f} s, exact fit of all methods n=0..{args.components} {fit_s:.2f} s, "
        f"evaluate {len(res)} policies {eval_s:.2f} s (total {lga_total:.2f} s)"
    )
    print(f"{'model':<32}{'nCTR [95% CI]':>24}{'train s':>10}{'eval s':>9}{'probe ok':>10}")
    for row in vw_rows:
        print(
            f"{row['model']:<32}{row['nctr']:8.3f} [{row['ci_low']:5.3f}, {row['ci_high']:5.3f}]"
            f"{row['train_s']:10.2f}{row['eval_s']:9.2f}{row['probe_agreement']:10.3f}"
        )
    for n in [0] + list(args.ns) + [args.components]:
        print(f"{'LGA n=' + str(n):<16}{at('lga', n):>24}    {'BLR-SVD n=' + str(n):<14}{at('blr-svd', n):>24}")
    print(
        f"VW text conversion {convert_s:.2f} s (cb_adf {cb_convert_s if cb_convert_s is None else round(cb_convert_s, 2)} s), "
        f"not counted in the training times"
    )
    ratio = lga_full_s / vw_pass_s
    print(
        f"ratio: lga_cpp (read + exact fit + evaluate all methods n=0..{args.components}, {len(full)} events) "
        f"{lga_full_s:.2f} s / VW single -q ua pass {vw_pass_s:.2f} s = {ratio:.2f}"
    )
    print(f"steps of the lga_cpp side of the ratio (bound: the step's work at the machine's peak):\n{steps}")
    summary = {
        "file": path,
        "n_events": len(full),
        "n_fit": n_fit,
        "n_eval": len(eval_log),
        "random": rnd.nctr,
        "popularity": pop.as_dict(),
        "vw": vw_rows,
        "lga": {
            str(n): res[("lga", "ranking", "exact", n)].as_dict()
            for n in [0] + list(args.ns)
            if ("lga", "ranking", "exact", n) in res
        },
        "blr_svd": {
            str(n): res[("blr-svd", None, "exact", n)].as_dict()
            for n in [0] + list(args.ns)
            if ("blr-svd", None, "exact", n) in res
        },
        "timings": {
            "read_s": read_s,
            "fit_s": fit_s,
            "eval_s": eval_s,
            "vw_convert_s": convert_s,
            "vw_cb_convert_s": cb_convert_s,
            "vw_full_pass_s": vw_pass_s,
            "lga_full_s": lga_full_s,
            "ratio": ratio,
            "steps_s": step_s,
        },
    }
    with open(os.path.join(args.out, "compare_vw.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
