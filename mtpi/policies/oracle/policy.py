"""The oracle policy: ground-truth future tracks from a scripted demonstrator.

At the start of an episode the oracle runs a scripted demonstrator from the same initial state
(same task, same scene seed) in a private copy of the environment, without rendering, and keeps
the robot's keypoints (T, K, 3) and gripper commands at every control step. Asked for a
prediction at control step ``s``, it projects those keypoints at steps
``s + k * steps_per_track_step`` (k = 1..H) into each view and adds Gaussian pixel noise of
``noise_px``. It proves the geometry and control stack without any learning.

``source`` is whose demonstration is replayed:
- ``robot``: the robot demonstrator executes its plan and its own keypoints are replayed.
- ``human``: the hand demonstrator performs the scene (its plan, with what the hand's geometry
  forces: ``docs/demonstrators.md``), and its motion is carried by the robot's keypoints: at each
  step the robot's keypoint template (the gripper open, or closed on the task's object as the
  robot's demonstrator holds it, in the grip-site frame) is placed
  at the hand's tool point and turned as the hand is turned from its rest orientation. These are
  the tracks a perfectly retargeted human demonstration of this scene would give; the robot
  starts from its own rest pose, so the first plans carry it to the hand's path.
- ``human_at_contact``: the same, moved by ``MtpiEnv.contact_shift`` (the gap between the
  hand's and the gripper's clearance to the drawer's door; none since the drawer's revision 2,
  where both push with a part about 6 cm ahead of the tool point), so the robot meets the scene
  where its own demonstrator would: a retargeting that knew where each embodiment touches.

``style`` (a preset of ``conf/style/``) is how the demonstrator executes its plan: ``robot``
(the robot's own execution), ``matched`` (the same, for the hand), ``natural`` (the hand's
speed, noise and drawer push height): whether the robot can follow tracks of that execution when
they are predicted perfectly.
"""

from __future__ import annotations

import numpy as np

from mtpi.geometry.camera import project
from mtpi.policies.base import EpisodeContext, Observation, Policy, Prediction
from mtpi.policies.oracle.config import SPEC, OracleConfig

SOURCES = ("robot", "human", "human_at_contact")
_CLOSE_STEPS = 15  # control steps for the Panda gripper to close fully (0.75 s)


class OraclePolicy(Policy):
    spec = SPEC

    def __init__(
        self,
        horizon: int = OracleConfig.horizon,
        steps_per_track_step: int = OracleConfig.steps_per_track_step,
        noise_px: float = OracleConfig.noise_px,
        seed: int = OracleConfig.seed,
        style: str = OracleConfig.style,
        source: str = OracleConfig.source,
    ):
        from mtpi.sim.experts import style_preset

        self.style = style_preset(style)  # an unknown preset: ValueError, names the known ones
        if source not in SOURCES:
            raise ValueError(
                f"unknown oracle source {source!r}; choose one of {', '.join(SOURCES)}"
            )
        self.source = source
        self.horizon = horizon
        self.steps_per_track_step = steps_per_track_step
        self.noise_px = noise_px
        self._seed = seed
        self._envs: dict = {}  # (embodiment, task, options) -> private environment
        self._templates: dict[str, dict[bool, np.ndarray]] = {}  # task -> the gripper's
        self.kp3d = self.grip = None

    def _env(self, context: EpisodeContext, embodiment: str):
        from mtpi.sim.tasks import make_env

        key = (embodiment, context.task, tuple(sorted(context.task_options.items())))
        if key not in self._envs:
            for k in [k for k in self._envs if k[0] == embodiment]:  # one scene kind at a time
                self._envs.pop(k).close()
            self._envs[key] = make_env(context.task, embodiment, task_options=context.task_options)
        env = self._envs[key]
        env.reset(seed=context.seed)
        return env

    def reset(self, context: EpisodeContext) -> None:
        robot = self._env(context, "robot")
        rng = np.random.default_rng([context.seed, 1])
        if self.source == "robot":
            self.kp3d, self.grip = robot_demonstration(robot, rng, self.style)
        else:
            if context.task not in self._templates:  # once: the object's width is the task's
                self._templates[context.task] = robot_keypoint_templates(robot)
                robot = self._env(context, "robot")  # the templates moved its gripper
            hand = self._env(context, "human")
            shift = hand.contact_shift() if self.source == "human_at_contact" else np.zeros(3)
            self.kp3d, self.grip = hand_motion_on_robot(
                hand, robot, self._templates[context.task], rng, self.style
            )
            self.kp3d = self.kp3d + shift
        self._rng = np.random.default_rng([self._seed, context.seed])

    def predict(self, obs: Observation) -> Prediction:
        idx = obs.step + self.steps_per_track_step * np.arange(1, self.horizon + 1)
        idx = np.minimum(idx, len(self.kp3d) - 1)
        future = self.kp3d[idx]  # (H, K, 3)
        tracks = np.stack(
            [project(future, np.asarray(c.K), np.asarray(c.cam_to_world))[0] for c in obs.cameras]
        )
        if self.noise_px > 0:
            tracks = tracks + self._rng.normal(0.0, self.noise_px, tracks.shape)
        grasp = np.broadcast_to(self.grip[idx], (len(obs.cameras), self.horizon)).copy()
        return Prediction(tracks=tracks, grasp=grasp)

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs = {}


