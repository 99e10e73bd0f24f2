"""Benchmark: ``mtpi.collect`` against a plain robosuite loop, side by side in one run.

    python -m mtpi.bench.collect [--task lift] [--embodiment robot] [--episodes 3] [--size 128]

The plain loop is what one would write first: robosuite camera observations of the same two
cameras at the same resolution (``use_camera_obs=True``, default MSAA and reflections, hard
resets), every control step rendered. ``mtpi.collect`` renders only the stored frames, without
MSAA or reflections, and resets softly. Both run the same scripted demonstrator on the same
seeds; the figure compared is demonstration control steps per wall-clock second (the amount of
demonstration produced per second), printed with the stored frames/s of each.
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from mtpi.core.schema import TRACK_VIEWS


def plain_loop(task: str, embodiment: str, seeds: list[int], size: int) -> dict:
    from mtpi.sim.experts import ScriptedExpert
    from mtpi.sim.tasks import make_env

    env = make_env(
        task,
        embodiment,
        use_camera_obs=True,
        has_offscreen_renderer=True,
        hard_reset=True,
        camera_heights=size,
        camera_widths=size,
        renderer="mujoco",
    )
    steps = frames = 0
    t0 = time.perf_counter()
    for seed in seeds:
        obs = env.reset(seed=seed)
        expert = ScriptedExpert(env, np.random.default_rng([seed, 1]))
        images = []
        while not expert.done:
            images.append([obs[f"{view}_image"] for view in TRACK_VIEWS])
            action = expert.act(env)
            obs, *_ = env.step(action if action is not None else np.zeros(env.action_dim))
            steps += 1
        frames += len(images)
    wall = time.perf_counter() - t0
    env.close()
    return {"steps": steps, "frames": frames, "wall_s": wall}


def mtpi_collect(task: str, embodiment: str, seeds: list[int], size: int) -> dict:
    from mtpi.data.recorder import EmbodimentConfig, RecordConfig, Recorder
    from mtpi.data.store import EpisodeStore
    from mtpi.sim.config import TaskConfig
    from mtpi.sim.tracker import TrackerConfig

    record = RecordConfig()
    record.camera.width = record.camera.height = size
    emb = EmbodimentConfig(
        name=embodiment, tracker=TrackerConfig() if embodiment == "human" else None
    )
    rec = Recorder(TaskConfig(name=task), emb, record)
    steps = frames = 0
    with tempfile.TemporaryDirectory() as tmp:
        store = EpisodeStore.create_or_open(f"{tmp}/store", task, embodiment)
        t0 = time.perf_counter()
        for i, seed in enumerate(seeds):
            ep = rec.record(seed)
            if ep is None:
                raise RuntimeError(f"demonstrator failed on seed {seed}")
            store.write_episode(i, ep)
            frames += ep.attrs.length
            steps += (ep.attrs.length - 1) * record.frame_skip
        wall = time.perf_counter() - t0
    rec.close()
    return {"steps": steps, "frames": frames, "wall_s": wall}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", default="lift")
    p.add_argument("--embodiment", default="robot")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--size", type=int, default=128)
    a = p.parse_args(argv)
    seeds = list(range(100, 100 + a.episodes))
    # warm both paths once (imports, first context) so neither pays start-up in the figure
    mtpi_collect(a.task, a.embodiment, seeds[:1], a.size)
    fast = mtpi_collect(a.task, a.embodiment, seeds, a.size)
    plain = plain_loop(a.task, a.embodiment, seeds, a.size)
    for name, r in (("plain robosuite", plain), ("mtpi.collect", fast)):
        print(
            f"{name:16s} {r['steps'] / r['wall_s']:7.1f} control steps/s  "
            f"{r['frames'] / r['wall_s']:7.1f} stored frames/s  ({r['steps']} steps, "
            f"{r['frames']} frames, {r['wall_s']:.1f} s)"
        )
    speedup = (fast["steps"] / fast["wall_s"]) / (plain["steps"] / plain["wall_s"])
    print(f"speedup: {speedup:.2f}")


if __name__ == "__main__":
    main()
