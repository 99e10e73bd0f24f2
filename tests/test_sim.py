"""Simulation and recording checked against geometry and simulator ground truth.

Recording is slow (software rendering), so recorders and recorded episodes are shared per module:
``recorder(task, embodiment)`` builds each environment once and ``recorded(task, embodiment, i)``
records episode ``i`` of the default seed stream once, keeping the segmentation masks of both
calibrated views at every stored frame. Human recorders use an exact tracker (no noise, jitter
or drops), so their stored keypoints are the exact projections of the hand joints. MUJOCO_GL is
set in conftest.py before mujoco is imported.
"""

from __future__ import annotations

import cv2
import mujoco
import numpy as np
import pytest

from mtpi.core import schema
from mtpi.core.seeds import episode_seed
from mtpi.data.recorder import EmbodimentConfig, RecordConfig, Recorder
from mtpi.geometry import project, projection_matrix, triangulate
from mtpi.sim.cameras import camera_params
from mtpi.sim.config import CameraConfig, TaskConfig
from mtpi.sim.tracker import TrackerConfig
from tests.factories import (
    EXACT,
    SEED,
    VIEWS,
    Recorded,
    make_recorder,
    record_with_masks,
)

DILATE = np.ones((3, 3), np.uint8)


@pytest.fixture(scope="module")
def recorder():
    cache: dict[tuple[str, str], Recorder] = {}

    def get(task: str, embodiment: str) -> Recorder:
        if (task, embodiment) not in cache:
            cache[(task, embodiment)] = make_recorder(task, embodiment)
        return cache[(task, embodiment)]

    yield get
    for rec in cache.values():
        rec.close()


@pytest.fixture(scope="module")
def recorded(recorder):
    cache: dict[tuple[str, str, int], Recorded] = {}

    def get(task: str, embodiment: str, index: int = 0) -> Recorded:
        key = (task, embodiment, index)
        if key not in cache:
            rec = recorder(task, embodiment)
            cache[key] = record_with_masks(rec, episode_seed(SEED, embodiment, index))
        return cache[key]

    return get


def stored_projections(ep: schema.Episode) -> np.ndarray:
    """(V, 3, 4) projection matrices from the stored calibration."""
    return np.stack(
        [
            projection_matrix(
                np.asarray(ep.attrs.cameras[v]["K"]),
                np.asarray(ep.attrs.cameras[v]["cam_to_world"]),
            )
            for v in VIEWS
        ]
    )


def inside_image(uv: np.ndarray, width: int, height: int) -> np.ndarray:
    u, v = uv[..., 0], uv[..., 1]
    return np.isfinite(uv).all(-1) & (u >= 0) & (u < width) & (v >= 0) & (v < height)


def on_mask_fraction(kp: np.ndarray, masks: np.ndarray, keep: np.ndarray | None = None) -> float:
    """Fraction of in-image keypoints (T, K, 2) whose pixel (floor u, floor v) is on ``masks``."""
    T, H, W = masks.shape
    ok = inside_image(kp, W, H) if keep is None else keep & inside_image(kp, W, H)
    t, k = np.nonzero(ok)
    assert t.size > 0, "no keypoint inside the image"
    u = np.floor(kp[t, k, 0]).astype(int)
    v = np.floor(kp[t, k, 1]).astype(int)
    return float(masks[t, v, u].mean())


# ----------------------------------------------------------------------------- triangulation


