"""Hide the embodiment in the camera views (``data.mask_embodiment``): paint over the robot arm
and the human hand with one flat colour, so the images no longer tell robot from human.

The masks come from what a real pipeline has, never from the simulator's labels of the hand:
- robot: forward kinematics and the robot model rendered through the calibrated camera (joint
  encoders + URDF), here the stored joint positions set in a kinematic copy of the scene
  (``RobotMasker``); the evaluator does the same with the live joint positions;
- human: the tracked 2D hand joints (a hand tracker's output, with its noise and lost frames),
  the skeleton's bones thickened, the palm filled and the forearm continued behind the wrist
  along the hand's axis (``hand_mask``). A frame the tracker lost keeps its hand, as it would in
  real video.

    frames = masked_frames(store, episode, view, rgb)   # (T, H, W, 3) uint8, painted
"""

from __future__ import annotations

import cv2
import numpy as np

from mtpi.core.schema import CameraParams

FILL = (128, 128, 128)  # RGB painted over the embodiment
HAND_WIDTH = 0.06  # thickness of the hand's bones, a fraction of the image width (8 px at 128)
ROBOT_DILATE_PX = 1  # the robot's mask grown by this much (the rendered edge, shadows)
# OpenPose / MANO hand joints: wrist 0, thumb 1-4, index 5-8, middle 9-12, ring 13-16, pinky 17-20
HAND_BONES = tuple((0 if j % 4 == 1 else j - 1, j) for j in range(1, 21))
PALM = (0, 1, 5, 9, 13, 17)
WRIST, MIDDLE_MCP = 0, 9
FOREARM = (1.4, 0.7)  # length and thickness in wrist -> middle-knuckle lengths (the hand model's)


def hand_mask(joints: np.ndarray, height: int, width: int) -> np.ndarray:
    """(J=21, 2) tracked pixels (NaN where lost) -> (H, W) bool: bones and palm."""
    mask = np.zeros((height, width), np.uint8)
    ok = np.isfinite(joints).all(-1)
    px = np.round(np.nan_to_num(joints) * 8).astype(np.int32)  # 3 fractional bits for cv2
    thickness = max(1, int(round(HAND_WIDTH * width)))
    palm = [px[j] for j in PALM if ok[j]]
    if len(palm) >= 3:
        cv2.fillPoly(mask, [cv2.convexHull(np.array(palm))], 1, cv2.LINE_8, shift=3)
    for a, b in HAND_BONES:
        if ok[a] and ok[b]:
            cv2.line(mask, tuple(px[a]), tuple(px[b]), 1, thickness, cv2.LINE_8, shift=3)
    if ok[WRIST] and ok[MIDDLE_MCP]:
        axis = joints[WRIST] - joints[MIDDLE_MCP]  # points up the arm
        elbow = np.round((joints[WRIST] + FOREARM[0] * axis) * 8).astype(np.int32)
        arm = max(thickness, int(round(FOREARM[1] * np.linalg.norm(axis))))
        cv2.line(mask, tuple(px[WRIST]), tuple(elbow), 1, arm, cv2.LINE_8, shift=3)
    return mask.astype(bool)


def paint(frames: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """(T, H, W, 3) uint8 frames with ``FILL`` where the (T, H, W) masks are set (a copy)."""
    out = frames.copy()
    out[masks] = FILL
    return out


class RobotMasker:
    """The robot's pixels in a calibrated view at given joint positions: a kinematic copy of the
    task's scene (a robot env that is never stepped) rendered with only the robot's geoms."""

    def __init__(self, task: str, width: int, height: int):
        from mtpi.sim.rendering import FastRenderer
        from mtpi.sim.tasks import make_env

        self.env = make_env(task, "robot")
        self.env.reset(seed=0)
        self.renderer = FastRenderer(self.env.mj_model, width, height, shadows=False)
        robot = self.env.robots[0]
        self._arm = robot._ref_joint_pos_indexes
        self._fingers = robot._ref_gripper_joint_pos_indexes["right"]
        self._kernel = np.ones((2 * ROBOT_DILATE_PX + 1,) * 2, np.uint8)

    def mask(self, joint_pos: np.ndarray, gripper_qpos: np.ndarray, camera) -> np.ndarray:
        """(H, W) bool: where the robot at ``joint_pos`` (7,) rad and ``gripper_qpos`` (2,) m is
        seen from ``camera`` (a ``CameraParams``; the view's calibration)."""
        import mujoco

        from mtpi.sim.cameras import set_camera_pose

        m, d = self.env.mj_model, self.env.mj_data
        d.qpos[self._arm] = joint_pos
        d.qpos[self._fingers] = gripper_qpos
        set_camera_pose(m, camera.name, np.asarray(camera.cam_to_world))
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        seg = self.renderer.segmentation(d, camera.name)
        robot = np.isin(seg, self.env.robot_geoms).astype(np.uint8)
        return cv2.dilate(robot, self._kernel).astype(bool)

    def close(self) -> None:
        self.renderer.close()
        self.env.close()


_MASKERS: dict[tuple, RobotMasker] = {}


def robot_masker(task: str, width: int, height: int) -> RobotMasker:
    """One ``RobotMasker`` per (task, size) and process (building a scene takes ~1 s)."""
    key = (task, width, height)
    if key not in _MASKERS:
        _MASKERS[key] = RobotMasker(task, width, height)
    return _MASKERS[key]


def masked_frames(store, episode: int, view: str, rgb: np.ndarray) -> np.ndarray:
    """A stored view's frames (T, H, W, 3) with the embodiment painted over."""
    attrs = store.read_attrs(episode)
    T, H, W = rgb.shape[:3]
    if attrs.embodiment == "human":
        joints = np.asarray(store.read_array(episode, f"views/{view}/hand_joints"))
        masks = np.stack([hand_mask(joints[t], H, W) for t in range(T)])
    else:
        masker = robot_masker(attrs.task, W, H)
        q = np.asarray(store.read_array(episode, "robot/joint_pos"))
        g = np.asarray(store.read_array(episode, "robot/gripper_qpos"))
        camera = CameraParams(**attrs.cameras[view])
        masks = np.stack([masker.mask(q[t], g[t], camera) for t in range(T)])
    return paint(rgb, masks)
