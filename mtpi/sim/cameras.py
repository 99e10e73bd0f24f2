"""The camera rig: two calibrated third-person views (``cam_left``, ``cam_right``) and the wrist camera.

Cameras are MuJoCo ``<camera>`` elements added to the task's worldbody. Their calibration is read
back from the compiled model, so the stored ``CameraParams`` are exactly what was rendered.
MuJoCo cameras look along -z with y up; OpenCV cameras look along +z with y down.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from mtpi.core.schema import CameraParams
from mtpi.geometry.camera import intrinsics_from_fovy, look_at
from mtpi.geometry.rotations import matrix_to_quat_wxyz, rotation_angle

# OpenCV camera axes expressed in MuJoCo camera axes (flip y and z).
_CV_FROM_MJ = np.diag([1.0, -1.0, -1.0])
WRIST_CAMERA = "robot0_eye_in_hand"


@dataclass(frozen=True)
class CameraSpec:
    """A look-at camera: ``eye`` and ``target`` in world metres, vertical field of view in degrees."""

    name: str
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fovy: float = 45.0


DEFAULT_CAMERAS = (
    CameraSpec("cam_left", eye=(0.55, 0.42, 1.30), target=(-0.04, 0.0, 0.95), fovy=38.0),
    CameraSpec("cam_right", eye=(0.55, -0.42, 1.30), target=(-0.04, 0.0, 0.95), fovy=38.0),
)
TASK_CAMERAS = {  # a task's own views where the default ones lose its keypoints
    # wider and higher: both embodiments start their push up to ~0.33 m to the side of the door
    # (the gripper's trailing finger 4 cm farther), where the default views lost a keypoint in a
    # third of the hand's frames (test_sim checks >= 98%)
    "drawer": (
        CameraSpec("cam_left", eye=(0.55, 0.42, 1.40), target=(-0.04, 0.0, 0.90), fovy=48.0),
        CameraSpec("cam_right", eye=(0.55, -0.42, 1.40), target=(-0.04, 0.0, 0.90), fovy=48.0),
    ),
}


def task_cameras(task: str) -> tuple[CameraSpec, ...]:
    """The two calibrated views of ``task``'s scenes, as recorded and as evaluated."""
    return TASK_CAMERAS.get(task, DEFAULT_CAMERAS)


def views_differ(stored: dict[str, dict], task: str) -> str | None:
    """How views a model was trained with (``EpisodeAttrs.cameras``: name -> K, cam_to_world,
    width, height) differ from ``task``'s calibrated views now, or None when they agree (1 mm,
    0.01 rad, 0.5 px)."""
    for spec in task_cameras(task):
        if spec.name not in stored:
            return f"{spec.name} was not a training view"
        cam = stored[spec.name]
        T = np.asarray(cam["cam_to_world"])
        want = look_at(np.array(spec.eye), np.array(spec.target))
        moved = float(np.linalg.norm(T[:3, 3] - want[:3, 3]))
        turned = float(rotation_angle(T[:3, :3].T @ want[:3, :3]))
        focal = intrinsics_from_fovy(spec.fovy, cam["width"], cam["height"])[1, 1]
        zoomed = abs(float(np.asarray(cam["K"])[1][1]) - focal)
        if moved > 1e-3 or turned > 1e-2 or zoomed > 0.5:
            return (
                f"{spec.name} is {moved:.3f} m away, turned {turned:.3f} rad, focal length "
                f"{zoomed:.1f} px apart"
            )
    return None


def mujoco_camera_pose(cam_to_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV camera-to-world (4, 4) -> MuJoCo camera (pos (3,), quat wxyz (4,))."""
    R_mj = cam_to_world[:3, :3] @ _CV_FROM_MJ
    return cam_to_world[:3, 3].copy(), matrix_to_quat_wxyz(R_mj)


def camera_xml(spec: CameraSpec) -> str:
    pos, quat = mujoco_camera_pose(look_at(np.array(spec.eye), np.array(spec.target)))
    p = " ".join(f"{v:.6f}" for v in pos)
    q = " ".join(f"{v:.6f}" for v in quat)
    return f'<camera name="{spec.name}" mode="fixed" pos="{p}" quat="{q}" fovy="{spec.fovy}"/>'


def set_camera_pose(model: mujoco.MjModel, name: str, cam_to_world: np.ndarray) -> None:
    """Move a fixed world camera (used for per-episode viewpoint randomisation)."""
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
    pos, quat = mujoco_camera_pose(cam_to_world)
    model.cam_pos[cam_id] = pos
    model.cam_quat[cam_id] = quat


def camera_params(
    model: mujoco.MjModel, data: mujoco.MjData, name: str, width: int, height: int
) -> CameraParams:
    """Calibration of camera ``name`` as rendered now (call after ``mj_forward``)."""
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
    if cam_id < 0:
        raise KeyError(f"no camera named {name!r} in the model")
    T = np.eye(4)
    T[:3, :3] = data.cam_xmat[cam_id].reshape(3, 3) @ _CV_FROM_MJ
    T[:3, 3] = data.cam_xpos[cam_id]
    K = intrinsics_from_fovy(float(model.cam_fovy[cam_id]), width, height)
    return CameraParams(
        name=name, K=K.tolist(), cam_to_world=T.tolist(), width=width, height=height
    )


def jitter_look_at(spec: CameraSpec, rng: np.random.Generator, eye_m: float, target_m: float):
    """A randomised viewpoint near ``spec``: eye and target moved uniformly within the given radii."""
    eye = np.array(spec.eye) + rng.uniform(-eye_m, eye_m, 3)
    target = np.array(spec.target) + rng.uniform(-target_m, target_m, 3)
    return look_at(eye, target)