@pytest.mark.parametrize(
    ("task", "embodiment"),
    [("lift", "robot"), ("serve", "robot"), ("drawer", "robot"), ("lift", "human")],
)
def test_stored_keypoints_triangulate_to_truth(recorded, task, embodiment):
    ep = recorded(task, embodiment).ep
    assert ep is not None
    P = stored_projections(ep)
    uv = np.stack([ep.arrays[f"views/{v}/keypoints"] for v in VIEWS]).astype(np.float64)
    truth = ep.arrays["truth/keypoints_3d"].astype(np.float64)
    X, reproj = triangulate(uv, P)
    both = np.isfinite(uv).all(-1).all(0)  # seen (inside the image) in both views
    # (test_all_keypoints_stay_in_both_views holds the cameras to >= 98% of frames)
    assert both.mean() > 0.75, f"only {both.mean():.0%} of keypoints are seen in both views"
    assert np.isfinite(X[both]).all()
    err = np.linalg.norm(X[both] - truth[both], axis=-1)
    assert err.max() < 1e-3, f"triangulation error up to {1e3 * err.max():.3f} mm"
    assert np.nanmax(reproj[both]) < 0.05  # px: stored 2D and stored cameras agree
    # the keypoints move (a frozen scene would triangulate trivially)
    assert np.ptp(truth[:, 0], axis=0).max() > 0.05


def test_a_palm_anchor_is_rigid_in_the_hand_and_triangulates(tmp_path):
    """``hand_anchor=palm``: the anchor keypoint is ``PALM_ANCHOR`` in the hand frame, so in
    every frame it sits |PALM_ANCHOR| from the wrist joint; its stored pixels triangulate to it;
    the other four keypoints are the same hand joints as with the wrist anchor."""
    from mtpi.sim.hand import PALM_ANCHOR

    seed = episode_seed(SEED, "human", 0)
    emb = EmbodimentConfig(name="human", tracker=EXACT, hand_anchor="palm")
    rec = Recorder(TaskConfig(name="lift"), emb, RecordConfig())
    try:
        ep = rec.record(seed)
    finally:
        rec.close()
    assert ep is not None and ep.attrs.hand_subset == [schema.NUM_HAND_JOINTS, 2, 4, 5, 8]
    truth = ep.arrays["truth/keypoints_3d"].astype(np.float64)
    wrist = ep.arrays["truth/hand_joints_3d"][:, 0].astype(np.float64)
    np.testing.assert_allclose(
        np.linalg.norm(truth[:, 0] - wrist, axis=-1), np.linalg.norm(PALM_ANCHOR), atol=1e-5
    )
    joints = ep.arrays["truth/hand_joints_3d"][:, [2, 4, 5, 8]]
    np.testing.assert_allclose(truth[:, 1:], joints, atol=1e-6)
    uv = np.stack([ep.arrays[f"views/{v}/keypoints"][:, 0] for v in VIEWS]).astype(np.float64)
    X, _ = triangulate(uv, stored_projections(ep))
    seen = np.isfinite(uv).all(-1).all(0)
    assert seen.mean() > 0.9
    assert np.linalg.norm(X[seen] - truth[seen, 0], axis=-1).max() < 1e-3


# ----------------------------------------------------------------------------- keypoints on masks


@pytest.mark.parametrize("embodiment", ["robot", "human"])
def test_keypoints_land_on_manipulator_mask(recorded, embodiment):
    r = recorded("lift", embodiment)
    ep = r.ep
    assert ep is not None
    truth3d = ep.arrays["truth/keypoints_3d"].astype(np.float64)
    for v in VIEWS:
        seg = r.seg[v]
        assert seg.shape[0] == ep.attrs.length
        manip = np.isin(seg, r.manipulator)
        assert manip.any(axis=(1, 2)).all(), f"{v}: manipulator not rendered in some frame"
        manip_d = np.stack([cv2.dilate(m.astype(np.uint8), DILATE) for m in manip]).astype(bool)
        obj = np.isin(seg, r.obj)
        kp = ep.arrays[f"views/{v}/keypoints"]
        T, H, W = seg.shape
        ok = inside_image(kp, W, H)

        # A keypoint hidden behind the grasped cube (the far finger) legitimately lands on the
        # cube: exclude those, but only when the point really is behind the cube's centre.
        cam = ep.attrs.cameras[v]
        K, T_cw = np.asarray(cam["K"]), np.asarray(cam["cam_to_world"])
        _, kp_depth = project(truth3d, K, T_cw)
        _, obj_depth = project(r.obj_pos, K, T_cw)
        t, k = np.nonzero(ok)
        u, vv = np.floor(kp[t, k, 0]).astype(int), np.floor(kp[t, k, 1]).astype(int)
        on_obj = np.zeros_like(ok)
        on_obj[t, k] = obj[t, vv, u] & ~manip_d[t, vv, u]
        behind = kp_depth > obj_depth[:, None]
        occluded = on_obj & behind
        assert occluded.sum() <= 0.15 * ok.sum(), f"{v}: {occluded.sum()} keypoints on the object"

        frac_all = on_mask_fraction(kp, manip_d)
        frac = on_mask_fraction(kp, manip_d, keep=~occluded)
        assert frac >= 0.9, f"{v}: only {frac:.1%} of unoccluded keypoints on the manipulator"
        assert frac_all >= 0.85, f"{v}: only {frac_all:.1%} of keypoints on the manipulator"

        # the check can fail: keypoints 40 px (~12 cm) off miss the manipulator
        for shift in ((40, 0), (-40, 0), (0, 40)):
            shifted = kp + np.asarray(shift, np.float32)
            if inside_image(shifted, W, H).sum() < 20:
                continue
            wrong = on_mask_fraction(shifted, manip_d)
            assert wrong < 0.5, f"{v}: shift {shift} still lands on the mask ({wrong:.0%})"
        # nor do they mostly land on the object
        assert on_mask_fraction(kp, obj) < 0.2


