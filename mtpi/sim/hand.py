"""A floating, human-like right hand for the human embodiment.

The hand is a mocap body (moved kinematically each physics substep) with jointless finger
segments; curling a finger rewrites its segments' ``body_quat`` in the model. It carries a site at
each of the 21 hand joints (OpenPose / MANO order, see ``mtpi.core.schema.HAND_JOINT_NAMES``).

Hand frame (origin at the wrist): +x towards the fingers, +y towards the thumb, +z out of the back
of the hand. With the identity orientation the palm faces down and the fingers point along +x.
Hand geoms collide only with geoms whose ``contype`` has bit 2 (the drawer panel), so the hand
can push, while grasps use a weld assist (see ``HandController``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from mtpi.geometry.rotations import euler_to_quat_wxyz, quat_wxyz_about_y, rotate_wxyz

SKIN = (0.87, 0.67, 0.52, 1.0)
HAND_CONTACT_BIT = 2
ROOT = "hand_root"

# name, MCP position in the hand frame, segment lengths, radii, curl angles (deg) per joint when closed
_FINGERS = {
    "index": ((0.092, 0.026, 0.0), (0.044, 0.026, 0.021), (0.0095, 0.0088, 0.008), (75, 85, 45)),
    "middle": ((0.095, 0.008, 0.0), (0.048, 0.029, 0.022), (0.0098, 0.009, 0.0082), (80, 90, 50)),
    "ring": ((0.090, -0.010, 0.0), (0.044, 0.027, 0.021), (0.0093, 0.0086, 0.0078), (85, 90, 50)),
    "pinky": ((0.082, -0.027, 0.0), (0.035, 0.021, 0.019), (0.0085, 0.008, 0.0072), (90, 90, 50)),
}
_THUMB_BASE = (0.022, 0.028, -0.008)
_THUMB_LEN = (0.042, 0.033, 0.028)
_THUMB_RAD = (0.012, 0.0105, 0.0095)
_THUMB_REST_EULER = (-35.0, 15.0, 48.0)  # xyz degrees: roll into the palm, pitch down, yaw forward
_THUMB_CURL = (20, 35, 40)
REST_CURL = 0.12
# Where a grasped object's centre sits in the hand frame when the hand is closed.
GRASP_POINT = np.array([0.085, 0.012, -0.033])  # fingertips stay above the table
# ``embodiment.hand_anchor=palm``: an anchor keypoint where the robot's sits relative to its tool
# point, 4.4 cm above it (the finger base; docs/demonstrators.md measures both): in the palm,
# above the grasp, instead of the wrist 8.6 cm behind it
PALM_ANCHOR = GRASP_POINT + np.array([0.0, 0.0, 0.044])


def _q(euler_xyz_deg) -> str:
    """MJCF ``quat`` (wxyz) of extrinsic xyz Euler angles [deg]."""
    return " ".join(f"{v:.6f}" for v in euler_to_quat_wxyz("xyz", euler_xyz_deg, degrees=True))


def _geom(L, r, name) -> str:
    return (
        f'<geom name="{name}" type="capsule" fromto="0 0 0 {L} 0 0" size="{r}" rgba="{" ".join(map(str, SKIN))}" '
        f'contype="0" conaffinity="{HAND_CONTACT_BIT}" group="1" friction="1 0.005 0.0001" mass="0.01"/>'
    )


def _chain(prefix: str, joints: tuple[str, ...], lengths, radii) -> str:
    """Nested segment bodies; a site at each joint origin and one at the tip."""
    xml, close = "", ""
    for i, (L, r) in enumerate(zip(lengths, radii, strict=True)):
        pos = "0 0 0" if i == 0 else f"{lengths[i - 1]} 0 0"
        xml += f'<body name="hand_{prefix}{i}" pos="{pos}">'
        xml += f'<site name="hand_{joints[i]}" pos="0 0 0" size="0.004" rgba="1 0 0 0" group="4"/>'
        xml += _geom(L, r, f"hand_{prefix}{i}_geom")
        close += "</body>"
    xml += f'<site name="hand_{joints[-1]}" pos="{lengths[-1]} 0 0" size="0.004" rgba="1 0 0 0" group="4"/>'
    return xml + close


def hand_xml(pos=(0.0, 0.0, 1.2)) -> str:
    """The hand's MJCF ``<body>`` element, to be appended to the worldbody."""
    skin = " ".join(map(str, SKIN))
    parts = [
        f'<body name="{ROOT}" mocap="true" pos="{pos[0]} {pos[1]} {pos[2]}">',
        '<site name="hand_wrist" pos="0 0 0" size="0.004" rgba="1 0 0 0" group="4"/>',
        # palm and a short forearm stub
        f'<geom name="hand_palm" type="box" pos="0.047 0 0" size="0.047 0.038 0.013" rgba="{skin}" '
        f'contype="0" conaffinity="{HAND_CONTACT_BIT}" group="1" mass="0.2"/>',
        f'<geom name="hand_heel" type="capsule" fromto="0.005 0.025 0 0.005 -0.025 0" size="0.016" rgba="{skin}" '
        'contype="0" conaffinity="0" group="1" mass="0.05"/>',
        f'<geom name="hand_forearm" type="capsule" fromto="-0.01 0 0.002 -0.13 0 0.02" size="0.026" rgba="{skin}" '
        'contype="0" conaffinity="0" group="1" mass="0.1"/>',
        f'<body name="hand_thumb_base" pos="{" ".join(map(str, _THUMB_BASE))}" quat="{_q(_THUMB_REST_EULER)}">',
        _chain(
            "thumb", ("thumb_cmc", "thumb_mcp", "thumb_ip", "thumb_tip"), _THUMB_LEN, _THUMB_RAD
        ),
        "</body>",
    ]
    for name, (mcp, lengths, radii, _) in _FINGERS.items():
        joints = tuple(f"{name}_{j}" for j in ("mcp", "pip", "dip", "tip"))
        parts.append(f'<body name="hand_{name}_base" pos="{" ".join(map(str, mcp))}">')
        parts.append(_chain(name, joints, lengths, radii))
        parts.append("</body>")
    parts.append("</body>")
    return "".join(parts)


