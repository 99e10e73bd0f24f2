"""Factories the test modules share: synthetic episodes, recorders that keep segmentation
masks, the smoke training config, a shrunk sweep command. One place each, imported by the
modules that use them (no test module imports another)."""

from __future__ import annotations

import itertools
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from hydra import compose, initialize_config_dir

from mtpi.core import schema
from mtpi.data.recorder import EmbodimentConfig, RecordConfig, Recorder
from mtpi.sim.config import CameraConfig, TaskConfig
from mtpi.sim.tracker import TrackerConfig

ROOT = Path(__file__).resolve().parents[1]
CONF = str(ROOT / "conf")


# ---- synthetic episodes (the store's and the windows' tests) ---------------------------------
H, W = 24, 32


def make_episode(
    seed: int = 0,
    T: int = 5,
    task: str = "lift",
    embodiment: str = "robot",
    views: tuple[str, ...] = ("cam_left", "cam_right"),
) -> schema.Episode:
    rng = np.random.default_rng(seed)
    K, J = len(schema.KEYPOINT_NAMES), len(schema.HAND_JOINT_NAMES)
    cameras = {
        v: {
            "name": v,
            "K": [[50.0, 0.0, W / 2], [0.0, 50.0, H / 2], [0.0, 0.0, 1.0]],
            "cam_to_world": np.eye(4).tolist(),
            "width": W,
            "height": H,
        }
        for v in views
    }
    arrays: dict[str, np.ndarray] = {}
    for v in views:
        kp = rng.uniform(0, W, size=(T, K, 2)).astype(np.float32)
        kp[0, 1] = np.nan  # tracker loss
        arrays[f"views/{v}/rgb"] = rng.integers(0, 256, size=(T, H, W, 3), dtype=np.uint8)
        arrays[f"views/{v}/keypoints"] = kp
        arrays[f"views/{v}/grasp"] = (rng.random(T) > 0.5).astype(np.uint8)
        arrays[f"views/{v}/visible"] = np.ones((T, K), np.uint8)
        arrays[f"truth/views/{v}/keypoints"] = rng.normal(size=(T, K, 2)).astype(np.float32)
    arrays["truth/keypoints_3d"] = rng.normal(size=(T, K, 3)).astype(np.float32)
    arrays["truth/contact"] = (rng.random(T) > 0.5).astype(np.uint8)
    if embodiment == "robot":
        arrays["robot/eef_pos"] = rng.normal(size=(T, 3)).astype(np.float32)
        arrays["robot/eef_quat"] = rng.normal(size=(T, 4)).astype(np.float32)
        arrays["robot/joint_pos"] = rng.normal(size=(T, 7)).astype(np.float32)
        arrays["robot/gripper_qpos"] = rng.normal(size=(T, 2)).astype(np.float32)
        arrays["robot/actions"] = rng.normal(size=(T, 7)).astype(np.float32)
        arrays["views/cam_wrist/rgb"] = rng.integers(0, 256, size=(T, 16, 16, 3), dtype=np.uint8)
    else:
        for v in views:
            arrays[f"views/{v}/hand_joints"] = rng.normal(size=(T, J, 2)).astype(np.float32)
        arrays["truth/hand_joints_3d"] = rng.normal(size=(T, J, 3)).astype(np.float32)
    attrs = schema.EpisodeAttrs(
        task=task,
        embodiment=embodiment,
        seed=seed,
        success=True,
        length=T,
        fps=20.0,
        cameras=cameras,
        views=list(views),
        attempts=2,
        task_info={"direction": "left"},
    )
    return schema.Episode(attrs=attrs, arrays=arrays)


# ---- recordings with segmentation masks (the simulator's and the masks' tests) ---------------
VIEWS = ("cam_left", "cam_right")

SEED = 0  # root seed; episode i uses episode_seed(SEED, embodiment, i)

EXACT = TrackerConfig(noise_px=0.0, jitter_px=0.0, drop_prob=0.0)

TASK_OBJECT_BODY = {"lift": "cube", "serve": "item", "drawer": "door"}


def make_recorder(
    task: str,
    embodiment: str,
    tracker: TrackerConfig | None = None,
    direction: str = "both",
    camera: CameraConfig | None = None,
) -> Recorder:
    if embodiment == "human" and tracker is None:
        tracker = EXACT
    emb = EmbodimentConfig(name=embodiment, tracker=tracker)
    return Recorder(
        TaskConfig(name=task, direction=direction),
        emb,
        RecordConfig(camera=camera or CameraConfig()),
    )