# ----------------------------------------------------------------------------- determinism


def assert_episodes_equal(a: schema.Episode, b: schema.Episode) -> None:
    assert set(a.arrays) == set(b.arrays)
    for key in sorted(a.arrays):
        x, y = a.arrays[key], b.arrays[key]
        assert x.dtype == y.dtype and x.shape == y.shape, key
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), f"{key} differs"
    assert a.attrs == b.attrs


@pytest.mark.slow  # ~20-30 s; the fast suite must stay under 15 min on 2 cores
@pytest.mark.parametrize("embodiment", ["robot", "human"])
def test_recording_is_deterministic(recorder, recorded, embodiment):
    s0 = episode_seed(SEED, embodiment, 0)
    # seed s0, then seed s1, then s0 again, all with one recorder (the first two come from the
    # module cache, recorded with an on_frame callback; the last one without)
    first_rec = recorded("lift", embodiment, 0)
    other_rec = recorded("lift", embodiment, 1)
    assert first_rec.order < other_rec.order
    assert other_rec.ep.attrs.seed == episode_seed(SEED, embodiment, 1) != s0
    first, other = first_rec.ep, other_rec.ep
    rec = recorder("lift", embodiment)
    again = rec.record(s0)
    fresh_rec = make_recorder("lift", embodiment)
    try:
        fresh = fresh_rec.record(s0)
    finally:
        fresh_rec.close()
    assert first is not None and other is not None and again is not None and fresh is not None
    assert_episodes_equal(first, again)
    assert_episodes_equal(first, fresh)
    for v in VIEWS:
        a, b = first.arrays[f"views/{v}/keypoints"], other.arrays[f"views/{v}/keypoints"]
        n = min(len(a), len(b))
        assert not np.array_equal(a[:n], b[:n], equal_nan=True)
    assert first.attrs.task_info != other.attrs.task_info


def test_episode_seed_streams():
    seeds = {
        episode_seed(0, s, i, a)
        for s in ("robot", "human", "eval")
        for i in range(3)
        for a in range(2)
    }
    assert len(seeds) == 18
    assert episode_seed(0, "robot", 1) == episode_seed(0, "robot", 1)
    assert episode_seed(0, "robot", 1) != episode_seed(1, "robot", 1)
    assert all(0 <= s < 2**32 for s in seeds)


# ----------------------------------------------------------------------------- demonstrators

COMBOS = [
    ("lift", "robot"),
    ("lift", "human"),
    ("serve", "robot"),
    ("serve", "human"),
    ("drawer", "robot"),
    ("drawer", "human"),
]


