"""Window dataset and mixed batches: anchors, padding, masks, seeded subsets, human fraction."""

import numpy as np
import pytest
import torch
from torch.utils.data import ConcatDataset

from mtpi.core import schema
from mtpi.data.store import EpisodeStore
from mtpi.data.windows import MixedBatchSampler, WindowDataset, select_episodes, split_episodes
from tests.test_store import make_episode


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


def test_seeded_subsets_are_random_not_first_n():
    picks = {tuple(select_episodes(list(range(100)), 10, seed)) for seed in range(5)}
    assert len(picks) == 5 and (tuple(range(10)) not in picks)
    assert select_episodes(list(range(100)), 10, 3) == select_episodes(list(range(100)), 10, 3)
    train, val = split_episodes(list(range(20)), 0.1, seed=0)
    assert len(val) == 2 and not set(train) & set(val) and sorted(train + val) == list(range(20))
    assert split_episodes(list(range(20)), 0.1, seed=0) == (train, val)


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
