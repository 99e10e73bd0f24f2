"""serve: the item-and-plate scene, the scripted pick-and-place, and why an episode ended where
it did."""

from __future__ import annotations

import numpy as np

from mtpi.sim.outcomes import LIFTED_M, CarryTracker
from mtpi.sim.tasks.base import TABLE_TOP, MtpiEnv, Waypoint, graspable_box
from mtpi.sim.tasks.serve import SPEC


class ServeOutcome(CarryTracker):
    """never grasped / grasped, not lifted / carried, not placed (held at the end, not over the
    plate) / on the plate, not released (held over it) / dropped (lost while carried, not over
    the plate) / placed off the plate (let go low, off it) / released above the plate (let go over
    it but the item does not rest on it) / on the plate, gripper not open (resting on it, the
    gripper not opened wide enough to count as released)."""

    OUTCOMES = (
        "never_grasped",
        "grasped_not_lifted",
        "carried_not_placed",
        "on_plate_not_released",
        "dropped",
        "placed_off_plate",
        "released_above_plate",
        "on_plate_gripper_closed",
        "success",
    )

    def _over_plate(self, env, pos: np.ndarray, margin: float = 0.0) -> bool:
        return bool(np.linalg.norm(pos[:2] - env.body_pos("plate")[:2]) < env.plate_radius - margin)

    def failure(self, env) -> str:
        if not self.ever_grasped:
            return "never_grasped"
        if self.max_carried_m < LIFTED_M:
            return "grasped_not_lifted"
        item = env.body_pos(self.item)
        if self.held:
            return "on_plate_not_released" if self._over_plate(env, item) else "carried_not_placed"
        rel = self.release_pos
        if not self._over_plate(env, rel):
            return "dropped" if self.height(env, rel) >= LIFTED_M else "placed_off_plate"
        resting = self._over_plate(env, item, 0.01) and self.height(env, item) < 0.02
        return "on_plate_gripper_closed" if resting else "released_above_plate"

    def result(self, env, success: bool) -> dict:
        r = super().result(env, success)
        item, plate = env.body_pos(self.item), env.body_pos("plate")
        r["item_to_plate_cm"] = round(100 * float(np.linalg.norm(item[:2] - plate[:2])), 2)
        return r


class ServeEnv(MtpiEnv):
    """Pick up an item and put it on a plate whose position varies; success: resting on the plate."""

    spec = SPEC
    Outcome = ServeOutcome
    task_object = "item"
    half = 0.02
    plate_radius = 0.075
    plate_half_h = 0.006

    def _objects_xml(self):
        h, r, ph = self.half, self.plate_radius, self.plate_half_h
        return [
            graspable_box("item", h, (0.95, 0.8, 0.15, 1)),
            f'<body name="plate" pos="0 0.2 {TABLE_TOP + ph}"><freejoint name="plate_joint"/>'
            f'<geom name="plate_geom" type="cylinder" size="{r} {ph}" rgba="0.93 0.93 0.96 1" density="2000" group="0"/>'
            f'<geom name="plate_vis" type="cylinder" size="{r} {ph}" rgba="0.93 0.93 0.96 1" contype="0" conaffinity="0" group="1" mass="0"/>'
            f'<geom name="plate_rim" type="cylinder" size="{r * 0.72} {ph * 0.2}" pos="0 0 {ph}" rgba="0.75 0.8 0.9 1" contype="0" conaffinity="0" group="1"/>'
            "</body>",
        ]

    def _place(self, rng):
        side = rng.choice([-1.0, 1.0])
        item = np.array([rng.uniform(-0.10, 0.04), side * rng.uniform(0.02, 0.12)])
        plate = np.array([rng.uniform(-0.06, 0.10), -side * rng.uniform(0.08, 0.18)])
        self._set_free_pose(
            "item_joint", np.array([*item, TABLE_TOP + self.half]), rng.uniform(-0.5, 0.5)
        )
        self._set_free_pose("plate_joint", np.array([*plate, TABLE_TOP + self.plate_half_h]))
        self.episode_info = {"item_xy": item.tolist(), "plate_xy": plate.tolist()}

    def _check_success(self):
        item, plate = self.body_pos("item"), self.body_pos("plate")
        on_plate = np.linalg.norm(item[:2] - plate[:2]) < self.plate_radius - 0.01
        resting = abs(item[2] - (plate[2] + self.plate_half_h + self.half)) < 0.01
        released = not self.in_contact() if self.hand is not None else self._gripper_open()
        return bool(on_plate and resting and released)

    def _gripper_open(self) -> bool:
        return bool(np.sum(np.abs(self.gripper_qpos())) > 0.06)

    def plan(self, style=None) -> list[Waypoint]:
        """Above the item, down, close, up, over the plate, down, open, up."""
        p, q = self.body_pos("item"), self.body_pos("plate")
        yaw = 0.0
        place = q + [0, 0, self.plate_half_h + self.half + 0.012]
        return [
            Waypoint(p + [0, 0, 0.10], yaw, 0),
            Waypoint(p + [0, 0, 0.0], yaw, 0, precise=True),
            Waypoint(p + [0, 0, 0.0], yaw, 1, settle=0.5, precise=True),
            Waypoint(p + [0, 0, 0.12], yaw, 1),
            Waypoint(place + [0, 0, 0.08], yaw, 1),
            Waypoint(place, yaw, 1, settle=0.2, precise=True),
            Waypoint(place, yaw, 0, settle=0.5, precise=True),
            Waypoint(place + [0, 0, 0.10], yaw, 0, settle=0.3),
        ]