@pytest.mark.parametrize(("task", "embodiment"), COMBOS)
def test_demonstrator_succeeds(recorded, task, embodiment):
    for index in (0, 1):
        r = recorded(task, embodiment, index)
        ep = r.ep
        assert ep is not None, f"{task}/{embodiment} demonstrator failed on episode {index}"
        attrs = ep.attrs
        assert attrs.success and attrs.task == task and attrs.embodiment == embodiment
        assert attrs.seed == episode_seed(SEED, embodiment, index)
        assert attrs.length == len(ep.arrays["truth/keypoints_3d"]) > 10
        assert attrs.views == list(VIEWS)
        final = r.obj_pos[-1]
        start = r.obj_pos[0]
        if task == "lift":
            assert final[2] - start[2] > 0.09
        elif task == "serve":
            plate = np.asarray(attrs.task_info["plate_xy"])
            assert np.linalg.norm(final[:2] - plate) < 0.075
            assert abs(final[2] - start[2]) < 0.02  # put down, not held up
        else:
            assert abs(final[1]) < 0.015 < abs(start[1])
        for v in VIEWS:
            assert ep.arrays[f"views/{v}/rgb"].shape == (attrs.length, 128, 128, 3)
            assert ep.arrays[f"views/{v}/rgb"].std() > 5  # not a blank render


@pytest.mark.parametrize(("task", "embodiment"), COMBOS)
def test_all_keypoints_stay_in_both_views(recorded, task, embodiment):
    """The task's cameras frame both embodiments' demos: all 5 exact keypoint projections are
    inside both images in at least 98% of the frames of episodes 0 and 1."""
    inside = []
    for index in (0, 1):
        ep = recorded(task, embodiment, index).ep
        views = [ep.arrays[f"truth/views/{v}/keypoints"] for v in VIEWS]
        inside.append(np.logical_and.reduce([inside_image(k, 128, 128).all(-1) for k in views]))
    share = np.concatenate(inside).mean()
    assert share >= 0.98, f"{task}/{embodiment}: all keypoints in both views in {share:.1%}"


def test_demonstrator_rgb_matches_segmentation(recorded):
    """The stored RGB shows the scene the masks describe: the red cube is where its mask is."""
    r = recorded("lift", "robot")
    for v in VIEWS:
        rgb = r.ep.arrays[f"views/{v}/rgb"][0].astype(int)
        cube = np.isin(r.seg[v][0], r.obj)
        redness = rgb[..., 0] - (rgb[..., 1] + rgb[..., 2]) / 2
        assert cube.sum() > 50
        assert redness[cube].mean() > redness[~cube].mean() + 40


# each direction once, each embodiment once (the other two pairs: test_drawer_both_... draws
# a direction per episode and checks where the door starts)
@pytest.mark.parametrize(("direction", "embodiment"), [("left", "robot"), ("right", "human")])
def test_drawer_direction(direction, embodiment):
    rec = make_recorder("drawer", embodiment, direction=direction)
    door: list[float] = []
    try:
        ep = rec.record(
            episode_seed(SEED, embodiment, 0), on_frame=lambda env, r: door.append(env.door_y())
        )
        final = rec.env.door_y()
    finally:
        rec.close()
    assert ep is not None
    assert ep.attrs.task_info["direction"] == direction
    sign = 1.0 if direction == "left" else -1.0  # pushing left (+y) closes a door open at -y
    assert -sign * door[0] > 0.09  # starts open on the side it is pushed from
    assert sign * (door[-1] - door[0]) > 0.08  # moved in the pushed direction
    assert abs(door[-1]) < 0.015 and abs(final) < 0.015  # ends closed


def test_drawer_both_draws_a_direction_per_episode(recorded):
    """direction=both: each episode draws left or right, and the door starts on the other side."""
    for emb in ("robot", "human"):
        for i in (0, 1):
            r = recorded("drawer", emb, i)
            info = r.ep.attrs.task_info
            assert info["direction"] in ("left", "right")
            sign = 1.0 if info["direction"] == "left" else -1.0
            assert np.isclose(r.obj_pos[0, 1], -sign * info["door_offset"], atol=1e-6)


# ----------------------------------------------------------------------------- human specifics


