"""Scripted demonstrators: a task's strategy (its environment's ``plan``), executed by either
embodiment.

A task plan is a list of ``Waypoint``s for the *tool point* (robot: the grip site; human: the
point between thumb and fingers, ``hand.GRASP_POINT``) with a yaw and a grip command. Both
embodiments follow the same plan for the same scene, as the paper assumes ("similar motions for
similar states"), except where the hand's geometry forces a difference (``docs/demonstrators.md``).
How a plan is executed is the demonstrator's style (``DemoStyleConfig``, ``conf/style/``): the
robot's constant speed; the hand's ``natural`` style moves faster along min-jerk segments of
random duration through perturbed via-points, so paths and speed profiles vary between demos;
its ``matched`` style executes as the robot does.
"""

from __future__ import annotations

import functools

import numpy as np
from omegaconf import OmegaConf
from scipy.spatial.transform import Rotation

from mtpi.core.paths import CONF, group_options
from mtpi.geometry.rotations import euler_to_quat_wxyz, rotate_wxyz
from mtpi.sim import hand as hand_model
from mtpi.sim.config import DemoStyleConfig
from mtpi.sim.tasks.base import ROBOT_REST_GRIP, HandTarget, MtpiEnv, Waypoint


@functools.cache
def style_preset(name: str) -> DemoStyleConfig:
    """A preset of ``conf/style/`` (``robot``, ``matched``, ``natural``) as its dataclass."""
    path = CONF / "style" / f"{name}.yaml"
    if not path.exists():
        known = ", ".join(group_options("style"))
        raise ValueError(f"unknown demonstrator style {name!r}; choose one of {known}")
    node = OmegaConf.merge(OmegaConf.structured(DemoStyleConfig), OmegaConf.load(path))
    return OmegaConf.to_object(node)


def _min_jerk(s: np.ndarray) -> np.ndarray:
    return 10 * s**3 - 15 * s**4 + 6 * s**5


