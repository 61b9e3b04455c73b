"""Why the reaching experiment's end sector is learned and then lost (docs/design/reaching.md §11).

For each seed, two complete states of the same trial, A (the peak, e.g. epoch 400) and B (e.g.
epoch 1000), are compared at the contexts of a few epochs run on from B (and, as a check, from A).
The learners are swapped between the states: the noise-free action g_Y(ĥ_X(c)) is evaluated for
X, Y ∈ {A, B}, per object sector, and the drifts of ĥ, f̂ and g, the consistency of ĥ with f̂ and
the weights of g's training steps are measured per sector.

    python studies/reach_end_sector.py --a STATES/seed-{s}/state-00400.bin \
        --b REF/checkpoints/seed-{s}/ckpt-00001000.lgack --seeds 0 1 2 3 4

A state is a file written by ``studies/reach_states.py`` (raw ``ReachingExperiment.save()``) or a
``lga reach`` checkpoint (``.lgack``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from lga_cpp import _core
from lga_cpp.reaching.checkpoint import read_checkpoint
from lga_cpp.reaching.metrics import object_sectors

HAND_REACH = 0.1 + 2.5 / 24  # hand disk and object disk overlap (docs/design/reaching.md §7)
END, MIDDLE = [0], [2, 3]  # the −90°…−60° sector; the two middle sectors as the control


def load_state(path: Path) -> bytes:
    path = Path(path)
    return read_checkpoint(path).state if path.suffix == ".lgack" else path.read_bytes()


def hand(q: np.ndarray) -> np.ndarray:
    """Hand positions of postures q (N, 3): segments of 1/3 at the absolute angles q1 + … + qk."""
    th = np.cumsum(q, axis=1)
    return np.stack([np.cos(th).sum(1), np.sin(th).sum(1)], axis=1) / 3.0


def arm_touch(q: np.ndarray, o: np.ndarray) -> np.ndarray:
    """Arm contact of postures q (N, 3) with objects o (N, 2): a segment within 0.1 + 1/48 of o."""
    th = np.cumsum(q, axis=1)
    pts = np.concatenate([np.zeros((len(q), 1, 2)), np.cumsum(np.stack([np.cos(th), np.sin(th)], 2) / 3.0, 1)], 1)
    best = np.full(len(q), np.inf)
    for k in range(3):
        p0, p1 = pts[:, k], pts[:, k + 1]
        d = p1 - p0
        t = np.clip(((o - p0) * d).sum(1) / (d * d).sum(1), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(p0 + t[:, None] * d - o, axis=1))
    return best <= 0.1 + 1.0 / 48


def affine_fit(x: np.ndarray, y: np.ndarray):
    """Least-squares affine map T with T(x) ≈ y; returns T as a function."""
    X = np.hstack([x, np.ones((len(x), 1))])
    W, *_ = np.linalg.lstsq(X, y, rcond=None)
    return lambda z: np.hstack([z, np.ones((len(z), 1))]) @ W


def spread(z: np.ndarray) -> float:
    return float(np.sqrt(((z - z.mean(0)) ** 2).sum(1).mean()))


def run_on(state: bytes, epochs: int):
    """Records of `epochs` further epochs from a copy of the state."""
    exp = _core.ReachingExperiment.from_bytes(state)
    recs = [exp.run_epoch() for _ in range(epochs)]
    cat = {
        k: np.concatenate([r[k] for r in recs])
        for k in ("context", "object", "goal", "outcome", "gb_weight", "action", "hand")
    }
    cat["hand_contact"] = np.concatenate([np.asarray(r["hand_contact"], bool) for r in recs])
    return cat


def measure_seed(state_a: bytes, state_b: bytes, eval_epochs: int, contexts_from: str) -> dict:
    A = _core.ReachingExperiment.from_bytes(state_a)
    B = _core.ReachingExperiment.from_bytes(state_b)
    p = B.params
    amin, amax = p.object_angle_min, p.object_angle_max
    rg = p.gb_radius
    h = {"A": A.lga, "B": B.lga}
    g = {"A": A.babbling, "B": B.babbling}
    rec = run_on(state_b if contexts_from == "B" else state_a, eval_epochs)
    C, O = rec["context"], rec["object"]
    sec = object_sectors(O, angle_min=amin, angle_max=amax)
    end, mid = np.isin(sec, END), np.isin(sec, MIDDLE)
    out: dict = {"epochs": [A.epochs, B.epochs], "contexts_from": contexts_from, "n_end": int(end.sum())}

    goal = {x: h[x].goals(C) for x in "AB"}
    act = {(x, y): g[y].inverse(goal[x]) for x in "AB" for y in "AB"}
    err = {k: np.linalg.norm(hand(a) - O, axis=1) for k, a in act.items()}
    for (x, y), e in err.items():
        out[f"contact h{x} g{y}"] = [float((e[end] <= HAND_REACH).mean()), float((e[mid] <= HAND_REACH).mean())]
        arm = arm_touch(act[(x, y)], O) | (e <= HAND_REACH)
        out[f"arm contact h{x} g{y}"] = [float(arm[end].mean()), float(arm[mid].mean())]
        out[f"hand error h{x} g{y}"] = [float(np.median(e[end])), float(np.median(e[mid]))]

    # (a) drift of ĥ: raw and after the best affine map of the latent frame (fitted on sectors 1–4)
    inner = np.isin(sec, [1, 2, 3, 4])
    T_ba = affine_fit(goal["B"][inner], goal["A"][inner])  # B's frame -> A's frame
    T_ab = affine_fit(goal["A"][inner], goal["B"][inner])
    dh = np.linalg.norm(goal["A"] - goal["B"], axis=1)
    dh_al = np.linalg.norm(goal["A"] - T_ba(goal["B"]), axis=1)
    out["goal spread A, B"] = [spread(goal["A"]), spread(goal["B"])]
    out["|hA-hB| / r_g (end, mid)"] = [float(np.median(dh[end]) / rg), float(np.median(dh[mid]) / rg)]
    out["|hA-T hB| / r_g aligned (end, mid)"] = [float(np.median(dh_al[end]) / rg), float(np.median(dh_al[mid]) / rg)]
    # aligned swaps: g_A at B's goals brought to A's frame, g_B at A's goals brought to B's frame
    for name, a in (("hB->A gA", g["A"].inverse(T_ba(goal["B"]))), ("hA->B gB", g["B"].inverse(T_ab(goal["A"])))):
        e = np.linalg.norm(hand(a) - O, axis=1)
        out[f"contact {name} aligned"] = [float((e[end] <= HAND_REACH).mean()), float((e[mid] <= HAND_REACH).mean())]

    # reference postures a*: A's noise-free actions where they touched (they reach o)
    ok = err[("A", "A")] <= HAND_REACH
    ea, ma = end & ok, mid & ok
    a_star = act[("A", "A")]
    fhat = {x: h[x].outcomes(a_star) for x in "AB"}
    # (b) drift of f̂ at the end's reaching postures, raw and in the aligned frame
    df = np.linalg.norm(fhat["A"] - fhat["B"], axis=1)
    df_al = np.linalg.norm(fhat["A"] - T_ba(fhat["B"]), axis=1)
    out["|fA(a*)-fB(a*)| / r_g (end, mid)"] = [float(np.median(df[ea]) / rg), float(np.median(df[ma]) / rg)]
    out["|fA-T fB| / r_g aligned (end, mid)"] = [float(np.median(df_al[ea]) / rg), float(np.median(df_al[ma]) / rg)]
    # consistency of the LGA: the goal of o against the self detection of a posture reaching o
    for x in "AB":
        d = np.linalg.norm(goal[x] - fhat[x], axis=1)
        out[f"|h{x}(c)-f{x}(a*)| / r_g (end, mid)"] = [float(np.median(d[ea]) / rg), float(np.median(d[ma]) / rg)]
        # does g_x invert f̂_x at the end? g_x(f̂_x(a*)) should reach o again
        e = np.linalg.norm(hand(g[x].inverse(fhat[x])) - O, axis=1)
        out[f"contact g{x}(f{x}(a*))"] = [float((e[ea] <= HAND_REACH).mean()), float((e[ma] <= HAND_REACH).mean())]
        # ... and in latent terms: f̂_x(g_x(f̂_x(a*))) against f̂_x(a*) (small: g inverts f̂ and the
        # miss is f̂'s, two postures with one x̂; large: g does not invert f̂ there)
        d = np.linalg.norm(h[x].outcomes(g[x].inverse(fhat[x])) - fhat[x], axis=1)
        out[f"|f{x}(g{x}(f{x}(a*)))-f{x}(a*)| / r_g"] = [float(np.median(d[ea]) / rg), float(np.median(d[ma]) / rg)]
        # self detection in world units: the epoch's affine fit L(f̂_x(a_t)) ≈ hand_t, its error at a*
        L = affine_fit(h[x].outcomes(rec["action"]), rec["hand"])
        d = np.linalg.norm(L(fhat[x]) - hand(a_star), axis=1)
        out[f"self fit error of f{x} at a* (world)"] = [float(np.median(d[ea])), float(np.median(d[ma]))]
        # latent inverse error f̂(g(ĥ(c))) − ĥ(c)
        li = np.linalg.norm(h[x].outcomes(act[(x, x)]) - goal[x], axis=1)
        out[f"|f{x}(g{x}(h{x}(c)))-h{x}(c)| / r_g (end, mid)"] = [
            float(np.median(li[end]) / rg),
            float(np.median(li[mid]) / rg),
        ]
    # (c) g's models near the end's goals: how far g moved there, in action space
    dg = np.linalg.norm(g["A"].inverse(goal["B"]) - g["B"].inverse(goal["B"]), axis=1)
    out["|gA-gB| at hB(c), rad (end, mid)"] = [float(np.median(dg[end])), float(np.median(dg[mid]))]
    # (c)/(d) who trains g at the end's goals: the weight of the continued run's training steps
    # (input x̂_t = f̂(a_t)) falling within r_g of B's end goals, by the object's sector at that step
    x_train, w = rec["outcome"], rec["gb_weight"]
    end_goals = goal["B"][end]
    near = np.zeros(len(x_train), bool)
    for i in range(0, len(x_train), 500):
        dd = np.linalg.norm(x_train[i : i + 500, None, :] - end_goals[None, :, :], axis=2)
        near[i : i + 500] = dd.min(1) <= rg
    out["training steps near end goals, share by sector"] = [
        float(near[sec == k].sum() / max(1, near.sum())) for k in range(6)
    ]
    out["mean w near end goals, by sector"] = [
        float(w[near & (sec == k)].mean()) if (near & (sec == k)).any() else None for k in range(6)
    ]
    out["mean w by sector"] = [float(w[sec == k].mean()) for k in range(6)]
    # the miss hand(a) − o of a = g_x(ĥ_x(c)) in three parts, in world units through the goal fit
    # L_h (ĥ_x(c) ≈ o over all contexts): hand(a) − L_h(f̂_x(a)) [self detection against the goal
    # frame] + L_h(f̂_x(a)) − L_h(ĥ_x(c)) [the inverse's error] + L_h(ĥ_x(c)) − o [goal detection]
    for x in "AB":
        Lh = affine_fit(goal[x], O)
        a = act[(x, x)]
        fa = Lh(h[x].outcomes(a))
        parts = (hand(a) - fa, fa - Lh(goal[x]), Lh(goal[x]) - O)
        for name, v in zip(("self vs goal frame", "inverse", "goal detection"), parts):
            d = np.linalg.norm(v, axis=1)
            out[f"miss part {x}: {name} (world)"] = [float(np.median(d[end])), float(np.median(d[mid]))]
        q = np.abs(a[end])
        out[f"|q1|,|q2|,|q3| of g{x}(h{x}(c)) at the end"] = [float(np.median(q[:, k])) for k in range(3)]
    # the two frames: world -> latent affine fits of the goal detection (o -> ĥ_x(c)) and of the
    # self detection (hand(a_t) -> f̂_x(a_t), the continued run's actions); their singular values and
    # how far apart they put one world point, at the end's objects and at the middle's
    for x in "AB":
        Ph = affine_fit(O, goal[x])
        Pf = affine_fit(rec["hand"], h[x].outcomes(rec["action"]))
        Jh = Ph(np.eye(2)) - Ph(np.zeros((1, 2)))
        Jf = Pf(np.eye(2)) - Pf(np.zeros((1, 2)))
        out[f"singular values goal / self frame {x}"] = [
            *np.linalg.svd(Jh, compute_uv=False),
            *np.linalg.svd(Jf, compute_uv=False),
        ]
        d = np.linalg.norm(Ph(O) - Pf(O), axis=1) / rg
        out[f"|P_h(o) - P_f(o)| / r_g {x} (end, mid)"] = [float(np.median(d[end])), float(np.median(d[mid]))]
        d = np.linalg.norm(h[x].outcomes(a_star) - Pf(hand(a_star)), axis=1) / rg
        out[f"|f{x}(a*) - P_f(hand(a*))| / r_g (end, mid)"] = [float(np.median(d[ea])), float(np.median(d[ma]))]
    # (e) the radial overshoot at the end: hand radius − object radius of g_x(ĥ_x(c)), by object radius
    r_o = np.linalg.norm(O, axis=1)
    for x in "AB":
        over = np.linalg.norm(hand(act[(x, x)]), axis=1) - r_o
        out[f"overshoot {x} at the end, r_o 0.4-0.55 / 0.55-0.7 / 0.7-0.9"] = [
            float(np.median(over[end & (r_o >= lo) & (r_o < hi)])) for lo, hi in ((0.4, 0.55), (0.55, 0.7), (0.7, 0.9))
        ]
    # (e) the reward and its model at the contexts where A's action touches with the hand and B's
    # does not: the true saliency reward of both postures and r̂_B's prediction of both
    idx = np.where(end & ok & (err[("B", "B")] > HAND_REACH))[0][:60]
    if len(idx):
        rA = [B.scene(act[("A", "A")][i], O[i])["reward"] for i in idx]
        rB = [B.scene(act[("B", "B")][i], O[i])["reward"] for i in idx]
        pA = [float(np.ravel(h["B"].predict(C[i], act[("A", "A")][i]))[0]) for i in idx]
        pB = [float(np.ravel(h["B"].predict(C[i], act[("B", "B")][i]))[0]) for i in idx]
        out["reward of A's hand contact, B's miss; r̂_B of both (end)"] = [
            float(np.median(rA)),
            float(np.median(rB)),
            float(np.median(pA)),
            float(np.median(pB)),
            float(len(idx)),
        ]
        # r̂_B's parts for both postures: −‖ĥ(c) − f̂(a)‖² and ê_a(a)
        parts = []
        for a_ in (act[("A", "A")][idx], act[("B", "B")][idx]):
            parts.append(float(np.median(-(((goal["B"][idx] - h["B"].outcomes(a_)) ** 2).sum(1)))))
            parts.append(float(np.median([h["B"].effort_action(a_[k]) for k in range(len(idx))])))
        out["-|hB-fB|^2, e_a of A's posture; of B's (end)"] = parts
    # (e) ĥ's use of x_{t−1}: the goal with x_{t−1} := o (the hand on the object), and the size of
    # ∂ĥ/∂x_{t−1} against ∂ĥ/∂o (finite differences) at the end and in the middle
    C_on = C.copy()
    C_on[:, 2:4] = O
    for x in "AB":
        e = np.linalg.norm(hand(g[x].inverse(h[x].goals(C_on))) - O, axis=1)
        out[f"contact h{x} g{x}, x_prev := o"] = [
            float((e[end] <= HAND_REACH).mean()),
            float((e[mid] <= HAND_REACH).mean()),
        ]
        jo, jx = np.zeros(len(C)), np.zeros(len(C))
        for j, acc in ((0, jo), (1, jo), (2, jx), (3, jx)):
            Cp, Cm = C.copy(), C.copy()
            Cp[:, j] += 1e-3
            Cm[:, j] -= 1e-3
            acc += (((h[x].goals(Cp) - h[x].goals(Cm)) / 2e-3) ** 2).sum(1)
        ratio = np.sqrt(jx / jo)
        out[f"|dh{x}/dx_prev| / |dh{x}/do| (end, mid)"] = [float(np.median(ratio[end])), float(np.median(ratio[mid]))]
    out["g models A, B"] = [A.babbling.n_models, B.babbling.n_models]
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--a", required=True, help="state A path, {s} = seed")
    ap.add_argument("--b", required=True, help="state B path, {s} = seed")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--eval-epochs", type=int, default=3)
    ap.add_argument("--contexts-from", choices=["A", "B"], default="B")
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    res = {}
    for s in a.seeds:
        r = measure_seed(load_state(a.a.format(s=s)), load_state(a.b.format(s=s)), a.eval_epochs, a.contexts_from)
        res[s] = r
        print(f"seed {s}: epochs {r['epochs']}, {r['n_end']} end contexts")
        for k, v in r.items():
            if isinstance(v, list):
                print(f"  {k:48s} " + " ".join("-" if x is None else f"{x:.3f}" for x in v))
    if a.json:
        a.json.write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