def test_human_arrays(recorded):
    ep = recorded("lift", "human").ep
    T = ep.attrs.length
    subset = list(schema.DEFAULT_HAND_SUBSET)
    assert ep.arrays["truth/hand_joints_3d"].shape == (T, 21, 3)
    np.testing.assert_array_equal(
        ep.arrays["truth/keypoints_3d"], ep.arrays["truth/hand_joints_3d"][:, subset]
    )
    assert not any(k.startswith("robot/") for k in ep.arrays)
    assert "views/cam_wrist/rgb" not in ep.arrays
    for v in VIEWS:
        joints = ep.arrays[f"views/{v}/hand_joints"]
        assert joints.shape == (T, 21, 2) and joints.dtype == np.float32
        np.testing.assert_array_equal(
            ep.arrays[f"views/{v}/keypoints"], joints[:, subset], strict=True
        )
        # exact tracker: the stored keypoints are the exact projections of the 3D joints
        cam = ep.attrs.cameras[v]
        uv, depth = project(
            ep.arrays["truth/hand_joints_3d"].astype(np.float64),
            np.asarray(cam["K"]),
            np.asarray(cam["cam_to_world"]),
        )
        assert (depth > 0).all()
        ok = np.isfinite(joints).all(-1)
        assert ok.mean() > 0.95
        np.testing.assert_allclose(joints[ok], uv[ok], atol=1e-3)
        np.testing.assert_array_equal(
            ep.arrays[f"views/{v}/visible"], np.isfinite(joints[:, subset]).all(-1)
        )


@pytest.fixture(scope="module")
def noisy_episodes():
    """Human lift episode 0 recorded with a noisy tracker and with a dropping tracker."""
    out = {}
    for name, cfg in (
        ("noise", TrackerConfig(noise_px=2.0, jitter_px=0.0, drop_prob=0.0)),
        ("drop", TrackerConfig(noise_px=0.0, jitter_px=0.0, drop_prob=0.3)),
    ):
        rec = make_recorder("lift", "human", tracker=cfg)
        try:
            out[name] = rec.record(episode_seed(SEED, "human", 0))
        finally:
            rec.close()
    return out


def test_tracker_noise(noisy_episodes, recorded):
    ep = noisy_episodes["noise"]
    exact = recorded("lift", "human").ep
    assert ep is not None
    for v in VIEWS:
        # the scene and motion do not depend on the tracker
        np.testing.assert_array_equal(
            ep.arrays[f"truth/views/{v}/keypoints"], exact.arrays[f"truth/views/{v}/keypoints"]
        )
        d = ep.arrays[f"views/{v}/hand_joints"] - exact.arrays[f"views/{v}/hand_joints"]
        d = d[np.isfinite(d)]
        assert d.size > 1000
        assert 1.5 < d.std() < 2.5, f"{v}: tracker noise std {d.std():.2f} px, expected ~2"
        assert abs(d.mean()) < 0.3
        kd = ep.arrays[f"views/{v}/keypoints"] - ep.arrays[f"truth/views/{v}/keypoints"]
        assert 1.5 < np.nanstd(kd) < 2.5


def test_tracker_drops(noisy_episodes):
    ep = noisy_episodes["drop"]
    assert ep is not None
    for v in VIEWS:
        joints = ep.arrays[f"views/{v}/hand_joints"]
        lost = np.isnan(joints).all(axis=(1, 2))
        assert 0 < lost.sum() < len(lost), f"{v}: {lost.sum()} of {len(lost)} frames lost"
        # a frame is lost entirely or not at all (the exact joints are all inside the image)
        assert np.isfinite(joints[~lost]).all()
        assert (ep.arrays[f"views/{v}/visible"][lost] == 0).all()
        assert (ep.arrays[f"views/{v}/visible"][~lost] == 1).all()
        assert np.isfinite(ep.arrays[f"truth/views/{v}/keypoints"]).all()
        assert (ep.arrays[f"views/{v}/grasp"][lost] == 0).all()  # no hand, no grasp