def robot_demonstration(env, rng: np.random.Generator, style) -> tuple[np.ndarray, np.ndarray]:
    """The robot demonstrator on ``env``'s scene: keypoints (T, K, 3) m and grip (T,) in {0, 1}
    at every control step, the state before the first action included."""
    from mtpi.sim.experts import ScriptedExpert

    expert = ScriptedExpert(env, rng, style)
    kp, grip = [env.keypoints_3d()], [0.0]
    while not expert.done:
        env.step(expert.act(env))
        kp.append(env.keypoints_3d())
        grip.append(float(expert.grip_closed))
    return np.asarray(kp), np.asarray(grip)


def robot_keypoint_templates(env) -> dict[bool, np.ndarray]:
    """The robot's keypoints in its grip-site frame, gripper open (False) and closed (True):
    (K, 3) m each. Closed as the robot's demonstrator closes it on the task's object (its
    fingers stop at the object's width), or on nothing where the task grasps nothing: a gripper
    closed on nothing has its finger keypoints 2 cm farther in, a shape a robot that holds the
    object cannot take. Steps ``env`` (reset it afterwards)."""
    from mtpi.sim.experts import ScriptedExpert, style_preset

    pos, R = env.eef_pose()
    out = {False: (env.keypoints_3d() - pos) @ R}  # R^T (kp - pos), row-wise
    expert = ScriptedExpert(env, np.random.default_rng(0), style_preset("robot"))
    closed_steps = 0
    while closed_steps < _CLOSE_STEPS:
        grasp = bool(env.graspable) and not expert.done  # else: close on nothing
        env.step(expert.act(env) if grasp else np.r_[np.zeros(6), 1.0])
        closed_steps += expert.grip_closed if grasp else 1
    pos, R = env.eef_pose()
    out[True] = (env.keypoints_3d() - pos) @ R
    return out


def hand_motion_on_robot(
    hand_env, robot_env, templates: dict[bool, np.ndarray], rng: np.random.Generator, style
) -> tuple[np.ndarray, np.ndarray]:
    """The hand demonstrator on ``hand_env``'s scene, carried by the robot's keypoints: (T, K, 3)
    m and grip (T,) in {0, 1} at every control step. The robot's grip site takes the hand's tool
    point (``hand.GRASP_POINT``), its orientation the hand's rotation from the hand's rest
    orientation applied to the robot's rest orientation (``robot_env``'s, after reset)."""
    from mtpi.sim.experts import ScriptedExpert

    _, R_rest = robot_env.eef_pose()
    hand, data = hand_env.hand, hand_env.mj_data
    expert = ScriptedExpert(hand_env, rng, style)
    kp, grip = [], []

    def record(closed: bool) -> None:
        R_hand = data.xmat[hand.root_body].reshape(3, 3)
        tool = hand.tool_point_3d(data)
        R = R_hand @ R_rest  # the hand's rest orientation is the identity (mtpi.sim.hand)
        kp.append(tool + templates[closed] @ R.T)
        grip.append(float(closed))

    record(False)
    while not expert.done:
        expert.act(hand_env)
        hand_env.step(np.zeros(hand_env.action_dim))
        record(expert.grip_closed)
    return np.asarray(kp), np.asarray(grip)
