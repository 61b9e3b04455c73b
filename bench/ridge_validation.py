"""Optional finding (issue 3, item 7): a ridge chosen on a time-ordered validation split of the fit
part, LGA and BLR-SVD, held-out nCTR with and without it (not a change of defaults).

The fit part (first 2/3 of the log) is split again (first 80 % train, last 20 % validation); every
ridge of the grid is fitted on the train part and scored on the validation part; per method the
ridge with the best mean validation nCTR over n = 1..20 is refitted on the whole fit part and
scored on the held-out part, beside ridge = 0 (the exact minimum-norm solution).

    PYTHONPATH=python python3 bench/ridge_validation.py <R6B file> [comma-separated grid]
"""
import sys, time, json
import numpy as np
from lga_cpp.recommend import RecommenderMethods, log_nctr, model_recommend_many, split_log
from lga_cpp.recommend.log import read_log
from lga_cpp.recommend.methods import active_columns
import lga_cpp.recommend._regression as reg
ns = [0, 1, 2, 5, 10, 20]
grid = [float(g) for g in sys.argv[2].split(",")] if len(sys.argv) > 2 else [0.0, 1e-5, 1e-4, 1e-3, 1e-2]
log = read_log(sys.argv[1])
fit, held = split_log(log, "held-out", 2 / 3)
tr, va = split_log(fit, "held-out", 0.8)
def stats_of(lg):
    X = lg.contexts[:, active_columns(lg.contexts)].tocsr()
    q = reg.statistics("quadratic", X, lg.displayed, lg.clicks, lg.n_articles)
    return {"quadratic": q, "bilinear": q.bilinear_part()}
def run(train, evl, ridge, st):
    m = RecommenderMethods(n_components=ns, methods=("lga", "blr-svd"), gauges=("ranking",),
                           ridge=None if ridge == 0 else ridge).fit(train, statistics=st)
    keys = list(m.policies_)
    ch = model_recommend_many([m.policies_[k] for k in keys], evl.pool_indptr, evl.pool_indices, evl.contexts)
    return {(k[0], k[3]): log_nctr(evl, ch[i]) for i, k in enumerate(keys)}
t0 = time.time()
st_tr = stats_of(tr)
val = {r: run(tr, va, r, st_tr) for r in grid}
del st_tr
best = {}
for meth in ("lga", "blr-svd"):
    score = {r: np.mean([val[r][(meth, n)].nctr for n in ns if n > 0 and (meth, n) in val[r]]) for r in grid}
    best[meth] = max(grid, key=lambda r: (score[r], -r))
    print(meth, "validation mean nCTR over n=1..20 by ridge:", {r: round(s, 3) for r, s in score.items()}, "-> ridge", best[meth])
st_fit = stats_of(fit)
out = {r: run(fit, held, r, st_fit) for r in sorted(set([0.0] + list(best.values())))}
print(f"held-out nCTR [95% CI] (fit {len(fit)}, validation split {len(tr)}/{len(va)}, scored {len(held)}); {time.time()-t0:.0f} s")
for meth in ("lga", "blr-svd"):
    for n in ns:
        a, b = out[0.0][(meth, n)], out[best[meth]][(meth, n)]
        print(f"{meth:8s} n={n:2d}  ridge 0: {a.nctr:.3f} [{a.ci_low:.3f}, {a.ci_high:.3f}]   ridge {best[meth]:g}: {b.nctr:.3f} [{b.ci_low:.3f}, {b.ci_high:.3f}]")