@pytest.mark.parametrize("index", [0, 1])
def test_human_grasp_labels_agree_with_contact(recorded, index):
    ep = recorded("lift", "human", index).ep
    contact = ep.arrays["truth/contact"]
    assert contact.any() and not contact.all()
    for v in VIEWS:
        grasp = ep.arrays[f"views/{v}/grasp"]
        assert grasp.dtype == np.uint8 and set(np.unique(grasp)) <= {0, 1}
        assert grasp.any(), f"{v}: no grasp frame"
        agree = float(np.mean(grasp == contact))
        assert agree >= 0.7, f"{v}: grasp label agrees with contact on {agree:.0%} of frames"


def test_a_push_has_no_grasp_label_where_the_mask_heuristic_would_fire(recorded):
    """The drawer is not prehensile: its human grasp labels are 0 (the paper labels grasps in
    prehensile tasks), though the thumb and a fingertip come near the door while pushing."""
    from mtpi.data.config import GraspLabelConfig
    from mtpi.data.grasp_label import grasp_labels, mask_distance

    fired = 0
    for i in (0, 1):
        r = recorded("drawer", "human", i)
        for v in VIEWS:
            assert not r.ep.arrays[f"views/{v}/grasp"].any()
            dist = np.stack([mask_distance(np.isin(s, r.obj)) for s in r.seg[v]])
            hand = r.ep.arrays[f"views/{v}/hand_joints"]
            heuristic = grasp_labels(hand, dist, GraspLabelConfig(prehensile_only=False))
            fired += int(heuristic.sum())
    assert fired > 0  # what the rule removes


def test_robot_grasp_label_is_gripper_command(recorded):
    ep = recorded("lift", "robot").ep
    actions = ep.arrays["robot/actions"]
    grasp = ep.arrays["views/cam_left/grasp"]
    np.testing.assert_array_equal(grasp, ep.arrays["views/cam_right/grasp"])
    assert grasp.any() and not grasp.all()
    # truth/contact follows the closed gripper around the cube
    contact = ep.arrays["truth/contact"]
    assert contact.any() and np.mean(contact <= grasp) > 0.9
    assert actions.shape == (ep.attrs.length, 7)
    closing = actions[:-1, 6] > 0
    assert closing.any() and (~closing).any()


# ----------------------------------------------------------------------------- calibration


def test_camera_params_match_renderer(recorder):
    """The cube centre, projected with camera_params, is the centre of the cube's rendered mask."""
    rec = recorder("lift", "robot")
    env, renderer = rec.env, rec.renderer
    W, H = renderer.width, renderer.height
    for seed in range(4):
        env.reset(seed=seed)
        mujoco.mj_forward(env.mj_model, env.mj_data)
        cube = env.body_pos("cube")
        for v in VIEWS:
            cam = camera_params(env.mj_model, env.mj_data, v, W, H)
            assert (cam.width, cam.height) == (W, H)
            uv, depth = project(cube, np.asarray(cam.K), np.asarray(cam.cam_to_world))
            assert depth > 0
            mask = np.isin(renderer.segmentation(env.mj_data, v), env.object_geoms)
            assert mask.sum() > 50
            assert mask[int(np.floor(uv[1])), int(np.floor(uv[0]))]
            ys, xs = np.nonzero(mask)
            centroid = np.array([xs.mean() + 0.5, ys.mean() + 0.5])  # pixel centres at +0.5
            # measured <= 0.3 px; a half-pixel convention error or a flipped axis fails this
            assert np.linalg.norm(uv - centroid) < 0.45, (seed, v, uv, centroid)


