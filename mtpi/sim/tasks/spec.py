"""What a task declares, free of the simulator: the facts the data, training, evaluation and
analysis layers read without loading robosuite (``TaskSpec``), and its camera rig
(``CameraSpec``). Its behaviour (the robosuite scene, the scripted plan, the outcome tracker) is
the ``env.py`` beside its declaration (``mtpi/sim/tasks/<name>/``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CameraSpec:
    """A look-at camera: ``eye`` and ``target`` in world metres, vertical field of view in degrees."""

    name: str
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fovy: float = 45.0


# the calibrated pair (``core.schema.TRACK_VIEWS``) every task sees unless it declares its own
DEFAULT_CAMERAS = (
    CameraSpec("cam_left", eye=(0.55, 0.42, 1.30), target=(-0.04, 0.0, 0.95), fovy=38.0),
    CameraSpec("cam_right", eye=(0.55, -0.42, 1.30), target=(-0.04, 0.0, 0.95), fovy=38.0),
)


@dataclass(frozen=True)
class TaskSpec:
    """One task, declared once (``mtpi/sim/tasks/<name>/__init__.py``: ``SPEC``).

    ``env``: the environment class in the folder's ``env.py`` (scene, ``plan``, ``Outcome``).
    ``revision``: the scene-and-demonstrator revision, in its stores' key and every record: bump
    it when the scene or the plan changes, so stores of the old one are collected again and models
    trained on it are refused. ``grasps``: the body the task grasps (the hand welds to it; human
    video gets grasp labels in these tasks only, as the paper labels grasps "for prehensile
    tasks"), None for a non-prehensile task. ``cameras``: the two calibrated views, as recorded
    and as evaluated. ``options``: the ``TaskConfig`` fields the environment reads
    (``task_options``).
    """

    name: str
    env: str
    revision: int = 1
    grasps: str | None = None
    cameras: tuple[CameraSpec, ...] = DEFAULT_CAMERAS
    options: tuple[str, ...] = ()

    @property
    def prehensile(self) -> bool:
        return self.grasps is not None
