"""lift: the cube's scene, the scripted grasp-and-lift, and why an episode ended where it did."""

from __future__ import annotations

import numpy as np

from mtpi.sim.outcomes import LIFTED_M, CarryTracker
from mtpi.sim.tasks.base import TABLE_TOP, MtpiEnv, Waypoint, graspable_box
from mtpi.sim.tasks.lift import SPEC


class LiftOutcome(CarryTracker):
    OUTCOMES = ("never_grasped", "grasped_not_lifted", "held_below_height", "dropped", "success")
    item = "cube"

    def failure(self, env) -> str:
        if not self.ever_grasped:
            return "never_grasped"
        if self.held:
            return "held_below_height" if self.max_carried_m >= LIFTED_M else "grasped_not_lifted"
        return "dropped" if self.max_carried_m >= LIFTED_M else "grasped_not_lifted"


class LiftEnv(MtpiEnv):
    """Grasp a cube and lift it 10 cm above the table."""

    spec = SPEC
    Outcome = LiftOutcome
    task_object = "cube"
    lift_height = 0.10
    half = 0.022

    def _objects_xml(self):
        return [graspable_box("cube", self.half, (0.85, 0.12, 0.1, 1))]

    def _place(self, rng):
        xy = rng.uniform([-0.10, -0.12], [0.08, 0.12])
        yaw = rng.uniform(-np.pi / 6, np.pi / 6)
        self._set_free_pose("cube_joint", np.array([*xy, TABLE_TOP + self.half]), yaw)
        self.episode_info = {"cube_xy": xy.tolist(), "cube_yaw": float(yaw)}

    def _check_success(self):
        return bool(self.body_pos("cube")[2] > TABLE_TOP + self.half + self.lift_height)

    def plan(self, style=None) -> list[Waypoint]:
        """Above the cube, down, close, lift 17 cm; the grasp turned to the cube's yaw."""
        p = self.body_pos("cube")
        yaw = _grasp_yaw(self.episode_info["cube_yaw"])
        return [
            Waypoint(p + [0, 0, 0.10], yaw, 0),
            Waypoint(p + [0, 0, 0.0], yaw, 0, precise=True),
            Waypoint(p + [0, 0, 0.0], yaw, 1, settle=0.5, precise=True),
            Waypoint(p + [0, 0, 0.17], yaw, 1, settle=0.4),
        ]


def _grasp_yaw(object_yaw: float) -> float:
    """Yaw of a parallel grasp of a square object, the equivalent closest to zero."""
    return float((object_yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4)