def test_stored_cameras_match_renderer_with_viewpoint_jitter():
    """Per-episode jittered viewpoints: the calibration stored with the episode is what was rendered."""
    rec = make_recorder("lift", "human", camera=CameraConfig(viewpoint_jitter=True))
    first: dict = {}

    def on_frame(env, renderer):
        if not first:
            first["cube"] = env.body_pos("cube")
            first.update(
                {v: np.isin(renderer.segmentation(env.mj_data, v), env.object_geoms) for v in VIEWS}
            )

    try:
        ep = rec.record(123, on_frame=on_frame)
    finally:
        rec.close()
    assert ep is not None
    for v in VIEWS:
        cam = ep.camera(v)
        default = look_at_default(v)
        moved = np.linalg.norm(cam.cam_to_world_array()[:3, 3] - default[:3, 3])
        assert 1e-3 < moved < 0.11  # jittered, within sqrt(3) * eye_jitter_m
        uv, _ = project(first["cube"], cam.K_array(), cam.cam_to_world_array())
        ys, xs = np.nonzero(first[v])
        centroid = np.array([xs.mean() + 0.5, ys.mean() + 0.5])
        assert np.linalg.norm(uv - centroid) < 0.45, (v, uv, centroid)


def look_at_default(view: str) -> np.ndarray:
    from mtpi.geometry import look_at
    from mtpi.sim.tasks.spec import DEFAULT_CAMERAS

    spec = {c.name: c for c in DEFAULT_CAMERAS}[view]
    return look_at(np.asarray(spec.eye), np.asarray(spec.target))


def test_robosuite_start_up_chatter_is_dropped_and_real_warnings_kept():
    """Building an environment prints none of robosuite's start-up noise; another robosuite
    warning still reaches the console."""
    import subprocess
    import sys

    code = (
        "from mtpi.sim.tasks import make_env; make_env('lift', 'robot').close(); "
        "from robosuite.utils.log_utils import ROBOSUITE_DEFAULT_LOGGER as log; "
        "log.warning('a real problem')"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    out = r.stdout + r.stderr
    assert "a real problem" in out
    for noise in ("private macro", "robosuite_models", "mink", "legs", "Loading controller"):
        assert noise not in out, out[:2000]


def test_torch_can_load_triton_after_a_scene_was_rendered():
    """Rendering, then training in the same process (a notebook, a one-worker collection): with
    Mesa's software EGL, triton's LLVM loaded after the first GL context crashed the process;
    the renderer loads it first (``sim.rendering``). In a fresh interpreter: a crash ends it."""
    import subprocess
    import sys

    script = (
        "import mujoco\n"
        "from mtpi.sim.rendering import FastRenderer\n"
        'm = mujoco.MjModel.from_xml_string(\'<mujoco><worldbody><geom size="0.1"/>'
        '<camera name="c" pos="0 0 1"/></worldbody></mujoco>\')\n'
        "r = FastRenderer(m, 32, 32)\n"
        "import diffusers.optimization\n"
        "print('trained after rendering')\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0 and "trained after rendering" in done.stdout, done.stderr[-1500:]


def test_every_tasks_calibrated_views_are_the_schemas_track_views():
    """The rig (``sim.cameras``) names the views the schema declares, in its order: the stores'
    ``views/NAME`` paths, the policies' cameras and the controller's pairs agree."""
    from mtpi.sim.tasks import task_names, task_spec

    for task in task_names():
        assert tuple(c.name for c in task_spec(task).cameras) == schema.TRACK_VIEWS, task


def test_each_task_is_declared_once_in_its_folder():
    """A task is its folder (``mtpi/sim/tasks/<name>/``) and its ``conf/task`` yaml: the
    registry finds every folder, each environment carries its folder's declaration, plan and
    outcome tracker, and Hydra offers exactly those tasks."""
    from mtpi.core.paths import group_options
    from mtpi.sim.outcomes import OutcomeTracker
    from mtpi.sim.tasks import env_class, task_names, task_spec
    from mtpi.sim.tasks.base import MtpiEnv

    assert list(task_names()) == group_options("task")
    for task in task_names():
        env = env_class(task)
        assert issubclass(env, MtpiEnv) and env.spec is task_spec(task), task
        assert issubclass(env.Outcome, OutcomeTracker) and env.Outcome.OUTCOMES[-1] == "success"
        assert env.plan is not MtpiEnv.plan, f"{task} has no scripted plan"
    with pytest.raises(ValueError, match="unknown task 'stack'; choose one of drawer, lift, serve"):
        task_spec("stack")
