"""Window dataset and mixed batches: anchors, padding, masks, seeded subsets, human fraction."""

import numpy as np
import pytest
import torch
from torch.utils.data import ConcatDataset

from mtpi.core import schema
from mtpi.data.store import EpisodeStore
from mtpi.data.windows import MixedBatchSampler, WindowDataset, split_demos
from tests.factories import make_episode


@pytest.fixture
def stores(tmp_path):
    paths = {}
    for emb, n in (("robot", 3), ("human", 4)):
        store = EpisodeStore.create_or_open(tmp_path / emb, "lift", emb)
        for i in range(n):
            ep = make_episode(seed=10 * i + len(emb), T=6, embodiment=emb)
            if emb == "human":
                ep.attrs.cameras = {}  # human video has no calibration: it must not be needed
            store.write_episode(i, ep)
        paths[emb] = tmp_path / emb
    return paths


def test_windows_anchor_padding_and_masks(stores):
    ds = WindowDataset(stores["robot"], horizon=4, image_size=24)
    # make_episode puts a NaN at frame 0 of each view: those frames are never anchors
    assert len(ds) == 3 * 2 * 5
    assert all(t != 0 for _, t in ds.index)
    store = EpisodeStore.open(stores["robot"])
    kp = np.asarray(store.read_array(0, "views/cam_left/keypoints")) * [24 / 32, 1.0]  # resized
    kp = kp.astype(np.float32)
    s = ds[int(np.flatnonzero((ds.index[:, 0] == 0) & (ds.index[:, 1] == 3))[0])]
    np.testing.assert_array_equal(s["keypoints"].numpy(), kp[3])
    np.testing.assert_array_equal(s["future"].numpy(), kp[[4, 5, 5, 5]])  # last frame repeated
    assert (
        s["future_mask"].all()
        and s["image"].shape == (3, 24, 24)
        and s["image"].dtype == torch.uint8
    )
    s1 = ds[int(np.flatnonzero((ds.index[:, 0] == 0) & (ds.index[:, 1] == 1))[0])]
    assert s1["future_mask"].all()
    # a NaN future point is masked and zero-filled
    ds.keypoints[0][2, 3] = np.nan
    s = ds[int(np.flatnonzero((ds.index[:, 0] == 0) & (ds.index[:, 1] == 1))[0])]
    assert not s["future_mask"][0, 3] and s["future_mask"].sum() == 4 * 5 - 1
    assert torch.isfinite(s["future"]).all()


def test_resize_scales_keypoints(stores):
    ds = WindowDataset(stores["robot"], horizon=2, image_size=48)  # stored 32 x 24 -> 48 x 48
    store = EpisodeStore.open(stores["robot"])
    kp = np.asarray(store.read_array(0, "views/cam_left/keypoints"))
    s = ds[int(np.flatnonzero((ds.index[:, 0] == 0) & (ds.index[:, 1] == 2))[0])]
    np.testing.assert_allclose(s["keypoints"].numpy(), kp[2] * [48 / 32, 48 / 24], rtol=1e-6)


def test_human_windows_need_no_cameras(stores):
    ds = WindowDataset(stores["human"], horizon=3, image_size=24)
    assert len(ds) == 4 * 2 * 5 and int(ds[0]["embodiment"]) == 1


def test_demo_subsets_are_seeded_nested_and_apart_from_the_validation_pool():
    store = list(range(52))
    picks = {tuple(split_demos(store, 10, 2, seed)[0]) for seed in range(5)}
    assert len(picks) == 5 and tuple(range(2, 12)) not in picks  # random, not the first n
    for seed in range(5):
        five, val = split_demos(store, 5, 2, seed)
        ten, val10 = split_demos(store, 10, 2, seed)
        fifty, _ = split_demos(store, 50, 2, seed)
        assert val == val10 == [0, 1]  # one validation pool for every count and seed
        assert set(five) < set(ten) < set(fifty) and len(five) == 5 and len(ten) == 10
        assert not set(fifty) & set(val)
    assert split_demos(store, 10, 2, 3) == split_demos(store, 10, 2, 3)
    assert split_demos(store, None, 2, 0)[0] == list(range(2, 52))
    # the validation pool does not move when the store grows
    assert split_demos(list(range(30)), 5, 2, 0)[1] == [0, 1]
    with pytest.raises(ValueError, match="12 episodes needed"):
        split_demos(list(range(11)), 10, 2, 0)


def test_mixed_batches_hold_the_human_fraction(stores):
    robot = WindowDataset(stores["robot"], horizon=2, image_size=24)
    human = WindowDataset(stores["human"], horizon=2, image_size=24)
    both = ConcatDataset([robot, human])
    sampler = MixedBatchSampler(len(robot), len(human), batch_size=8, human_fraction=0.75, seed=0)
    batches = list(sampler)
    assert len(batches) == len(sampler) > 0
    for b in batches:
        emb = [int(both[i]["embodiment"]) for i in b]
        assert len(b) == 8 and sum(emb) == 6
    # the smaller (robot) side is cycled: every robot sample appears
    assert {i for b in batches for i in b if i < len(robot)} == set(range(len(robot)))
    assert list(MixedBatchSampler(len(robot), len(human), 8, 0.75, seed=0)) == batches
    with pytest.raises(ValueError):
        MixedBatchSampler(len(robot), len(human), 8, 1.5)
    robot_only = MixedBatchSampler(len(robot), 0, 8, 0.5)
    assert all(i < len(robot) for b in robot_only for i in b)
    assert schema.EMBODIMENTS == ("robot", "human")


def test_a_short_gap_filled_makes_its_frame_an_anchor(tmp_path):
    """Frame 2 lost in every view (an inner gap of one frame): without data.fill_gaps it is no
    anchor; with fill_gaps=1 it is, at the midpoint of frames 1 and 3 (resized as stored)."""
    ep = make_episode(seed=3, T=6, embodiment="robot")
    for v in ep.attrs.views:
        ep.arrays[f"views/{v}/keypoints"][2] = np.nan
    store = EpisodeStore.create_or_open(tmp_path / "s", "lift", "robot")
    store.write_episode(0, ep)
    plain = WindowDataset(tmp_path / "s", horizon=2, image_size=32)
    filled = WindowDataset(tmp_path / "s", horizon=2, image_size=32, fill_gaps=1)
    assert 2 not in plain.index[:, 1] and 2 in filled.index[:, 1]
    assert len(filled) == len(plain) + len(ep.attrs.views)
    assert plain.filled_keypoints == 0 and filled.filled_keypoints == 5 * len(ep.attrs.views)

    def anchor(ds, t):  # the first view's sample at frame t
        return ds[int(np.flatnonzero((ds.index[:, 0] == 0) & (ds.index[:, 1] == t))[0])]

    midpoint = (anchor(plain, 1)["keypoints"] + anchor(plain, 3)["keypoints"]) / 2
    torch.testing.assert_close(anchor(filled, 2)["keypoints"], midpoint)
