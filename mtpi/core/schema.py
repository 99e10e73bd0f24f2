"""Episode schema: the one contract between collection, the store, datasets and previews.

A store is a zarr (v2) directory group. Root attrs: ``schema_version``, ``task``, ``embodiment``.
Each episode is a child group ``ep_{index:06d}`` written atomically (see ``mtpi.data.store``), with attrs
``EpisodeAttrs`` and the arrays of ``ARRAYS`` (T = number of frames, K = 5 keypoints,
J = 21 hand joints): images, keypoints (pixels, NaN where the tracker lost the hand), grasp
labels and visibility per view; the simulator's ground truth; the robot's state and actions.
The store checks every array it writes and reads against that table.

Cameras that have keypoints are the calibrated third-person views (``TRACK_VIEWS``); a robot
episode may also hold ``views/cam_wrist/rgb`` (``WRIST_VIEW``, no keypoints) for the image
baselines. The shapes every dataset, policy and config reads are declared here once: the views,
K keypoints, and the robot's action and proprioception vectors.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

SCHEMA_VERSION = 1
EPISODE_PREFIX = "ep_"
KEYPOINT_NAMES = ("anchor", "a1", "a2", "b1", "b2")
NUM_KEYPOINTS = len(KEYPOINT_NAMES)  # K: the conditioning keypoints and the tracked points
TRACK_VIEWS = ("cam_left", "cam_right")  # the calibrated views: keypoints, tracks, triangulation
WRIST_VIEW = "cam_wrist"  # the robot's wrist camera: images only (robot episodes, baselines)
IMAGE_VIEWS = (*TRACK_VIEWS, WRIST_VIEW)  # what the image baselines (DP, ACT) see by default
# a robot action per frame (mtpi.data.actions): position delta (3, m) and rotation delta (3,
# axis-angle rad) of the end effector in the world frame, gripper command (1, -1 open / +1 close)
ACTION_DIM = 7
# proprioception: end-effector position (3, m), the first two columns of its rotation (6), the
# two finger joint positions (2, m)
PROPRIO_DIM = 11
# OpenPose / MANO 21-joint order.
HAND_JOINT_NAMES = (
    "wrist",
    "thumb_cmc", "thumb_mcp", "thumb_ip", "thumb_tip",
    "index_mcp", "index_pip", "index_dip", "index_tip",
    "middle_mcp", "middle_pip", "middle_dip", "middle_tip",
    "ring_mcp", "ring_pip", "ring_dip", "ring_tip",
    "pinky_mcp", "pinky_pip", "pinky_dip", "pinky_tip",
)  # fmt: skip
NUM_HAND_JOINTS = len(HAND_JOINT_NAMES)
# Default 5-point subset of the 21 joints: wrist, thumb base+tip, index base+tip. In a store's
# ``hand_subset``, NUM_HAND_JOINTS stands for the palm anchor (``embodiment.hand_anchor=palm``).
DEFAULT_HAND_SUBSET = (0, 2, 4, 5, 8)
DIRECTIONS = ("left", "right", "both")  # drawer: the push direction, or either drawn per episode
# task.direction=alternate (TaskConfig.options(index)): episode i pushes ALTERNATE[i % 2], so an
# even number of episodes holds exactly as many of each direction, the same ones for every method
ALTERNATE = ("left", "right")
EMBODIMENTS = ("robot", "human")
EMBODIMENT_ID = {"robot": 0, "human": 1}  # the ``embodiment`` entry of a training batch


def episode_name(index: int) -> str:
    return f"{EPISODE_PREFIX}{index:06d}"


@dataclass
class CameraParams:
    """A calibrated pinhole camera. ``K`` (3, 3) pixels; ``cam_to_world`` (4, 4), OpenCV axes."""

    name: str
    K: list[list[float]]
    cam_to_world: list[list[float]]
    width: int
    height: int

    def K_array(self) -> np.ndarray:
        return np.asarray(self.K, dtype=np.float64)

    def cam_to_world_array(self) -> np.ndarray:
        return np.asarray(self.cam_to_world, dtype=np.float64)


@dataclass
class EpisodeAttrs:
    task: str
    embodiment: str
    seed: int
    success: bool
    length: int
    fps: float
    cameras: dict[str, dict] = field(default_factory=dict)  # name -> asdict(CameraParams)
    views: list[str] = field(default_factory=list)  # views that carry keypoints
    attempts: int = 1  # 1 + number of failed tries before this success
    keypoint_names: list[str] = field(default_factory=lambda: list(KEYPOINT_NAMES))
    hand_subset: list[int] = field(default_factory=lambda: list(DEFAULT_HAND_SUBSET))
    task_info: dict = field(default_factory=dict)  # e.g. {"direction": "left"}
    # the demonstrator's execution (asdict of mtpi.sim.config.DemoStyleConfig: {"name":
    # "natural", "speed": 0.4, ...}); empty in stores recorded before it was kept
    style: dict = field(default_factory=dict)
    revision: int = 1  # the task's TaskSpec.revision when recorded (1 before it was kept)
    schema_version: int = SCHEMA_VERSION

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class Episode:
    """One demonstration: ``arrays`` maps schema paths (``views/cam_left/rgb``) to arrays."""

    attrs: EpisodeAttrs
    arrays: dict[str, np.ndarray]

    def camera(self, name: str) -> CameraParams:
        return CameraParams(**self.attrs.cameras[name])


# Every array an episode may hold: (path pattern, dtype, shape after T, embodiment or None,
# what it is). Shape entries: an int is a fixed size, "K" the keypoints, "J" the hand joints,
# None any size; dtype None: any (for the robot/* arrays not listed).
ARRAYS: tuple[tuple[str, str | None, tuple | None, str | None, str], ...] = (
    (r"views/[^/]+/rgb", "uint8", (None, None, 3), None, "top-down images (origin top-left)"),
    (r"views/[^/]+/keypoints", "float32", ("K", 2), None,
     "(u, v) pixels; NaN where the tracker lost the hand"),
    (r"views/[^/]+/grasp", "uint8", (), None,
     "grasp label (robot: gripper command; human: from the hand mask)"),
    (r"views/[^/]+/hand_joints", "float32", ("J", 2), "human",
     "all 21 tracked joints (OpenPose order)"),
    (r"views/[^/]+/visible", "uint8", ("K",), None,
     "1 where the keypoint is tracked and inside the image (occlusion is not tested)"),
    (r"truth/keypoints_3d", "float32", ("K", 3), None, "world-frame metres, simulator truth"),
    (r"truth/hand_joints_3d", "float32", ("J", 3), "human", "world-frame metres"),
    (r"truth/contact", "uint8", (), None, "simulator contact between manipulator and object"),
    (r"truth/views/[^/]+/keypoints", "float32", ("K", 2), None,
     "exact projections before tracker noise"),
    (r"robot/eef_pos", "float32", (3,), "robot", "world frame metres"),
    (r"robot/eef_quat", "float32", (4,), "robot", "xyzw (robosuite convention)"),
    (r"robot/joint_pos", "float32", (7,), "robot", "joint angles, radians"),
    (r"robot/gripper_qpos", "float32", (2,), "robot", "finger joint positions, metres"),
    (r"robot/actions", "float32", (7,), "robot",
     "OSC_POSE delta [dx,dy,dz,ax,ay,az,grip] taken after frame t (last row zeros)"),
    (r"robot/.+", None, None, "robot", "other robot arrays: robot episodes only"),
)  # fmt: skip
REQUIRED_PER_VIEW = ("rgb", "keypoints", "grasp")  # what every view with keypoints holds
