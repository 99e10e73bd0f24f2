"""Gaps in keypoint tracks: which runs count, which are filled, and the values filled in."""

from __future__ import annotations

import numpy as np

from mtpi.data.gaps import fill_short_gaps, gap_counts, gap_lengths

NAN = np.nan


def track() -> np.ndarray:
    """(10, 2, 2): keypoint 0 lost at frames 2-3 (inner, 2 frames) and 9 (the end); keypoint 1
    lost at frames 0 (the start) and 3-7 (inner, 5 frames)."""
    t = np.arange(10, dtype=np.float64)
    kp = np.stack([np.stack([t, 2 * t], -1), np.stack([10 + t, -t], -1)], axis=1)
    kp[[2, 3, 9], 0] = NAN
    kp[[0, 3, 4, 5, 6, 7], 1] = NAN
    return kp


def test_runs_and_which_have_two_sides():
    starts, lengths, inner = gap_lengths(np.array([1, 1, 0, 0, 1, 1, 1, 0, 1], bool))
    assert starts.tolist() == [0, 4, 8] and lengths.tolist() == [2, 3, 1]
    assert inner.tolist() == [False, True, False]


def test_short_inner_gaps_are_interpolated_linearly_and_marked():
    kp = track()
    out, filled = fill_short_gaps(kp, max_gap=3)
    # keypoint 0 moves (t, 2t): the filled frames land on the line
    np.testing.assert_allclose(out[[2, 3], 0], [[2, 4], [3, 6]])
    assert filled[:, 0].tolist() == [False, False, True, True] + [False] * 6
    # the end gap and keypoint 1's 5-frame gap stay lost; its start gap too
    assert (
        np.isnan(out[9, 0]).all() and np.isnan(out[[0, 3, 7], 1]).all() and not filled[:, 1].any()
    )
    # a longer limit fills the 5-frame gap, on its line (10 + t, -t)
    out5, filled5 = fill_short_gaps(kp, max_gap=5)
    np.testing.assert_allclose(out5[3:8, 1], np.stack([10 + np.arange(3, 8), -np.arange(3, 8)], -1))
    assert filled5.sum() == 2 + 5
    # 0: nothing changes
    same, none = fill_short_gaps(kp, 0)
    np.testing.assert_array_equal(np.isnan(same), np.isnan(kp))
    assert not none.any()


def test_counts_split_short_long_and_edge_gaps():
    assert gap_counts(track(), short=3) == {"short": 1, "long": 1, "edge": 2}


def test_the_collect_summary_reports_a_stores_visibility_and_gaps(tmp_path):
    """Two episodes of 5 frames, keypoint 1 lost at frame 0 of each view (make_episode); the
    second also loses keypoint 3 at frame 2 in one view: 7 of 10 frames have every keypoint in
    both views as tracked, 9 of 10 as framed (one exact projection off the image); gaps: 4 at an
    episode's start, 1 short inner one."""
    from mtpi.data.collection import format_summary, visibility
    from mtpi.data.store import EpisodeStore
    from tests.test_store import make_episode

    store = EpisodeStore.create_or_open(tmp_path / "s", "lift", "robot")
    first, second = make_episode(seed=0), make_episode(seed=1)
    second.arrays["views/cam_right/keypoints"][2, 3] = np.nan
    for ep in (first, second):  # exact projections: inside the image but one of the second's
        for v in ep.attrs.views:
            ep.arrays[f"truth/views/{v}/keypoints"] = np.full((5, 5, 2), 4.0, np.float32)
    second.arrays["truth/views/cam_left/keypoints"][4, 0] = -3.0  # off the image's left edge
    store.write_episode(0, first)
    store.write_episode(1, second)
    vis = visibility(store)
    assert vis == {"all_framed": 0.9, "all_visible": 0.7,
                   "gaps": {"short": 1, "long": 0, "edge": 4}}  # fmt: skip
    line = format_summary({"attempts": 0, "task": "lift", "embodiment": "robot", "in_store": 2,
                           "visibility": vis})  # fmt: skip
    assert "90.0% of frames (framing), 70.0% as tracked" in line and "<= 3 frames 1" in line
