"""mtpi.sim: the robosuite tasks, cameras, hand, demonstrators and episode outcomes.

Importing it picks a headless OpenGL backend (before anything here imports mujoco: EGL unless
``MUJOCO_GL`` says otherwise) and filters robosuite's start-up noise (before robosuite loads)."""

import os

from mtpi.sim import quiet

os.environ.setdefault("MUJOCO_GL", "egl")
if os.environ["MUJOCO_GL"] == "osmesa":
    os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
quiet.install()
