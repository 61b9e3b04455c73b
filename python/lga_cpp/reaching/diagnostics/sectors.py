"""Where reaching fails, by object angle and radius (``lga reach-diagnose --sectors``).

Over a few continued epochs of a trial:
  * hand contact of the noise-free g(ĥ(c)) and the mean distance ‖hand(g(ĥ(c))) − o‖ per
    object-angle sector (:func:`lga_cpp.reaching.metrics.contact_by_sector`) and per object radius;
  * per sector also the residuals of the epochs' best linear fits (the NRMSE fits of
    docs/design/reaching.md §7): goal detection ‖L(x̂*) − o‖ and self detection ‖L_f(x̂) − x‖
    (x̂ = f̂(a_t) of the executed action, x its true hand position): which of the two
    representations is off where reaching fails;
  * the goal-detection NRMSE of those epochs, and how much of x̂* = ĥ(c) the previous hand position
    x_{t−1} explains (NRMSE of the best linear fit from x_{t−1} alone, from o alone);
  * what that NRMSE is made of (:func:`lga_cpp.reaching.metrics.goal_nrmse_parts`): the fit of o
    with the rest of the context as well, and with a cubic of x̂* (a curved goal map).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..figures import _pyplot, _save
from ..metrics import contact_by_sector, goal_nrmse_parts, linear_fit_nrmse, linear_fit_residuals, object_sectors
from .trials import N_SECTORS

__all__ = ["N_SECTORS", "format_sector_diagnosis", "plot_sectors", "sector_diagnosis"]

RADIUS_FROM = np.arange(0.4, 0.9, 0.1)  # lower edges of the object-radius bins, each 0.1 wide


def sector_diagnosis(
    records: list, models: dict, trial: str = "", after_epoch: int = 0, angle_range: tuple = (0.0, np.pi)
) -> dict:
    """The sector and radius tables of the epoch records of one trial (``run_epoch()`` dicts, the
    epochs after ``after_epoch``), ``models`` the model counts after them; ``angle_range`` (radians)
    is the object region's, cut into the sectors. Returns
    {"trial", "from_epoch", "to_epoch", "hand_contact", "goal_nrmse", "goal_nrmse_from_previous_hand",
    "previous_hand_nrmse", "goal_nrmse_parts" (goal_nrmse_parts), "models",
    "sectors": [contact_by_sector rows + "goal_residual", "self_residual"],
    "radii": [{"from", "to", "n", "hand_contact", "reach_radius", "object_radius"}]}.
    ``lga reach-diagnose`` adds "previous_hand" (previous_hand_gain), which the text shows too."""
    if not records:
        raise ValueError("records must hold at least one epoch record")

    def cat(k):
        return np.concatenate([r[k] for r in records])

    o, hc, ih, c, goal = cat("object"), cat("hand_contact"), cat("inverse_hand"), cat("context"), cat("goal")
    outcome, hand = cat("outcome"), cat("hand")
    # Residuals of the best linear fits: goal ‖L(x̂*) − o‖, self ‖L_f(x̂) − x‖.
    goal_res, self_res = linear_fit_residuals(goal, o), linear_fit_residuals(outcome, hand)
    sector = object_sectors(o, N_SECTORS, *angle_range)
    rows = contact_by_sector(o, hc, ih, N_SECTORS, *angle_range)
    for k, r in enumerate(rows):
        m = sector == k
        nan = float("nan")  # an empty sector
        r["goal_residual"] = float(goal_res[m].mean()) if m.any() else nan
        r["self_residual"] = float(self_res[m].mean()) if m.any() else nan
    rad = np.hypot(o[:, 0], o[:, 1])
    radii = []
    for lo in RADIUS_FROM:
        m = (rad >= lo) & (rad < lo + 0.1)
        if m.any():
            radii.append(
                {
                    "from": float(lo),
                    "to": float(lo + 0.1),
                    "n": int(m.sum()),
                    "hand_contact": float(hc[m].mean()),
                    "reach_radius": float(np.linalg.norm(ih[m], axis=1).mean()),  # mean ‖hand(g(ĥ(c)))‖
                    "object_radius": float(rad[m].mean()),
                }
            )
    prev_hand = c[:, 2:4]  # x_{t−1}, the context's previous hand position
    return {
        "trial": trial,
        "from_epoch": after_epoch + 1,
        "to_epoch": after_epoch + len(records),
        "samples": len(o),
        "hand_contact": float(hc.mean()),
        "goal_nrmse": linear_fit_nrmse(goal, o),
        "goal_nrmse_from_previous_hand": linear_fit_nrmse(goal, prev_hand),
        "previous_hand_nrmse": linear_fit_nrmse(prev_hand, o),
        "goal_nrmse_parts": goal_nrmse_parts(goal, o, c[:, 2:]),  # c = (o; x_{t−1}; ε)
        "models": models,
        "sectors": rows,
        "radii": radii,
    }


def format_sector_diagnosis(d: dict) -> str:
    """The text of one trial's :func:`sector_diagnosis` (or of ``{"trial", "error"}``: the error)."""
    if "error" in d:
        return d["error"] + "\n"
    parts = d["goal_nrmse_parts"]
    lines = [
        f"{d['trial']}: epochs {d['from_epoch']}-{d['to_epoch']}, hand contact {d['hand_contact']:.3f}, "
        f"goal NRMSE from o {d['goal_nrmse']:.3f}, from x_(t-1) alone {d['goal_nrmse_from_previous_hand']:.3f}"
        f" (x_(t-1) -> o NRMSE {d['previous_hand_nrmse']:.3f}); models {d['models']}",
        f"   goal NRMSE {parts['linear']:.3f} (affine in x*); with x_(t-1), eps as well {parts['with_rest']:.3f};"
        f" cubic in x* {parts['cubic']:.3f}; both {parts['cubic_with_rest']:.3f}",
    ]
    if "previous_hand" in d:  # added by lga reach-diagnose: previous_hand_gain
        a = np.asarray(d["previous_hand"]["gain"])
        lines.append(
            f"   |dh/dx_(t-1)| / |dh/do| {d['previous_hand']['ratio']:.3f}; x* ~ D(o + A x_(t-1)) with"
            f" A = [[{a[0, 0]:.3f}, {a[0, 1]:.3f}], [{a[1, 0]:.3f}, {a[1, 1]:.3f}]]"
        )
    lines.append("   object angle   samples  hand contact  |hand(g(h(c))) - o|  goal |L(x*) - o|  self |L_f(x^) - x|")
    for r in d["sectors"]:
        lines.append(
            f"   {r['from_deg']:5.0f}-{r['to_deg']:3.0f} deg  {r['n']:8d}  {r['hand_contact']:12.3f}  {r['hand_error']:18.3f}"
            f"  {r['goal_residual']:16.3f}  {r['self_residual']:18.3f}"
        )
    lines.append("   object radius  samples  hand contact  mean |hand(g(h(c)))|")
    for r in d["radii"]:
        lines.append(
            f"   {r['from']:.1f}-{r['to']:.1f}        {r['n']:8d}  {r['hand_contact']:12.3f}  {r['reach_radius']:10.3f}"
            f" (|o| {r['object_radius']:.3f})"
        )
    return "\n".join(lines) + "\n"


