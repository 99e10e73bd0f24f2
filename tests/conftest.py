"""Test-wide setup: a headless OpenGL backend before anything imports mujoco."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="module")
def stores(request, tmp_path_factory):
    """``stores / "robot"``, ``stores / "human"``: lift episodes at 64 x 64 pixels (robot ones
    with the wrist camera), collected in the simulator with ``python -m mtpi.collect``'s config;
    as many as the test module's ``STORE_EPISODES = (robot, human)`` says."""
    from pathlib import Path

    from hydra import compose, initialize_config_dir

    from mtpi.config import register, typed
    from mtpi.data.collection import collect

    register()
    conf = str(Path(__file__).resolve().parents[1] / "conf")
    root = tmp_path_factory.mktemp("lift")
    robot, human = request.module.STORE_EPISODES
    for emb, n in (("robot", robot), ("human", human)):
        with initialize_config_dir(config_dir=conf, version_base="1.3"):
            cfg = compose(
                "collect",
                overrides=[
                    f"embodiment={emb}",
                    f"num_episodes={n}",
                    f"out={root / emb}",
                    "record.camera.width=64",
                    "record.camera.height=64",
                    "progress=false",
                ],
            )
        collect(typed(cfg))
    return root
