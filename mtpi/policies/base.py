"""The interface every policy implements and what it declares.

    policy.spec                           # PolicySpec: its label, whom it learns from, what it
                                          # observes and predicts
    policy.reset(context)                 # start of an episode
    prediction = policy.predict(obs)      # Observation -> Prediction
    policy.close()                        # end of an evaluation

A policy is a ``_target_`` in ``conf/policy/`` (the registry: ``policy=mtpi|oracle|...``) whose
class subclasses ``Policy`` and declares a class-level ``spec``; an instance may refine the parts
its arguments decide (``observes``, ``obs_horizon``). The registry reads the declared spec before
anything is built (``mtpi.policies.registry.declared_spec``: sweeps skip what a policy cannot
learn from, tables print its label). The evaluator renders what ``spec.observes`` lists and
executes what ``spec.predicts`` names; the training pipeline loads the data the spec needs and
refuses embodiments outside ``spec.learns_from``. Trained policies subclass
``mtpi.policies.learned.LearnedPolicy``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mtpi.core.schema import CameraParams

# What an Observation can carry: images of the calibrated third-person views, their current
# keypoints, the wrist camera image, proprioception (``mtpi.data.actions.proprio_vector``).
OBSERVATIONS = ("views", "keypoints", "wrist", "proprio")
# tracks: (V, H, K, 2) pixels + grasp per view, executed through triangulation and a rigid fit;
# actions: (N, 7) end-effector deltas + gripper per stored frame (``mtpi.data.actions``).
PREDICTIONS = ("tracks", "actions")


@dataclass(frozen=True)
class PolicySpec:
    """What a policy needs from the evaluator and the data, and what it returns."""

    label: str  # in tables and figures (MT-π, DP, ACT, oracle)
    observes: tuple[str, ...] = ("views", "keypoints")  # of OBSERVATIONS
    predicts: str = "tracks"  # of PREDICTIONS
    learns_from: tuple[str, ...] = ("robot", "human")  # embodiments whose demos it trains on
    obs_horizon: int = 1  # observations per prediction: the current one and obs_horizon - 1
    # earlier ones, one stored frame (steps_per_track_step control steps) apart

    def __post_init__(self):
        object.__setattr__(self, "observes", tuple(self.observes))
        object.__setattr__(self, "learns_from", tuple(self.learns_from))
        unknown = [o for o in self.observes if o not in OBSERVATIONS]
        if unknown or self.predicts not in PREDICTIONS or self.obs_horizon < 1:
            raise ValueError(
                f"PolicySpec: observes {list(self.observes)} (known: {list(OBSERVATIONS)}), "
                f"predicts {self.predicts!r} (known: {list(PREDICTIONS)}), obs_horizon "
                f"{self.obs_horizon} (>= 1)"
            )


@dataclass
class EpisodeContext:
    """What the evaluator knows at the start of an episode (the oracle uses the scene seed)."""

    task: str
    seed: int
    task_options: dict = field(default_factory=dict)


@dataclass
class Observation:
    """One moment of an episode, with what the policy's spec asks for (the rest None)."""

    images: np.ndarray | None  # (V, H, W, 3) uint8, top-down (None unless spec.observes views)
    keypoints: np.ndarray | None  # (V, K, 2) float32 pixels, current keypoints of each view
    cameras: list[CameraParams]  # calibration of each view (for the oracle and control only)
    step: int  # control steps since the episode started
    wrist: np.ndarray | None = None  # (H, W, 3) uint8 wrist camera image
    proprio: np.ndarray | None = None  # (11,) float32, see mtpi.data.actions
    history: tuple[Observation, ...] = ()  # the spec's obs_horizon - 1 earlier ones, oldest first


@dataclass
class Prediction:
    """What a policy returns: tracks and grasps (``predicts="tracks"``) or an action chunk."""

    tracks: np.ndarray | None = None  # (V, H, K, 2) float pixels of future keypoints, t+1..t+H
    grasp: np.ndarray | None = None  # (V, H) in [0, 1]
    actions: np.ndarray | None = None  # (N, 7) eef deltas + gripper, one per frame from now
    execute: int | None = None  # of the N actions, how many to execute (None: all)


class Policy:
    """What the evaluator drives. Subclasses set ``spec`` (class-level) and implement
    ``predict``; ``reset`` and ``close`` do nothing unless the policy holds episode state or
    resources (the oracle's private simulator)."""

    spec: PolicySpec

    def reset(self, context: EpisodeContext) -> None:
        """Start of an episode."""

    def predict(self, obs: Observation) -> Prediction:
        raise NotImplementedError

    def close(self) -> None:
        """End of an evaluation: release what ``reset`` opened."""
