"""fig5_reaching.gif (lga_cpp.reaching.animation): the frames the driver stores, and the GIF that
`lga reach` writes from them."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from lga_cpp.experiments.reaching import run_reaching
from lga_cpp.reaching.animation import MOTION_FRAMES, STAGES, motion_record, write_reaching_gif
from lga_cpp.reaching.config import ReachingConfig

TINY = dict(samples=3 * 250, trials=1, epoch_samples=250, replay_size=1000, replay_passes=1)


def _record(n: int) -> dict:
    t = np.arange(n, dtype=float)
    return {
        "object": np.column_stack([t, -t]),
        "action": np.column_stack([t, t, t]),
        "inverse_action": np.column_stack([-t, t, 0 * t]),
        "hand_contact": t % 3 == 0,
    }


def test_motion_record_takes_every_stride_th_of_the_last_samples_ending_at_the_last():
    m = motion_record(_record(100), frames=5, stride=4)
    assert [o[0] for o in m["objects"]] == [83, 87, 91, 95, 99]
    assert [a[0] for a in m["inverse_actions"]] == [-83, -87, -91, -95, -99]
    assert m["hand_contact"] == [False, True, False, False, True]
    assert m["stride"] == 4
    short = motion_record(_record(10), frames=40, stride=4)  # a short epoch gives fewer frames
    assert [o[0] for o in short["objects"]] == [1, 5, 9]
    with pytest.raises(ValueError, match="frames and stride"):
        motion_record(_record(10), frames=0)


def test_reach_writes_a_gif_of_every_stage_within_the_size_bound(tmp_path):
    result = run_reaching(ReachingConfig(**TINY), seed=2)
    paths = result.write(tmp_path)
    gif = paths["reaching_gif"]
    assert gif == tmp_path / "fig5_reaching.gif"
    snaps = result.trials[0]["snapshots"]
    assert [s for s in STAGES if s in snaps] == list(STAGES)
    assert all(len(snaps[s]["motion"]["objects"]) == MOTION_FRAMES for s in STAGES)
    with Image.open(gif) as im:
        assert im.format == "GIF"
        assert im.size == (300, 300)
        assert im.n_frames == len(STAGES) * MOTION_FRAMES
    assert 10_000 < gif.stat().st_size < 600_000

    # From results.json alone (what reach-merge does, without the config object): only the stages
    # that hold motion are played, and a results.json without any (an older run) gives no GIF.
    data = json.loads((tmp_path / "results.json").read_text())
    snaps = data["trials"][0]["snapshots"]
    for name in ("early", "late"):
        del snaps[name]["motion"]
    with Image.open(write_reaching_gif(data, tmp_path / "middle.gif")) as im:
        assert im.n_frames == MOTION_FRAMES
    del snaps["middle"]["motion"]
    assert write_reaching_gif(data, tmp_path / "none.gif") is None
    assert not (tmp_path / "none.gif").exists()
