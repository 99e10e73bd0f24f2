"""The embodiment mask (``data.mask_embodiment``) against the simulator's own segmentation: the
robot's from forward kinematics + the robot model covers the rendered robot, the hand's from the
tracked joints covers the rendered hand, and both training windows and the evaluator's views come
out painted where the embodiment is."""

from __future__ import annotations

import numpy as np
import pytest

from mtpi.config import EvalConfig
from mtpi.core.schema import CameraParams
from mtpi.core.seeds import episode_seed
from mtpi.data.embodiment_mask import FILL, RobotMasker, hand_mask
from mtpi.data.windows import WindowDataset
from mtpi.evaluation.evaluator import Evaluator
from mtpi.policies.oracle import OraclePolicy
from mtpi.sim.config import TaskConfig
from tests.factories import VIEWS, make_recorder, record_with_masks

STORE_EPISODES = (2, 2)  # the `stores` fixture (conftest.py): lift at 64 px


@pytest.fixture(scope="module")
def recorded():
    out = {}
    for emb in ("robot", "human"):
        rec = make_recorder("lift", emb)
        out[emb] = (record_with_masks(rec, episode_seed(0, emb, 0)), rec.env.robot_geoms.copy())
        rec.close()
    return out


def coverage(mask: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """(share of the true pixels masked, share of the mask that is true) over all frames."""
    both = (mask & truth).sum()
    return both / max(truth.sum(), 1), both / max(mask.sum(), 1)


def test_robot_mask_from_joint_positions_matches_the_rendered_robot(recorded):
    r, robot_geoms = recorded["robot"]
    q, g = r.ep.arrays["robot/joint_pos"], r.ep.arrays["robot/gripper_qpos"]
    masker = RobotMasker("lift", 128, 128)
    try:
        for v in VIEWS:
            cam = CameraParams(**r.ep.attrs.cameras[v])
            truth = np.isin(r.seg[v], robot_geoms)
            mask = np.stack([masker.mask(q[t], g[t], cam) for t in range(len(q))])
            recall, precision = coverage(mask, truth)
            assert recall > 0.995, f"{v}: {recall:.3f} of the robot's pixels masked"
            assert precision > 0.8, f"{v}: {precision:.3f} of the mask on the robot"
            # the joints matter: the first frame's arm does not cover the last frame's
            stale = np.stack([masker.mask(q[0], g[0], cam)] * len(q))
            assert coverage(stale[-1:], truth[-1:])[0] < 0.9
    finally:
        masker.close()


def test_hand_mask_from_tracked_joints_covers_the_rendered_hand(recorded):
    r, _ = recorded["human"]
    for v in VIEWS:
        joints = r.ep.arrays[f"views/{v}/hand_joints"]  # the exact tracker here: no drops
        truth = np.isin(r.seg[v], r.manipulator)
        T, H, W = truth.shape
        mask = np.stack([hand_mask(joints[t], H, W) for t in range(T)])
        recall, precision = coverage(mask, truth)
        assert recall > 0.87, f"{v}: {recall:.3f} of the hand's pixels masked"
        assert precision > 0.6, f"{v}: {precision:.3f} of the mask on the hand"
        lost = np.full_like(joints[0], np.nan)
        assert not hand_mask(lost, H, W).any()  # a lost frame keeps its hand


def fill_share(images: np.ndarray, keypoints: np.ndarray) -> float:
    """Share of the (N, 2) keypoint pixels of (N, 3, S, S) images painted ``FILL``."""
    u, v = np.clip(keypoints.astype(int), 0, images.shape[-1] - 1).T
    px = images[np.arange(len(images)), :, v, u]
    return float((px == np.asarray(FILL)).all(-1).mean())


@pytest.mark.parametrize("embodiment", ["robot", "human"])
def test_masked_windows_paint_over_the_embodiment(stores, embodiment):
    path = str(stores / embodiment)
    plain = WindowDataset(path, horizon=4, image_size=64)
    masked = WindowDataset(path, horizon=4, image_size=64, mask_embodiment=True)
    a, b = plain[list(range(len(plain)))], masked[list(range(len(masked)))]
    kp = a["keypoints"].numpy()
    assert fill_share(b["image"].numpy(), kp) > 0.9  # the gripper / hand keypoints: painted
    assert fill_share(a["image"].numpy(), kp) < 0.05
    changed = (a["image"] != b["image"]).any(1).float().mean()
    assert 0.005 < changed < 0.4  # the embodiment, not the scene


def test_evaluator_paints_the_robot_in_what_the_policy_sees():
    cfg = EvalConfig(task=TaskConfig(name="lift"), mask_embodiment=True)
    ev = Evaluator(cfg, OraclePolicy())
    try:
        ev.env.reset(seed=5)
        images, kp = ev.render_views(), ev.current_keypoints()
        for view in range(len(images)):
            chw = images[view].transpose(2, 0, 1)[None].repeat(len(kp[view]), 0)
            assert fill_share(chw, kp[view]) == 1.0
    finally:
        ev.close()
