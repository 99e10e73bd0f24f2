"""The closed-loop evaluator: any policy, on the robot, through the two-view control stack.

Each cycle: render both calibrated views, compute the robot's current keypoints from forward
kinematics and the cameras, ask the policy for tracks per view, turn them into OSC_POSE actions
(``mtpi.control.TrackController``) and execute ``action_horizon`` track steps. Test scenes come
from the ``eval`` seed stream, disjoint from every training stream (``episode_seed``).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from mtpi.control import ControlConfig, TrackController
from mtpi.data.collection import episode_seed
from mtpi.geometry.camera import project
from mtpi.parallel import run_jobs
from mtpi.policies.base import EpisodeContext, Observation
from mtpi.sim.outcomes import outcome_counts, outcome_tracker

STAGES = ("render", "policy", "geometry", "control", "sim")


@dataclass
class EvalSettings:
    task: str
    task_options: dict
    width: int = 128
    height: int = 128
    max_steps: int = 400  # control steps per episode
    control: ControlConfig = field(default_factory=ControlConfig)
    video_dir: str | None = None  # an mp4 per episode when set


class Evaluator:
    """Owns one robot environment, renderer and policy; runs seeded episodes."""

    def __init__(self, settings: EvalSettings, policy):
        from mtpi.sim.cameras import camera_params
        from mtpi.sim.rendering import FastRenderer
        from mtpi.sim.tasks import DEFAULT_CAMERAS, make_env

        self.s, self.policy = settings, policy
        self.env = make_env(settings.task, "robot", task_options=settings.task_options)
        self.renderer = FastRenderer(self.env.mj_model, settings.width, settings.height)
        self.views = [c.name for c in DEFAULT_CAMERAS]
        self.env.reset(seed=0)
        m, d = self.env.mj_model, self.env.mj_data
        self.cameras = [camera_params(m, d, v, settings.width, settings.height) for v in self.views]
        self.controller = TrackController(settings.control)

    def close(self) -> None:
        self.renderer.close()
        self.env.close()
        if hasattr(self.policy, "close"):
            self.policy.close()

    def current_keypoints(self) -> np.ndarray:
        """(V, K, 2) pixels of the robot keypoints in each view (FK + calibrated cameras)."""
        kp = self.env.keypoints_3d()
        return np.stack(
            [project(kp, np.asarray(c.K), np.asarray(c.cam_to_world))[0] for c in self.cameras]
        ).astype(np.float32)

    def run_episode(self, index: int, seed: int, on_plan=None) -> dict:
        """One seeded episode; ``on_plan(images, keypoints, prediction)`` is called at each plan."""
        env, ctrl, clock = self.env, self.controller, {k: 0.0 for k in STAGES}
        env.reset(seed=seed)
        self.policy.reset(EpisodeContext(self.s.task, seed, dict(self.s.task_options)))
        ctrl.reset()
        outcome = outcome_tracker(self.s.task)
        writer = _VideoWriter(self.s.video_dir, index) if self.s.video_dir else None
        step, cycles, success = 0, 0, False
        while step < self.s.max_steps and not success:
            t0 = time.perf_counter()
            images = np.stack([self.renderer.rgb(env.mj_data, v) for v in self.views])
            kp = self.current_keypoints()
            t1 = time.perf_counter()
            pred = self.policy.predict(Observation(images, kp, self.cameras, step))
            t2 = time.perf_counter()
            ctrl.plan(pred.tracks, pred.grasp, self.cameras, kp, *env.eef_pose())
            t3 = time.perf_counter()
            clock["render"] += t1 - t0
            clock["policy"] += t2 - t1
            clock["geometry"] += t3 - t2
            if writer is not None:
                writer.add(images, kp, pred.tracks)
            if on_plan is not None:
                on_plan(images, kp, pred)
            cycles += 1
            while not ctrl.done and step < self.s.max_steps:
                t4 = time.perf_counter()
                action = ctrl.act(*env.eef_pose())
                t5 = time.perf_counter()
                env.step(action)
                clock["control"] += t5 - t4
                clock["sim"] += time.perf_counter() - t5
                outcome.update(env, action)
                step += 1
                if writer is not None and ctrl.step % self.s.control.steps_per_track_step == 0:
                    frames = np.stack([self.renderer.rgb(env.mj_data, v) for v in self.views])
                    writer.add(frames, self.current_keypoints(), pred.tracks)
                if env._check_success():
                    success = True
                    break
        if writer is not None:
            writer.close()
        return {
            "index": index,
            "seed": int(seed),
            "success": bool(success),
            **outcome.result(env, success),
            "length_steps": step,
            "cycles": cycles,
            "task_info": dict(env.episode_info),
            "seconds": clock,
        }


def tracks_frame(images: np.ndarray, keypoints: np.ndarray, tracks: np.ndarray) -> np.ndarray:
    """Views side by side (upscaled RGB) with current keypoints and predicted tracks drawn.

    images (V, H, W, 3) uint8, keypoints (V, K, 2) px, tracks (V, H, K, 2) px."""
    from mtpi.data.preview import draw_keypoints, draw_tracks, upscale_factor

    scale = upscale_factor(*images.shape[1:3])
    tiles = []
    for img, kp, tr in zip(images, keypoints, tracks, strict=True):
        tile = np.ascontiguousarray(np.repeat(np.repeat(img, scale, 0), scale, 1))
        draw_tracks(tile, tr, scale)
        draw_keypoints(tile, kp, scale)
        tiles.append(tile)
    return np.concatenate(tiles, axis=1)


class _VideoWriter:
    """An mp4 of both views side by side, a frame per track step (10 fps), with the current
    keypoints and the tracks of the plan being executed (rendering it is not in the timings)."""

    def __init__(self, directory: str, index: int, fps: float = 10.0):
        self.path = Path(directory) / f"episode_{index:03d}.mp4"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fps, self._w = fps, None

    def add(self, images, keypoints, tracks) -> None:
        import cv2

        frame = cv2.cvtColor(tracks_frame(images, keypoints, tracks), cv2.COLOR_RGB2BGR)
        if self._w is None:
            h, w = frame.shape[:2]
            self._w = cv2.VideoWriter(
                str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), self.fps, (w, h)
            )
        self._w.write(frame)

    def close(self) -> None:
        if self._w is not None:
            self._w.release()


# ---- running many episodes ------------------------------------------------------------
class _EvalWorker:
    def __init__(self, settings: EvalSettings, policy_factory):
        self.evaluator = Evaluator(settings, policy_factory())

    def __call__(self, job: tuple[int, int]) -> dict:
        return self.evaluator.run_episode(*job)

    def close(self) -> None:
        self.evaluator.close()


def evaluate(
    settings: EvalSettings,
    policy_factory,
    episodes: int | list[int],
    seed: int,
    workers: int = 1,
    progress: bool = True,
) -> dict:
    """Run test scenes ``range(episodes)`` (or the listed indices) of the ``eval`` seed stream;
    ``policy_factory()`` builds the policy (per worker)."""
    indices = range(episodes) if isinstance(episodes, int) else episodes
    jobs = [(i, episode_seed(seed, "eval", i)) for i in indices]
    t0 = time.perf_counter()
    results = run_jobs(
        _EvalWorker, (settings, policy_factory), jobs, workers, f"eval {settings.task}", progress
    )
    results.sort(key=lambda r: r["index"])
    cycles = max(sum(r["cycles"] for r in results), 1)
    steps = max(sum(r["length_steps"] for r in results), 1)
    total = {k: sum(r["seconds"][k] for r in results) for k in STAGES}
    return {
        "task": settings.task,
        "task_options": settings.task_options,
        "num_episodes": len(jobs),
        "success_rate": float(np.mean([r["success"] for r in results])) if results else 0.0,
        "outcomes": outcome_counts(settings.task, results),
        "stuck_at_end": sum(r["stuck"] for r in results),
        "episodes": results,
        "seeds": [r["seed"] for r in results],
        "timing_ms_per_cycle": {
            k: 1e3 * total[k] / cycles for k in ("render", "policy", "geometry")
        },
        "timing_ms_per_step": {k: 1e3 * total[k] / steps for k in ("control", "sim")},
        "wall_s": time.perf_counter() - t0,
        "control": asdict(settings.control),
    }