@dataclass
class HandIds:
    root_mocap: int
    segment_bodies: dict[str, list[int]]
    joint_sites: list[int]
    geoms: np.ndarray


class HandController:
    """Poses the hand (wrist pose + curl in [0, 1]) and runs the weld grasp assist."""

    def __init__(self, model: mujoco.MjModel, weld_names: dict[str, str] | None = None):
        from mtpi.core.schema import HAND_JOINT_NAMES

        self.model = model
        root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROOT)
        segs = {}
        for name in ("thumb", *_FINGERS):
            segs[name] = [
                mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"hand_{name}{i}")
                for i in range(3)
            ]
        sites = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"hand_{j}")
            for j in HAND_JOINT_NAMES
        ]
        geoms = np.array(
            [g for g in range(model.ngeom) if _is_hand_body(model, model.geom_bodyid[g])], dtype=int
        )
        self.ids = HandIds(int(model.body_mocapid[root]), segs, sites, geoms)
        self.root_body = root
        # weld equality per graspable object: object body name -> equality id
        self.welds = {
            obj: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, eq)
            for obj, eq in (weld_names or {}).items()
        }
        self.curl = REST_CURL
        self.set_curl(REST_CURL)

    def set_curl(self, c: float) -> None:
        """Curl all fingers; 0 = flat, 1 = closed fist around a ~5 cm object."""
        self.curl = float(np.clip(c, 0.0, 1.0))
        m = self.model
        for name, (_, _, _, angles) in _FINGERS.items():
            for b, a in zip(self.ids.segment_bodies[name], angles, strict=True):
                m.body_quat[b] = quat_wxyz_about_y(np.deg2rad(a * self.curl))
        for b, a in zip(self.ids.segment_bodies["thumb"], _THUMB_CURL, strict=True):
            m.body_quat[b] = quat_wxyz_about_y(np.deg2rad(a * self.curl))

    def set_pose(self, data: mujoco.MjData, pos: np.ndarray, quat_wxyz: np.ndarray) -> None:
        data.mocap_pos[self.ids.root_mocap] = pos
        data.mocap_quat[self.ids.root_mocap] = quat_wxyz

    def attach(self, data: mujoco.MjData, obj_body: str) -> None:
        """Activate the weld so the object keeps its current pose relative to the hand."""
        eq = self.welds[obj_body]
        m = self.model
        b1, b2 = m.eq_obj1id[eq], m.eq_obj2id[eq]
        # relpose = pose of body2 in body1's frame (pos then quat wxyz), anchor at body2's origin
        R1 = data.xmat[b1].reshape(3, 3)
        rel_pos = R1.T @ (data.xpos[b2] - data.xpos[b1])
        q1_inv = np.zeros(4)
        mujoco.mju_negQuat(q1_inv, data.xquat[b1])
        rel_q = np.zeros(4)
        mujoco.mju_mulQuat(rel_q, q1_inv, data.xquat[b2])
        m.eq_data[eq, 0:3] = 0.0
        m.eq_data[eq, 3:6] = rel_pos
        m.eq_data[eq, 6:10] = rel_q
        data.eq_active[eq] = 1

    def release(self, data: mujoco.MjData) -> None:
        for eq in self.welds.values():
            data.eq_active[eq] = 0

    def attached(self, data: mujoco.MjData) -> bool:
        return any(bool(data.eq_active[eq]) for eq in self.welds.values())

    def joints_3d(self, data: mujoco.MjData) -> np.ndarray:
        """(21, 3) world positions of the hand joints, OpenPose order."""
        return data.site_xpos[self.ids.joint_sites].copy()

    def palm_anchor_3d(self, data: mujoco.MjData) -> np.ndarray:
        """(3,) world position of ``PALM_ANCHOR``, fixed in the hand frame."""
        return self._in_world(data, PALM_ANCHOR)

    def tool_point_3d(self, data: mujoco.MjData) -> np.ndarray:
        """(3,) world position of the tool point ``GRASP_POINT``, fixed in the hand frame."""
        return self._in_world(data, GRASP_POINT)

    def _in_world(self, data: mujoco.MjData, local: np.ndarray) -> np.ndarray:
        R = data.xmat[self.root_body].reshape(3, 3)
        return data.xpos[self.root_body] + R @ local


def tool_from_wrist(pos: np.ndarray, quat_wxyz: np.ndarray) -> np.ndarray:
    """(3,) world tool point (``GRASP_POINT``) of a hand whose wrist is at ``pos`` (m), turned
    by ``quat_wxyz``."""
    return pos + rotate_wxyz(quat_wxyz, GRASP_POINT)


def _is_hand_body(model: mujoco.MjModel, body: int) -> bool:
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or ""
    return name.startswith("hand_")


def weld_xml(obj_body: str) -> str:
    return (
        f'<weld name="hand_weld_{obj_body}" body1="{ROOT}" body2="{obj_body}" active="false" '
        'solref="0.02 1" solimp="0.95 0.99 0.001"/>'
    )