def plot_sectors(results: list, path, after_epoch: int) -> Path:
    """fig_sectors.png: hand contact and the two fit residuals against the object angle, one line
    per trial (``results`` = :func:`sector_diagnosis` dicts; ``after_epoch`` titles the figure)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True)
    for res in results:
        mid = [0.5 * (r["from_deg"] + r["to_deg"]) for r in res["sectors"]]
        axes[0].plot(mid, [r["hand_contact"] for r in res["sectors"]], "-o", label=res["trial"])
        (line,) = axes[1].plot(mid, [r["self_residual"] for r in res["sectors"]], "-o", label=f"{res['trial']} self")
        axes[1].plot(mid, [r["goal_residual"] for r in res["sectors"]], "--", color=line.get_color(), alpha=0.6)
    axes[0].set_ylabel("hand contact of g(ĥ(c))")
    axes[1].set_ylabel("residual of the linear fit")
    axes[1].set_title("solid: self ‖L_f(x̂) − x‖,  dashed: goal ‖L(x̂*) − o‖", fontsize=10)
    axes[0].set_title("hand contact by object angle", fontsize=10)
    for ax in axes:
        ax.set_xlabel("object angle (degrees)")
        rows = results[0]["sectors"] if results else []
        if rows:
            ax.set_xticks([r["from_deg"] for r in rows] + [rows[-1]["to_deg"]])
        ax.grid(alpha=0.3)
    axes[0].set_ylim(0, 1.05)
    axes[0].legend(fontsize=8)
    return _save(fig, path, f"where reaching fails ({len(results)} trials, the epochs after {after_epoch})", dpi=100)
