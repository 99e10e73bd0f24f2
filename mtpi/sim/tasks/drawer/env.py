"""drawer: the sliding door's scene, the scripted push, and why an episode ended where it did."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtpi.core.schema import DIRECTIONS
from mtpi.sim.outcomes import OutcomeTracker
from mtpi.sim.tasks.base import TABLE_TOP, MtpiEnv, Waypoint, box
from mtpi.sim.tasks.drawer import SPEC


@dataclass(frozen=True)
class DrawerContact:
    """How an embodiment's end-effector meets the drawer's door: what its geometry forces
    (``docs/demonstrators.md`` measures why, ``mtpi.studies.demonstrators``)."""

    yaw: float  # rad about world z, relative to the embodiment's rest orientation
    grip: float  # 0 open, 0.5 half curled (non-prehensile either way: grasp label 0)
    clearance: float  # m, tool point to the door's edge before the push


DRAWER_CONTACT = {
    # fingers open along the push: the leading finger's outer face pushes, about 6 cm ahead of
    # the grip site, where the hand's side meets the door (its thumb 6.1 cm, its pinky 4.8 cm)
    "robot": DrawerContact(yaw=0.0, grip=0.0, clearance=0.095),
    # the hand pushes with its side, palm down: turned a quarter, it would lead with its
    # fingertips or its forearm; its thumb reaches 6.6 cm to the side
    "human": DrawerContact(yaw=0.0, grip=0.5, clearance=0.095),
}
GRIPPER_FLANGE_HEIGHT = 0.029  # m, the Panda hand's underside above its grip site (its mesh)
FLANGE_ABOVE_DOOR = 0.01  # m, how far the flange passes above the door's top while pushing


class DrawerOutcome(OutcomeTracker):
    """never touched the door / pushed it the wrong way (opened it further) / pushed it short of
    closed / pushed it past closed (overshot)."""

    OUTCOMES = ("never_touched", "wrong_way", "pushed_short", "overshot", "success")

    def __init__(self, stop_still_s: float = 0.0) -> None:
        super().__init__(stop_still_s)
        self.touched = False
        self.start_y: float | None = None
        self.max_open_m = 0.0

    def update(self, env, action: np.ndarray | None = None) -> None:
        super().update(env, action)
        y = env.door_y()
        if self.start_y is None:
            self.start_y = y
        self.max_open_m = max(self.max_open_m, abs(y))
        self.touched = self.touched or env.touching_task_object()

    def failure(self, env) -> str:
        y = env.door_y()
        if not self.touched:
            return "never_touched"
        if self.max_open_m > abs(self.start_y) + 0.01:
            return "wrong_way"
        return "overshot" if np.sign(y) == -np.sign(self.start_y) else "pushed_short"

    def result(self, env, success: bool) -> dict:
        r = super().result(env, success)
        r["door_open_cm"] = round(100 * abs(env.door_y()), 2)
        return r


class DrawerEnv(MtpiEnv):
    """Close a sliding cabinet door by pushing it left (+y) or right (-y).

    ``task_options["direction"]``: ``left``, ``right`` or ``both`` (drawn per episode). The door
    starts open on the opposite side; success: its centre within 1.5 cm of the closed position.
    """

    spec = SPEC
    Outcome = DrawerOutcome
    task_object = "door"
    door_half = (0.012, 0.07, 0.055)
    cabinet_x = 0.08

    def _objects_xml(self):
        x, (dx, dy, dz) = self.cabinet_x, self.door_half
        z0 = self.door_top() - dz
        post = (self.door_top() - TABLE_TOP) / 2  # half height
        wood, dark = (0.55, 0.38, 0.22, 1), (0.12, 0.1, 0.09, 1)
        cab = (
            f'<body name="cabinet" pos="{x} 0 {TABLE_TOP}">'
            + box("cab_rail_bottom", (0, 0, 0.006), (0.03, 0.42, 0.006), wood)
            + box("cab_target", (-0.0305, 0, 0.006), (0.0005, dy, 0.0062), dark, 0, 0)
            # posts as high as the door (what passes over it passes over them), beyond both
            # embodiments' reach beside the farthest-open door (the gripper's trailing finger at
            # y = -0.39 before a left push)
            + box("cab_post_l", (0.0, 0.415, post), (0.03, 0.005, post), wood)
            + box("cab_post_r", (0.0, -0.415, post), (0.03, 0.005, post), wood)
            + "</body>"
        )
        door = (
            f'<body name="door" pos="{x} 0 {z0}">'
            '<joint name="door_slide" type="slide" axis="0 1 0" range="-0.21 0.21" damping="15" frictionloss="1" armature="0.2"/>'
            + box("door_geom", (0, 0, 0), (dx, dy, dz), (0.2, 0.45, 0.75, 1), 3, 3, 'density="300"')
            + box(
                "door_handle",
                (-dx - 0.006, 0, 0.0),
                (0.006, 0.012, 0.025),
                (0.85, 0.85, 0.85, 1),
                3,
                3,
            )
            + "</body>"
        )
        return [cab, door]

    def _place(self, rng):
        opt = self.task_options.get("direction", "both")
        if opt not in DIRECTIONS:
            raise ValueError(
                f"the drawer's direction option must be left, right or both, got {opt!r}"
                " (task.direction=alternate is resolved per episode: TaskConfig.options(index))"
            )
        direction = opt if opt != "both" else str(rng.choice(["left", "right"]))
        offset = rng.uniform(0.10, 0.16)
        # pushing left (+y) closes a door that starts on the right (-y)
        self.sim.data.set_joint_qpos("door_slide", -offset if direction == "left" else offset)
        self.episode_info = {"direction": direction, "door_offset": float(offset)}

    @classmethod
    def door_top(cls) -> float:
        """World z of the door's top face, m: the door hangs on its slide 2 mm above the rail
        (riding on it, a push that also presses down would drag it along the rail)."""
        return TABLE_TOP + 0.014 + 2 * cls.door_half[2]

    def door_y(self) -> float:
        return float(self.sim.data.get_joint_qpos("door_slide"))

    def _check_success(self):
        return abs(self.door_y()) < 0.015

    def nearly_done(self) -> bool:
        """The door is within 1 cm of closed: a demonstrator stops pushing here."""
        return abs(self.door_y()) < 0.01

    def plan(self, style=None) -> list[Waypoint]:
        """Beside the open door, down to the push height (``DRAWER_PUSH_HEIGHT`` or the
        ``style``'s), push until it is closed, up; each embodiment's contact (``DRAWER_CONTACT``)."""
        d = 1.0 if self.episode_info["direction"] == "left" else -1.0
        y_c = self.door_y()
        dy = self.door_half[1]
        x = self.cabinet_x - 0.005
        contact = DRAWER_CONTACT[self.embodiment]
        yaw, grip = contact.yaw, contact.grip
        height = (
            style.push_height if style and style.push_height is not None else DRAWER_PUSH_HEIGHT
        )
        start = np.array([x, y_c - d * (dy + contact.clearance), TABLE_TOP + height])
        return [
            Waypoint(start + [0, 0, 0.12], yaw, grip),
            Waypoint(start, yaw, grip, precise=True),
            Waypoint(np.zeros(3), yaw, grip, push=d),
            Waypoint(np.array([0, 0, 0.12]), yaw, grip, relative=True, settle=0.2),
        ]

    def contact_shift(self) -> np.ndarray:
        """The push starts each embodiment's ``DRAWER_CONTACT.clearance`` from the door's edge,
        so the robot's tool point is that much nearer the door."""
        d = 1.0 if self.episode_info["direction"] == "left" else -1.0
        gap = DRAWER_CONTACT["human"].clearance - DRAWER_CONTACT["robot"].clearance
        return np.array([0.0, d * gap, 0.0])


# the drawer push's tool point above the table, m, for both embodiments (a style may set its
# own): as low as lets the gripper's flange pass FLANGE_ABOVE_DOOR above the door, so the leading
# finger alone meets the door, over its upper ~3 cm (any lower and the flange, 0.2 m wide,
# catches the door's top edge 2-4 cm ahead of the finger)
DRAWER_PUSH_HEIGHT = DrawerEnv.door_top() - TABLE_TOP - GRIPPER_FLANGE_HEIGHT + FLANGE_ABOVE_DOOR