@dataclass
class Recorded:
    """An episode with what the ``on_frame`` callback saw at each stored frame."""

    ep: schema.Episode | None
    seg: dict[str, np.ndarray]  # view -> (T, H, W) geom ids, -1 background
    manipulator: np.ndarray  # geom ids of the gripper / hand
    obj: np.ndarray  # geom ids of the task object
    obj_pos: np.ndarray  # (T, 3) task-object body position, world metres
    model: mujoco.MjModel
    order: int  # position in the sequence of recordings of this module (for ordering checks)


_ORDER = itertools.count()


def record_with_masks(rec: Recorder, seed: int) -> Recorded:
    seg: dict[str, list] = {v: [] for v in VIEWS}
    obj_pos: list[np.ndarray] = []
    body = TASK_OBJECT_BODY[rec.task.name]

    def on_frame(env, renderer):
        for v in VIEWS:
            seg[v].append(renderer.segmentation(env.mj_data, v))
        obj_pos.append(env.body_pos(body))

    ep = rec.record(seed, on_frame=on_frame)
    env = rec.env
    return Recorded(
        ep=ep,
        seg={v: np.asarray(s) for v, s in seg.items()},
        manipulator=np.asarray(env.manipulator_geoms()),
        obj=np.asarray(env.object_geoms),
        obj_pos=np.asarray(obj_pos),
        model=env.mj_model,
        order=next(_ORDER),
    )


# tiny sizes of each registered policy (built on 64 px images of the stores below)
TINY_POLICIES = {
    "mtpi": ["experiment=smoke"],
    "dp": ["experiment=quickstart_dp", "policy.encoder.channels=[8,16]", "policy.encoder.out_dim=16",
           "policy.backbone.down_dims=[16,32]", "policy.backbone.diffusion_step_embed_dim=16"],
    "act": ["experiment=quickstart_act", "policy.encoder.channels=[8,16,16]",
            "policy.d_model=32", "policy.dim_feedforward=64", "policy.n_heads=2",
            "policy.n_encoder_layers=1", "policy.n_vae_layers=1"],
}  # fmt: skip


# ---- training ---------------------------------------------------------------------------------
def smoke_train_config(stores, out, *overrides):
    """The smoke preset's training config on ``stores`` (robot/, human/) at 32 px, into ``out``."""
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return compose(
            "train",
            overrides=[
                "experiment=smoke",
                f"data.robot_path={stores / 'robot'}",
                f"data.human_path={stores / 'human'}",
                f"out={out}",
                "data.image_size=32",
                "trainer.progress=false",
                "retarget.epochs=20",
                *overrides,
            ],
        )


# ---- a shrunk sweep (the sweeps' and Slurm's tests) -------------------------------------------
TINY_SWEEP = [
    "collect.robot.num_episodes=3",
    "collect.human.num_episodes=3",
    "collect.robot.record.camera.width=48",
    "collect.robot.record.camera.height=48",
    "data.val_demos=1",
    "data.image_size=32",
    "trainer.steps=2",
    "trainer.val_every=0",
    "trainer.ckpt_every=1",
    "retarget.epochs=2",
    "evaluate.num_episodes=1",
    "evaluate.max_steps=16",
    "evaluate.workers=1",
]

# MT-π and DP, robot demos 1 and 5 (5 > the 2 the store holds beside its validation episode:
# those jobs fail), human demos 0 and 2 (DP skips its human > 0 jobs)
GRID = ["experiment=quickstart,quickstart_dp", "data.robot_demos=1,5", "data.human_demos=0,2"]


def sweep_command(
    sweep_dir: Path, *extra: str, name: str = "heatmap_mini", grid=GRID, cache: Path | None = None
) -> list[str]:
    cache = cache or sweep_dir.parent / "cache"
    return [
        sys.executable, "-m", "mtpi.run", "--config-dir", str(ROOT / "sweeps"),
        "--config-name", name, *grid, *TINY_SWEEP, f"cache_dir={cache}",
        f"hydra.sweep.dir={sweep_dir}", *extra,
    ]  # fmt: skip


def env() -> dict:
    return dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
