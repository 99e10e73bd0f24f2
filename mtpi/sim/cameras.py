"""The camera rig: two calibrated third-person views (``cam_left``, ``cam_right``) and the wrist camera.

A task declares its views (``TaskSpec.cameras``, ``DEFAULT_CAMERAS`` unless its own). Cameras
are MuJoCo ``<camera>`` elements added to the task's worldbody. Their calibration is read
back from the compiled model, so the stored ``CameraParams`` are exactly what was rendered.
MuJoCo cameras look along -z with y up; OpenCV cameras look along +z with y down.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mtpi.core.schema import CameraParams
from mtpi.geometry.camera import intrinsics_from_fovy, look_at
from mtpi.geometry.rotations import matrix_to_quat_wxyz, rotation_angle
from mtpi.sim.tasks import task_spec
from mtpi.sim.tasks.spec import CameraSpec

# OpenCV camera axes expressed in MuJoCo camera axes (flip y and z).
_CV_FROM_MJ = np.diag([1.0, -1.0, -1.0])
WRIST_CAMERA = "robot0_eye_in_hand"


def views_differ(stored: dict[str, dict], task: str) -> str | None:
    """How views a model was trained with (``EpisodeAttrs.cameras``: name -> K, cam_to_world,
    width, height) differ from ``task``'s calibrated views now, or None when they agree (1 mm,
    0.01 rad, 0.5 px)."""
    for spec in task_spec(task).cameras:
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
