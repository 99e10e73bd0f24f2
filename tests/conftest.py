"""Test-wide setup: a headless OpenGL backend before anything imports mujoco."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


LIFT_EPISODES = (4, 4)  # robot, human: the most any module's STORE_EPISODES asks for


@pytest.fixture(scope="session")
def lift_stores(tmp_path_factory):
    """``LIFT_EPISODES`` lift episodes per embodiment at 64 x 64 pixels (robot ones with the
    wrist camera), collected once per test session with ``python -m mtpi.collect``'s config."""
    from pathlib import Path

    from hydra import compose, initialize_config_dir

    from mtpi.config import register, typed
    from mtpi.data.collection import collect

    register()
    conf = str(Path(__file__).resolve().parents[1] / "conf")
    root = tmp_path_factory.mktemp("lift")
    for emb, n in zip(("robot", "human"), LIFT_EPISODES, strict=True):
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


@pytest.fixture(scope="module")
def stores(request, lift_stores, tmp_path_factory):
    """``stores / "robot"``, ``stores / "human"``: the first ``STORE_EPISODES = (robot, human)``
    episodes (the test module's) of ``lift_stores``, a copy of the module's own. Each episode's
    seed is a function of its index, so these are the very episodes a collection of that many
    would record."""
    import shutil

    from mtpi.core.schema import episode_name
    from mtpi.data.store import EpisodeStore

    root = tmp_path_factory.mktemp("lift_subset")
    for emb, n in zip(("robot", "human"), request.module.STORE_EPISODES, strict=True):
        assert n <= LIFT_EPISODES[emb == "human"], "raise LIFT_EPISODES"
        shutil.copytree(lift_stores / emb, root / emb)
        for i in range(n, LIFT_EPISODES[emb == "human"]):
            shutil.rmtree(root / emb / episode_name(i))
        assert EpisodeStore.open(root / emb).episode_indices() == list(range(n))
    return root
