"""``MtpiEnv``, the base of every task's environment: a robosuite ``ManipulationEnv`` with a
Panda under OSC_POSE delta control and the task's two calibrated cameras.

A task's ``env.py`` subclasses it with its scene (``_objects_xml``, ``_place``,
``_check_success``), its scripted strategy (``plan``: ``Waypoint``s both embodiments follow) and
its ``Outcome`` tracker. With ``embodiment="human"`` the Panda is hidden and
non-colliding and a floating human hand (``mtpi.sim.hand``) is added instead; the hand is driven by
``set_hand_target`` and interpolated over the physics substeps of each control step.

World frame: robosuite's (table top at z = 0.8 m, robot base at -x). "left" means +y, the robot's
left. Each reset draws the scene from ``reset(seed=...)``, so an episode depends only on its seed.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np
from robosuite.controllers import load_composite_controller_config
from robosuite.environments.manipulation.manipulation_env import ManipulationEnv
from robosuite.models.arenas import TableArena
from robosuite.models.tasks import ManipulationTask

from mtpi.core.schema import DEFAULT_HAND_SUBSET
from mtpi.geometry.rotations import slerp_wxyz
from mtpi.sim import hand as hand_model
from mtpi.sim.cameras import camera_xml
from mtpi.sim.outcomes import CONTROL_HZ, OutcomeTracker
from mtpi.sim.tasks.spec import TaskSpec

TABLE_TOP = 0.8
# where the gripper's grip site rests after every reset (robosuite's Panda init_qpos, no
# initialization noise), world m: the robot's start, and the hand's under a style's
# ``start_at_robot_rest`` (tests/test_demo_style.py measures it)
ROBOT_REST_GRIP = np.array([-0.10277, 0.0, 1.01104])
# the wrist pose (m, quaternion wxyz) where the hand enters the scene, palm down (hand_home)
HAND_ENTRY = (np.array([-0.22, 0.0, TABLE_TOP + 0.30]), np.array([1.0, 0.0, 0.0, 0.0]))
# robot keypoints: (body, local offset) for [anchor, a1, a2, b1, b2]; a = the finger on +y at reset
_PANDA_KEYPOINTS = (
    ("gripper0_right_right_gripper", (0.0, 0.0, 0.0524)),
    ("gripper0_right_rightfinger", (0.0, -0.0085, 0.012)),
    ("gripper0_right_rightfinger", (0.0, -0.0085, 0.056)),
    ("gripper0_right_leftfinger", (0.0, 0.0085, 0.012)),
    ("gripper0_right_leftfinger", (0.0, 0.0085, 0.056)),
)
_ROBOT_PREFIXES = ("robot0_", "gripper0_", "mount0_", "fixed_mount0_")


@dataclass
class Waypoint:
    """One step of a task's plan for the *tool point* (robot: the grip site; human: the point
    between thumb and fingers, ``hand.GRASP_POINT``)."""

    pos: np.ndarray  # (3,) tool point, world metres (an offset from the previous one if relative)
    yaw: float  # rad about world z, relative to the embodiment's rest orientation
    grip: float  # 0 open, 1 closed
    settle: float = 0.0  # seconds to hold at the waypoint (e.g. while the gripper closes)
    precise: bool = False  # human: no via-point noise on this waypoint
    relative: bool = False
    push: float = 0.0  # drawer: +1/-1 pushes along +y/-y until the door is closed (pos unused)


@dataclass
class HandTarget:
    pos: np.ndarray  # (3,) wrist position, world metres
    quat: np.ndarray  # (4,) wxyz
    curl: float  # [0, 1]


def box(name, pos, size, rgba, contype=1, conaffinity=1, extra=""):
    """A box as robosuite models it: a collision geom (group 0, gives the mass) and a visual twin
    (group 1, rendered). Geoms with ``contype=conaffinity=0`` are visual only."""
    p, s, c = (" ".join(f"{v:g}" for v in x) for x in (pos, size, rgba))
    visual = (
        f'<geom name="{name}_vis" type="box" pos="{p}" size="{s}" rgba="{c}" '
        'contype="0" conaffinity="0" group="1" mass="0"/>'
    )
    if contype == 0 and conaffinity == 0:
        return visual
    collision = (
        f'<geom name="{name}" type="box" pos="{p}" size="{s}" rgba="{c}" '
        f'contype="{contype}" conaffinity="{conaffinity}" group="0" {extra}/>'
    )
    return collision + visual


def graspable_box(name: str, half: float, rgba) -> str:
    """A free cube ``<name>`` (joint ``<name>_joint``) of half-size ``half`` metres."""
    geom = box(
        f"{name}_geom",
        (0, 0, 0),
        (half,) * 3,
        rgba,
        extra='density="400" friction="1.5 0.01 0.001"',
    )
    return f'<body name="{name}" pos="0 0 {TABLE_TOP + half}"><freejoint name="{name}_joint"/>{geom}</body>'


class MtpiEnv(ManipulationEnv):
    """Base class. A task's subclass sets ``spec`` (its declaration) and ``Outcome`` (its
    tracker) and defines ``_objects_xml``, ``_place``, ``_check_success`` and ``plan``.

    Args:
        embodiment: "robot" or "human".
        cameras: the calibrated third-person views.
        task_options: per-task knobs (e.g. ``{"direction": "both"}`` for the drawer).
        **kwargs: passed to robosuite (e.g. ``use_camera_obs=True`` for the plain benchmark).
    """

    spec: TaskSpec  # the task's declaration (its folder's SPEC)
    Outcome: type[OutcomeTracker]  # why an episode ended where it did (mtpi.sim.outcomes)
    task_object = ""  # the body whose mask drives the grasp heuristic

    def __init__(self, embodiment="robot", cameras=None, task_options=None, **kwargs):
        if embodiment not in ("robot", "human"):
            raise ValueError(f"embodiment must be 'robot' or 'human', got {embodiment!r}")
        self.embodiment = embodiment
        self.camera_specs = tuple(cameras or self.spec.cameras)
        self.task_options = dict(task_options or {})
        self.table_full_size = (0.8, 1.0, 0.05)
        self.table_offset = np.array((0.0, 0.0, TABLE_TOP))
        self.hand: hand_model.HandController | None = None
        self._hand_from = self._hand_to = None
        self._episode_rng = np.random.default_rng(0)
        self.episode_info: dict = {}
        defaults = dict(
            robots="Panda",
            controller_configs=load_composite_controller_config(controller="BASIC"),
            initialization_noise=None,
            use_camera_obs=False,
            has_renderer=False,
            has_offscreen_renderer=False,
            hard_reset=False,
            ignore_done=True,
            horizon=100000,
            control_freq=CONTROL_HZ,
            camera_names=[c.name for c in self.camera_specs],
            renderer="mujoco",
        )
        defaults.update(kwargs)
        super().__init__(**defaults)

    @property
    def task_name(self) -> str:
        return self.spec.name

    @property
    def graspable(self) -> tuple[str, ...]:
        """The bodies the hand may weld to: the one the task grasps, if any."""
        return (self.spec.grasps,) if self.spec.grasps else ()

    # ---- model ---------------------------------------------------------------------------
    def _load_model(self):
        super()._load_model()
        robot_model = self.robots[0].robot_model
        robot_model.set_base_xpos(robot_model.base_xpos_offset["table"](self.table_full_size[0]))
        arena = TableArena(
            table_full_size=self.table_full_size,
            table_friction=(1.0, 5e-3, 1e-4),
            table_offset=self.table_offset,
        )
        arena.set_origin([0, 0, 0])
        self.model = ManipulationTask(
            mujoco_arena=arena, mujoco_robots=[robot_model], mujoco_objects=None
        )
        for element in self._objects_xml():
            self.model.worldbody.append(ET.fromstring(element))
        for spec in self.camera_specs:
            self.model.worldbody.append(ET.fromstring(camera_xml(spec)))
        if self.embodiment == "human":
            self.model.worldbody.append(ET.fromstring(hand_model.hand_xml()))
            for body in self.graspable:
                self.model.equality.append(ET.fromstring(hand_model.weld_xml(body)))

    def _objects_xml(self) -> list[str]:
        raise NotImplementedError

    def _setup_references(self):
        super()._setup_references()
        m = self.sim.model._model
        self.mj_model, self.mj_data = m, self.sim.data._data
        self.robot_geoms = np.array(
            [
                g
                for g in range(m.ngeom)
                if self._body_name(m.geom_bodyid[g]).startswith(_ROBOT_PREFIXES)
            ]
        )
        self.gripper_geoms = np.array(
            [g for g in range(m.ngeom) if self._body_name(m.geom_bodyid[g]).startswith("gripper0_")]
        )
        self.object_geoms = self._geoms_of(self.task_object)
        names = (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in self.object_geoms)
        self._object_geom_names = [n for n in names if n]
        if self.embodiment == "human":
            # hide the Panda: invisible, unrendered group, no collisions
            m.geom_rgba[self.robot_geoms, 3] = 0.0
            m.geom_group[self.robot_geoms] = 5
            m.geom_contype[self.robot_geoms] = 0
            m.geom_conaffinity[self.robot_geoms] = 0
            self.hand = hand_model.HandController(m, {b: f"hand_weld_{b}" for b in self.graspable})
        self._kp_bodies = np.array([self._body_id(b) for b, _ in _PANDA_KEYPOINTS])
        self._kp_offsets = np.array([o for _, o in _PANDA_KEYPOINTS])

    def _body_name(self, body_id: int) -> str:
        return mujoco.mj_id2name(self.mj_model, mujoco.mjtObj.mjOBJ_BODY, body_id) or ""

    def _body_id(self, name: str) -> int:
        i = mujoco.mj_name2id(self.mj_model, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise KeyError(f"no body {name!r}")
        return i

    def _geoms_of(self, body_prefix: str) -> np.ndarray:
        m = self.mj_model
        if not body_prefix:
            return np.zeros(0, dtype=int)
        return np.array(
            [g for g in range(m.ngeom) if self._body_name(m.geom_bodyid[g]).startswith(body_prefix)]
        )

    # ---- reset ---------------------------------------------------------------------------
    def reset(self, seed: int | None = None):
        """Reset; with ``seed`` the scene (and nothing else) is drawn from that seed alone."""
        if seed is not None:
            self._episode_rng = np.random.default_rng(seed)
        return super().reset()

    def _reset_internal(self):
        super()._reset_internal()
        self.episode_info = {}
        self._place(self._episode_rng)
        if self.hand is not None:
            self.hand.release(self.mj_data)
            self.hand.set_curl(hand_model.REST_CURL)
            pos, quat = self.hand_home()
            self.hand.set_pose(self.mj_data, pos, quat)
            self._hand_from = self._hand_to = HandTarget(pos, quat, hand_model.REST_CURL)
        mujoco.mj_forward(self.mj_model, self.mj_data)

    def _place(self, rng: np.random.Generator) -> None:
        raise NotImplementedError

    def _set_free_pose(self, joint: str, pos, yaw: float = 0.0) -> None:
        q = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        self.sim.data.set_joint_qpos(joint, np.concatenate([pos, q]))

    def hand_home(self) -> tuple[np.ndarray, np.ndarray]:
        """Wrist pose (m, quaternion wxyz) where the hand enters the scene (``HAND_ENTRY``): its
        tool point 3 cm behind and 6 cm above the gripper's rest (``ROBOT_REST_GRIP``)."""
        pos, quat = HAND_ENTRY
        return pos.copy(), quat.copy()

    def place_hand(self, wrist: np.ndarray, quat_wxyz: np.ndarray) -> None:
        """Human only: move the hand to this wrist pose now, before the first frame (a
        demonstrator's start; ``hand_home`` is the default)."""
        self.hand.set_pose(self.mj_data, wrist, quat_wxyz)
        self._hand_from = self._hand_to = HandTarget(wrist, quat_wxyz, self.hand.curl)
        mujoco.mj_forward(self.mj_model, self.mj_data)

    # ---- stepping ------------------------------------------------------------------------
    def set_hand_target(self, target: HandTarget) -> None:
        """Human only: wrist pose and curl to reach by the end of the next ``step``."""
        self._hand_from, self._hand_to = self._hand_to, target
        self.hand.set_curl(target.curl)

    def _pre_action(self, action, policy_step=False):
        if self.embodiment == "human":
            n = int(round(self.control_timestep / self.model_timestep))
            if policy_step:
                self._substep = 0
            self._substep += 1
            a = min(self._substep / n, 1.0)
            f, t = self._hand_from, self._hand_to
            pos = (1 - a) * f.pos + a * t.pos
            quat = slerp_wxyz(f.quat, t.quat, a)
            self.hand.set_pose(self.mj_data, pos, quat)
            action = np.zeros(self.action_dim)
        super()._pre_action(action, policy_step)

    def plan(self, style) -> list[Waypoint]:
        """The task strategy for the current scene, the same for both embodiments but for what
        the hand's geometry forces (``style``: the demonstrator's ``DemoStyleConfig``)."""
        raise NotImplementedError

    def contact_shift(self) -> np.ndarray:
        """(3,) world metres from the hand's tool point to where the robot's would be for the
        same contact with the scene (after reset); zeros where both tool points meet the object
        at one place (the grasp tasks)."""
        return np.zeros(3)

    def nearly_done(self) -> bool:
        """When a demonstrator with feedback stops the current push (drawer only)."""
        return self._check_success()

    def reward(self, action=None):
        return float(self._check_success())

    # ---- state -----------------------------------------------------------------------------
    def keypoints_3d(self) -> np.ndarray:
        """(5, 3) world metres, order [anchor, a1, a2, b1, b2] (docs/data.md, "Embodiments and keypoints")."""
        if self.embodiment == "human":
            return self.hand.joints_3d(self.mj_data)[list(DEFAULT_HAND_SUBSET)]
        d = self.mj_data
        R = d.xmat[self._kp_bodies].reshape(-1, 3, 3)
        return d.xpos[self._kp_bodies] + np.einsum("kij,kj->ki", R, self._kp_offsets)

    def hand_joints_3d(self) -> np.ndarray:
        """(21, 3) world metres (human only)."""
        return self.hand.joints_3d(self.mj_data)

    def manipulator_geoms(self) -> np.ndarray:
        """Geom ids of what should carry the keypoints: the gripper, or the hand."""
        return self.hand.ids.geoms if self.hand is not None else self.gripper_geoms

    def in_contact(self) -> bool:
        """Simulator ground truth of the grasp: the hand's weld, or both finger pads touching."""
        if self.hand is not None:
            return self.hand.attached(self.mj_data)
        if not self._object_geom_names:
            return False
        return bool(self._check_grasp(self.robots[0].gripper, self._object_geom_names))

    def touching_task_object(self) -> bool:
        """Simulator ground truth: any contact between the manipulator (any robot geom, or the
        hand) and the task object."""
        mine = self.hand.ids.geoms if self.hand is not None else self.robot_geoms
        pairs = self.mj_data.contact.geom[: self.mj_data.ncon]
        a, b = np.isin(pairs, mine).T, np.isin(pairs, self.object_geoms).T
        return bool(np.any((a[0] & b[1]) | (a[1] & b[0])))

    def eef_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Robot grip site position (3,) and orientation matrix (3, 3), world frame."""
        sid = self.robots[0].eef_site_id["right"]
        return self.mj_data.site_xpos[sid].copy(), self.mj_data.site_xmat[sid].reshape(3, 3).copy()

    def joint_pos(self) -> np.ndarray:
        """(7,) arm joint positions of the robot, radians."""
        return self.sim.data.qpos[self.robots[0]._ref_joint_pos_indexes].copy()

    def gripper_qpos(self) -> np.ndarray:
        """(2,) finger joint positions of the robot's gripper, metres."""
        return self.sim.data.qpos[self.robots[0]._ref_gripper_joint_pos_indexes["right"]].copy()

    def body_pos(self, name: str) -> np.ndarray:
        return self.mj_data.xpos[self._body_id(name)].copy()
