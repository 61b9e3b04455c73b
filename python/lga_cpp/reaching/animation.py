"""``fig5_reaching.gif``: the paper's Fig. 5a as motion.

At each stage of learning that the driver snapshots (early, middle, late), the last
``MOTION_FRAMES × MOTION_STRIDE`` steps of that epoch are kept (:func:`motion_record`): the object
o_t, the executed action a_t and the noise-free reach a⁰_t = clip(g(ĥ(c_t))). :func:`write_reaching_gif`
plays them one after the other: the object region and the moving object, the executed arm (grey), the
noise-free arm (black) whose hand disk turns green when it touches the object. The arm, the object
region and the contact radii come from the run's parameters (``ReachingConfig``), never from
constants of this module. Written with matplotlib's Pillow animation writer; with the defaults the
file is a few hundred KB.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["MOTION_FRAMES", "MOTION_STRIDE", "STAGES", "motion_record", "write_reaching_gif"]

MOTION_FRAMES = 40  # frames per stage
MOTION_STRIDE = 4  # samples between frames: 40 × 4 steps of 0.02 = 3.2 world units of object path
STAGES = ("early", "middle", "late")  # the driver's snapshot names, in playing order


def motion_record(rec: dict, frames: int = MOTION_FRAMES, stride: int = MOTION_STRIDE) -> dict:
    """The frames of one epoch record (``ReachingExperiment.run_epoch()``): every ``stride``-th of its
    last ``frames × stride`` samples (fewer frames if the epoch is shorter), as JSON-able lists."""
    if frames < 1 or stride < 1:
        raise ValueError(f"frames and stride must be >= 1, got frames={frames}, stride={stride}")
    n = len(rec["object"])
    take = np.arange(n - 1, -1, -stride)[:frames][::-1]
    return {
        "stride": int(stride),
        "objects": np.round(rec["object"][take], 5).tolist(),
        "actions": np.round(rec["action"][take], 5).tolist(),
        "inverse_actions": np.round(rec["inverse_action"][take], 5).tolist(),
        "hand_contact": [bool(v) for v in np.asarray(rec["hand_contact"])[take]],
    }


def _stages(trial: dict) -> list[tuple[str, dict]]:
    snaps = trial.get("snapshots", {})
    return [(name, snaps[name]) for name in STAGES if name in snaps and snaps[name].get("motion")]


def write_reaching_gif(data: dict, path, config=None, fps: int = 10, size_px: int = 300) -> Path | None:
    """Write the GIF of the first trial of ``data`` (a results.json dict) to ``path``; returns the path,
    or None when no snapshot holds motion (a run from a version that did not record it).
    ``config``: the run's ReachingConfig (default: rebuilt from ``data["config"]``)."""
    from .. import _core
    from .config import ReachingConfig, make_params, with_added_fields

    if fps < 1 or size_px < 50:
        raise ValueError(f"fps must be >= 1 and size_px >= 50, got fps={fps}, size_px={size_px}")
    stages = _stages(data["trials"][0])
    if not stages:
        return None
    if config is None:
        config = ReachingConfig(**with_added_fields(data["config"]))
    exp = _core.ReachingExperiment(make_params(config), 0)  # geometry only: joints(q)
    frames = [(name, snap, k) for name, snap in stages for k in range(len(snap["motion"]["objects"]))]
    contact = {e["epoch"]: e.get("hand_contact") for e in data["trials"][0].get("epochs", [])}

    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Circle, Wedge

    dpi = 100
    fig, ax = plt.subplots(figsize=(size_px / dpi, size_px / dpi), dpi=dpi)
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.86)
    reach = float(np.abs(exp.joints(np.zeros(3))[-1]).max())  # the stretched arm's length
    lim = 1.05 * reach
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    # the object region: the annulus sector of the parameters
    ax.add_patch(
        Wedge(
            (0.0, 0.0),
            config.object_r_max,
            math.degrees(config.object_angle_min),
            math.degrees(config.object_angle_max),
            width=config.object_r_max - config.object_r_min,
            color="0.92",
            lw=0,
        )
    )
    obj = ax.add_patch(Circle((0, 0), _core.OBJECT_RADIUS, color="tab:red", lw=0))
    (trail,) = ax.plot([], [], ".", color="tab:red", ms=2, alpha=0.5)
    (executed,) = ax.plot([], [], "-", color="0.6", lw=2)
    (arm,) = ax.plot([], [], "-o", color="k", lw=2.5, ms=3)
    hand = ax.add_patch(Circle((0, 0), _core.HAND_RADIUS, color="k", alpha=0.6, lw=0))
    title = ax.set_title("", fontsize=9)

    def draw(i):
        name, snap, k = frames[i]
        m = snap["motion"]
        o = np.asarray(m["objects"][k])
        J = exp.joints(np.asarray(m["inverse_actions"][k]))
        E = exp.joints(np.asarray(m["actions"][k]))
        obj.center = o
        past = np.asarray(m["objects"][max(0, k - 12) : k + 1])
        trail.set_data(past[:, 0], past[:, 1])
        executed.set_data(E[:, 0], E[:, 1])
        arm.set_data(J[:, 0], J[:, 1])
        hand.center = J[-1]
        hand.set_color("tab:green" if m["hand_contact"][k] else "k")
        rate = contact.get(snap["epoch"])
        rate = "" if rate is None else f", hand contact {rate:.2f}"
        title.set_text(f"{name}: epoch {snap['epoch']}{rate}\nnoise-free reach g(ĥ(c)) (black)")
        return obj, trail, executed, arm, hand, title

    path = Path(path)
    anim = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    anim.save(path, writer=PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    return path
