"""Test-time scene perturbations (``mtpi.sim.perturb``) against the simulator: moved cameras are
re-calibrated exactly (the robot's keypoints project onto the gripper in the moved views),
lighting and appearance change pixels but not geometry, draws are seeded per factor, and
``restore`` gives the scene back as built."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mtpi.geometry.camera import project
from mtpi.sim.cameras import camera_params
from mtpi.sim.config import PerturbConfig
from mtpi.sim.perturb import ScenePerturbation
from mtpi.sim.rendering import FastRenderer
from mtpi.sim.tasks import make_env
from mtpi.sim.tasks.spec import DEFAULT_CAMERAS

VIEWS = [c.name for c in DEFAULT_CAMERAS]


@pytest.fixture(scope="module")
def scene():
    env = make_env("serve", "robot")
    renderer = FastRenderer(env.mj_model, 128, 128)
    yield env, renderer
    renderer.close()
    env.close()


def views(env, renderer) -> np.ndarray:
    return np.stack([renderer.rgb(env.mj_data, v) for v in VIEWS])


def keypoints_on_gripper(env, renderer) -> float:
    """Share of the gripper keypoints, projected with the calibration read now, that land on
    the rendered gripper (dilated by a pixel)."""
    import cv2

    hits = []
    for v in VIEWS:
        cam = camera_params(env.mj_model, env.mj_data, v, 128, 128)
        uv, _ = project(env.keypoints_3d(), np.asarray(cam.K), np.asarray(cam.cam_to_world))
        gripper = np.isin(renderer.segmentation(env.mj_data, v), env.gripper_geoms)
        gripper = cv2.dilate(gripper.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        u, w = np.clip(uv.astype(int), 0, 127).T
        hits.extend(gripper[w, u])
    return float(np.mean(hits))


def test_moved_cameras_are_recalibrated_exactly(scene):
    env, renderer = scene
    env.reset(seed=4)
    before = [camera_params(env.mj_model, env.mj_data, v, 128, 128) for v in VIEWS]
    p = ScenePerturbation(env, PerturbConfig(camera_eye_m=0.05, camera_target_m=0.03))
    info = p.apply(seed=11)
    try:
        moved = [camera_params(env.mj_model, env.mj_data, v, 128, 128) for v in VIEWS]
        for b, m, v in zip(before, moved, VIEWS, strict=True):
            shift = np.linalg.norm(np.subtract(m.cam_to_world, b.cam_to_world)[:3, 3])
            assert 0 < shift <= 0.05 * np.sqrt(3) + 1e-9
            assert shift == pytest.approx(info[f"{v}_eye_shift_m"])
        assert keypoints_on_gripper(env, renderer) == 1.0
        # the old calibration no longer fits the moved views: it misses the gripper somewhere
        stale = [
            project(env.keypoints_3d(), np.asarray(b.K), np.asarray(b.cam_to_world))[0]
            for b in before
        ]
        fresh = [
            project(env.keypoints_3d(), np.asarray(m.K), np.asarray(m.cam_to_world))[0]
            for m in moved
        ]
        assert max(np.abs(s - f).max() for s, f in zip(stale, fresh, strict=True)) > 2.0
    finally:
        p.restore()


def test_draws_are_seeded_per_factor_and_restore_gives_the_scene_back(scene):
    env, renderer = scene
    env.reset(seed=4)
    p = ScenePerturbation(env, PerturbConfig())
    p.apply(seed=0)
    built = views(env, renderer)
    both = ScenePerturbation(env, PerturbConfig(camera_eye_m=0.05, light=0.5))
    cams_only = ScenePerturbation(env, PerturbConfig(camera_eye_m=0.05))
    a = both.apply(seed=3)
    b = cams_only.apply(seed=3)  # the cameras draw the same with or without lighting
    assert a["cam_left_eye_shift_m"] == b["cam_left_eye_shift_m"]
    assert both.apply(seed=3) == a and both.apply(seed=4) != a
    both.restore()
    mujoco.mj_forward(env.mj_model, env.mj_data)
    assert np.array_equal(views(env, renderer), built)


@pytest.mark.parametrize(
    "cfg", [PerturbConfig(light=0.5), PerturbConfig(appearance=0.25)], ids=["light", "appearance"]
)
def test_lighting_and_appearance_change_pixels_not_geometry(scene, cfg):
    env, renderer = scene
    env.reset(seed=4)
    plain = views(env, renderer)
    seg = [renderer.segmentation(env.mj_data, v) for v in VIEWS]
    p = ScenePerturbation(env, cfg)
    try:
        p.apply(seed=5)
        changed = views(env, renderer)
        assert np.abs(changed.astype(int) - plain).mean() > 2.0  # a visible change
        for v, s in zip(VIEWS, seg, strict=True):
            assert np.array_equal(renderer.segmentation(env.mj_data, v), s)  # nothing moved
        if cfg.appearance:  # the robot keeps its colours: only objects and surfaces change
            robot = np.isin(seg[0], env.robot_geoms)
            assert np.array_equal(changed[0][robot], plain[0][robot])
    finally:
        p.restore()


def test_bad_magnitudes_are_refused():
    with pytest.raises(ValueError, match="perturb.light must be < 1"):
        PerturbConfig(light=1.5)
    with pytest.raises(ValueError, match="camera_eye_m must be >= 0"):
        PerturbConfig(camera_eye_m=-0.1)
