"""The oracle policy: ground-truth future tracks from the scripted robot demonstrator.

At the start of an episode the oracle replays the scripted robot demonstrator from the same
initial state (same task, same scene seed) in a private copy of the environment, without
rendering, and keeps its keypoints (T, K, 3) and gripper commands at every control step. Asked
for a prediction at control step ``s``, it projects the demonstrator's keypoints at steps
``s + k * steps_per_track_step`` (k = 1..H) into each view and adds Gaussian pixel noise of
``noise_px``. It proves the geometry and control stack without any learning. ``style`` (a
preset of ``conf/style/``) is how the demonstrator executes its plan: ``robot`` (its own),
``natural`` (the hand's speed, noise and drawer push height, with the gripper's contact): whether
the robot can follow tracks of that execution when they are predicted perfectly.
"""

from __future__ import annotations

import numpy as np

from mtpi.geometry.camera import project
from mtpi.policies.base import EpisodeContext, Observation, Policy, Prediction
from mtpi.policies.oracle.config import SPEC


class OraclePolicy(Policy):
    spec = SPEC

    def __init__(
        self,
        horizon: int = 16,
        steps_per_track_step: int = 2,
        noise_px: float = 0.0,
        seed: int = 0,
        style: str = "robot",
    ):
        from mtpi.sim.experts import style_preset

        self.style = style_preset(style)  # an unknown preset: ValueError, names the known ones
        self.horizon = horizon
        self.steps_per_track_step = steps_per_track_step
        self.noise_px = noise_px
        self._seed = seed
        self._env = None
        self._env_key = None
        self.kp3d = self.grip = None

    def reset(self, context: EpisodeContext) -> None:
        from mtpi.sim.experts import ScriptedExpert
        from mtpi.sim.tasks import make_env

        key = (context.task, tuple(sorted(context.task_options.items())))
        if self._env_key != key:
            if self._env is not None:
                self._env.close()
            self._env = make_env(context.task, "robot", task_options=context.task_options)
            self._env_key = key
        env = self._env
        env.reset(seed=context.seed)
        expert = ScriptedExpert(env, np.random.default_rng([context.seed, 1]), self.style)
        kp, grip = [env.keypoints_3d()], [0.0]
        while not expert.done:
            action = expert.act(env)
            env.step(action)
            kp.append(env.keypoints_3d())
            grip.append(float(expert.grip_closed))
        self.kp3d, self.grip = np.asarray(kp), np.asarray(grip)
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
        if self._env is not None:
            self._env.close()