class ScriptedExpert:
    """Turns a plan into per-control-step commands for ``env.embodiment``.

    Call ``act(env)`` once per control step; it returns the robot action (7,) or, for the human,
    sets the hand target and returns ``None``. ``done`` is True when the plan is finished.
    Segments are built one at a time from where the last one ended, so feedback segments (the
    drawer push, which slows down as the door nears closed) can end anywhere.
    """

    push_gain = 1.6  # 1/s: push speed per metre of door travel left
    push_speed = (0.012, 0.12)  # m/s, min and max push speed
    max_push_s = 6.0

    def __init__(
        self, env: MtpiEnv, rng: np.random.Generator, style: DemoStyleConfig | None = None
    ):
        """``style``: default, each embodiment's own (``robot``; the hand's ``natural``)."""
        self.human = env.embodiment == "human"
        self.style = style or style_preset("natural" if self.human else "robot")
        self.dt = env.control_timestep
        self.rng = rng
        self.plan = env.plan(self.style)
        if self.human:
            self._hand_yaw = rng.uniform(-self.style.yaw_noise, self.style.yaw_noise)
            wrist, quat = env.hand_home()
            if self.style.start_at_robot_rest:  # the tool point where the gripper's rests
                wrist = wrist + ROBOT_REST_GRIP - hand_model.tool_from_wrist(wrist, quat)
                env.place_hand(wrist, quat)
            start_pos = hand_model.tool_from_wrist(wrist, quat)
            self._follow = [start_pos.copy(), np.zeros(3)]  # tool point, velocity (m, m/s)
        else:
            start_pos, R0 = env.eef_pose()
            self._R0 = Rotation.from_matrix(R0)
        self.current = Waypoint(start_pos, self.plan[0].yaw, self.plan[0].grip)
        self._next = 0  # index of the next plan waypoint
        self._queue: list[Waypoint] = []
        self._push_steps = 0
        self.grip_closed = False

    @property
    def done(self) -> bool:
        return self._next >= len(self.plan) and not self._queue

    def _segment(self, wp: Waypoint) -> list[Waypoint]:
        """Interpolated targets from ``self.current`` to ``wp`` (then its settle time)."""
        st, prev = self.style, self.current
        pos = prev.pos + wp.pos if wp.relative else wp.pos.copy()
        if not wp.precise and st.via_noise > 0:
            pos += self.rng.uniform(-st.via_noise, st.via_noise, 3) * [1, 1, 0.5]
        speed = st.speed * (1 + self.rng.uniform(-st.speed_jitter, st.speed_jitter))
        dist = float(np.linalg.norm(pos - prev.pos))
        duration = max(dist / speed, 0.5 * abs(wp.yaw - prev.yaw), self.dt)
        n = max(int(np.ceil(duration / self.dt)), 1)
        s = np.arange(1, n + 1) / n
        s = _min_jerk(s) if st.min_jerk else s
        out = [
            Waypoint((1 - a) * prev.pos + a * pos, (1 - a) * prev.yaw + a * wp.yaw, prev.grip)
            for a in s
        ]
        out += [Waypoint(pos, wp.yaw, wp.grip)] * max(int(round(wp.settle / self.dt)), 1)
        return out

    def _push_target(self, env: MtpiEnv, wp: Waypoint) -> Waypoint | None:
        """Next target of a push, or None when the door is closed (or the push timed out)."""
        remaining = -wp.push * env.door_y()  # door travel left, metres
        self._push_steps += 1
        if remaining < 0.004 or self._push_steps * self.dt > self.max_push_s:
            self._push_steps = 0
            return None
        lo, hi = self.push_speed
        scale = self.style.push_speed_scale
        step = np.clip(self.push_gain * remaining * scale, lo, hi * scale) * self.dt
        return Waypoint(self.current.pos + [0, wp.push * step, 0], wp.yaw, wp.grip)

    def _target(self, env: MtpiEnv) -> Waypoint:
        while True:
            if self._queue:
                return self._queue.pop(0)
            if self._next >= len(self.plan):
                return self.current
            wp = self.plan[self._next]
            if wp.push:
                target = self._push_target(env, wp)
                if target is not None:
                    return target
                self._next += 1
                continue
            self._queue = self._segment(wp)
            self._next += 1

    # ---- commands ------------------------------------------------------------------------
    def act(self, env: MtpiEnv):
        wp = self._target(env)
        self.current = wp
        self.grip_closed = wp.grip > 0.5
        if self.human:
            return self._act_human(env, wp)
        return self._act_robot(env, wp)

    def _act_robot(self, env: MtpiEnv, wp: Waypoint) -> np.ndarray:
        pos, R = env.eef_pose()
        R_target = Rotation.from_euler("z", wp.yaw) * self._R0
        rot_err = (R_target * Rotation.from_matrix(R).inv()).as_rotvec()
        a = np.zeros(7)
        a[:3] = np.clip(12.0 * (wp.pos - pos), -1, 1)
        a[3:6] = np.clip(3.0 * rot_err, -1, 1)
        a[6] = 1.0 if wp.grip > 0.5 else -1.0
        return a

    def _hand_quat(self, yaw: float) -> np.ndarray:
        """(4,) wxyz: the hand turned by ``yaw`` [rad] (and this episode's noise) about z."""
        return euler_to_quat_wxyz("z", yaw + self._hand_yaw)

    def _followed(self, target: np.ndarray, substeps: int = 20) -> np.ndarray:
        """Where the hand's tool point is commanded this step: ``target`` itself, or (style
        ``follow_tau`` > 0) a critically damped second-order response to it, as an arm follows."""
        tau = self.style.follow_tau
        if tau == 0:
            return target
        pos, vel = self._follow
        h, w = self.dt / substeps, 1.0 / tau
        for _ in range(substeps):  # semi-implicit Euler: stable for h * w << 1
            vel = vel + h * (w * w * (target - pos) - 2 * w * vel)
            pos = pos + h * vel
        self._follow = [pos, vel]
        return pos

    def _act_human(self, env: MtpiEnv, wp: Waypoint) -> None:
        quat = self._hand_quat(wp.yaw)
        tool = self._followed(wp.pos)
        wrist = tool - rotate_wxyz(quat, hand_model.GRASP_POINT)
        # curl follows the grip command with a short human-like closing time
        curl_target = hand_model.REST_CURL + wp.grip * (1.0 - hand_model.REST_CURL)
        curl = env.hand.curl + np.clip(curl_target - env.hand.curl, -0.25, 0.25)
        env.set_hand_target(HandTarget(wrist, quat, float(curl)))
        self._grasp_assist(env, curl)
        return None

    def _grasp_assist(self, env: MtpiEnv, curl: float) -> None:
        """Weld the object while the hand is closed around it; release when the hand opens."""
        hand = env.hand
        if not env.graspable:
            return
        body = env.graspable[0]
        attached = hand.attached(env.mj_data)
        if not attached and curl > 0.9:
            tool = hand_model.tool_from_wrist(
                env.mj_data.mocap_pos[hand.ids.root_mocap],
                env.mj_data.mocap_quat[hand.ids.root_mocap],
            )
            if np.linalg.norm(env.body_pos(body) - tool) < 0.03:
                hand.attach(env.mj_data, body)
        elif attached and curl < 0.7:
            hand.release(env.mj_data)
