"""The closed-loop evaluator: any policy, on the robot, through the two-view control stack.

Each cycle: render both calibrated views, compute the robot's current keypoints from forward
kinematics and the cameras, ask the policy for tracks per view, turn them into OSC_POSE actions
(``mtpi.control.TrackController``) and execute ``action_horizon`` track steps. Test scenes come
from the seed stream of ``cfg.split`` (``dev`` to choose settings on, ``test`` to report),
disjoint from every training stream and from each other (``mtpi.core.seeds``). With
``perturb`` (``conf/perturb``) each test scene is also changed, from the split's own change
stream (``mtpi.sim.perturb``: cameras moved and re-calibrated, lighting, appearance).

    metrics = evaluate(cfg, policy_factory)   # cfg: an EvalConfig; the policy built per worker
"""

from __future__ import annotations

import time
from collections import deque
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field

import numpy as np

from mtpi.control import ActionController, TrackController
from mtpi.core.parallel import run_jobs
from mtpi.core.seeds import perturb_seed, scene_seed
from mtpi.data.actions import proprio_vector
from mtpi.evaluation.config import EvalConfig
from mtpi.evaluation.video import VideoWriter, plans_picture, tracks_frame
from mtpi.geometry.camera import project
from mtpi.policies.base import EpisodeContext, Observation
from mtpi.sim.outcomes import outcome_counts, outcome_tracker
from mtpi.sim.tasks import task_spec

STAGES = ("render", "policy", "geometry", "control", "sim")


class StageClock:
    """Seconds spent in each of ``STAGES``: ``with clock("render"): ...`` adds the block's."""

    def __init__(self):
        self.seconds = {k: 0.0 for k in STAGES}

    @contextmanager
    def __call__(self, stage: str):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[stage] += time.perf_counter() - t0


@dataclass
class _Episode:
    """An episode under way: what it keeps, its observation history and its counts."""

    outcome: object  # mtpi.sim.outcomes' tracker
    writer: VideoWriter | None
    history: deque  # the earlier observations a plan sees (maxlen: obs_horizon - 1)
    clock: StageClock = field(default_factory=StageClock)
    step: int = 0
    cycles: int = 0
    all_held: int = 0  # plans whose every predicted step the track gates rejected
    success: bool = False
    stopped: bool = False
    trace: list = field(default_factory=list)


# what executes each kind of prediction (``PolicySpec.predicts``); both make the same ``Plan``
PLANNERS = {"tracks": TrackController, "actions": ActionController}


class Evaluator:
    """Owns one robot environment, renderer and policy; runs seeded episodes.

    What is rendered and measured each cycle follows ``policy.spec``: the calibrated views and
    their current keypoints, the wrist camera, proprioception, and ``obs_horizon - 1`` earlier
    observations one stored frame apart (the first observation repeated at an episode's start).
    Tracks are executed by ``TrackController``, action chunks by ``ActionController``.
    """

    def __init__(self, cfg: EvalConfig, policy, video_dir: str | None = None):
        from mtpi.sim.rendering import FastRenderer
        from mtpi.sim.tasks import make_env

        self.cfg, self.policy, self.video_dir = cfg, policy, video_dir  # video: an mp4 per episode
        self.task = cfg.task.name
        self.max_steps = cfg.episode_steps
        w, h = cfg.camera.width, cfg.camera.height
        self.env = make_env(self.task, "robot", task_options=cfg.task.options(0))
        self.renderer = FastRenderer(self.env.mj_model, w, h)
        self.views = [c.name for c in self.env.camera_specs]
        self.env.reset(seed=0)
        self.cameras = self.calibrate()
        self.masker = None  # paints the robot over, as the policy was trained (mask_embodiment)
        if cfg.mask_embodiment:
            from mtpi.data.embodiment_mask import RobotMasker

            self.masker = RobotMasker(self.task, w, h)
        self.perturbation = None
        if cfg.perturb.active:
            from mtpi.sim.perturb import ScenePerturbation

            self.perturbation = ScenePerturbation(self.env, cfg.perturb)
        self.spec = policy.spec
        self.controller = PLANNERS[self.spec.predicts](cfg.control)

    def calibrate(self) -> list:
        """The calibration of the views as they are now (``CameraParams`` per view)."""
        from mtpi.sim.cameras import camera_params

        m, d, c = self.env.mj_model, self.env.mj_data, self.cfg.camera
        return [camera_params(m, d, v, c.width, c.height) for v in self.views]

    def close(self) -> None:
        self.renderer.close()
        if self.masker is not None:
            self.masker.close()
        self.env.close()
        self.policy.close()

    def render_views(self) -> np.ndarray:
        """(V, H, W, 3) uint8 images of the calibrated views (the robot painted over with
        ``mask_embodiment``: FK + the robot model through the calibration, as in training)."""
        d = self.env.mj_data
        images = np.stack([self.renderer.rgb(d, v) for v in self.views])
        if self.masker is not None:
            from mtpi.data.embodiment_mask import paint

            q, g = self.env.joint_pos(), self.env.gripper_qpos()
            masks = np.stack([self.masker.mask(q, g, c) for c in self.cameras])
            images = paint(images, masks)
        return images

    def current_keypoints(self) -> np.ndarray:
        """(V, K, 2) pixels of the robot keypoints in each view (FK + calibrated cameras)."""
        kp = self.env.keypoints_3d()
        return np.stack(
            [project(kp, np.asarray(c.K), np.asarray(c.cam_to_world))[0] for c in self.cameras]
        ).astype(np.float32)

    def observe(self, step: int, views: bool = False) -> Observation:
        """What the policy's spec observes now (``views``: render the views regardless)."""
        from mtpi.sim.cameras import WRIST_CAMERA

        env, wants = self.env, self.spec.observes
        return Observation(
            images=self.render_views() if views or "views" in wants else None,
            keypoints=self.current_keypoints(),  # cheap (FK), and the track controller's input
            cameras=self.cameras,
            step=step,
            wrist=self.renderer.rgb(env.mj_data, WRIST_CAMERA) if "wrist" in wants else None,
            proprio=proprio_vector(*env.eef_pose(), env.gripper_qpos())
            if "proprio" in wants
            else None,
        )

    def run_episode(self, index: int, seed: int, on_plan=None) -> dict:
        """One seeded episode; ``on_plan(images, keypoints, prediction)`` is called at each plan."""
        perturbed = self._start(index, seed)
        ep = _Episode(
            outcome=outcome_tracker(self.task, self.cfg.stop_still_s),
            writer=VideoWriter(self.video_dir, index) if self.video_dir else None,
            history=deque(maxlen=self.spec.obs_horizon - 1),
        )
        views = ep.writer is not None or on_plan is not None  # images each plan, to show
        while ep.step < self.max_steps and not ep.success and not ep.stopped:
            obs, pred = self._plan(ep, views)
            self._keep_plan(ep, obs, pred, on_plan)
            self._execute(ep, pred)
        if ep.writer is not None:
            ep.writer.close()
        return {
            "index": index,
            "seed": int(seed),
            "success": bool(ep.success),
            **ep.outcome.result(self.env, ep.success),
            "length_steps": ep.step,
            "stopped_stuck": ep.stopped,
            "cycles": ep.cycles,
            "plans_all_held": ep.all_held,
            "task_info": dict(self.env.episode_info),
            "perturbation": perturbed,
            "seconds": ep.clock.seconds,
            **({"trace": ep.trace} if self.cfg.trace else {}),
        }

    def _start(self, index: int, seed: int) -> dict:
        """Reset the scene of ``seed`` (changed, with ``perturb``), the policy and the controller;
        returns what the change drew."""
        options = self.cfg.task.options(index)  # direction=alternate: this episode's direction
        self.env.task_options = options
        self.env.reset(seed=seed)
        perturbed = {}
        if self.perturbation is not None:  # the same change for every policy: seeded by the scene
            perturbed = self.perturbation.apply(perturb_seed(self.cfg.seed, self.cfg.split, index))
            self.cameras = self.calibrate()  # the controller knows where the cameras went
        self.policy.reset(EpisodeContext(self.task, seed, dict(options)))
        self.controller.reset()
        return perturbed

    def _plan(self, ep: _Episode, views: bool) -> tuple[Observation, object]:
        """Observe (with ``views``: the images too), predict and plan the prediction."""
        with ep.clock("render"):
            obs = self.observe(ep.step, views=views)
            while len(ep.history) < ep.history.maxlen:  # a start: the first observation repeated
                ep.history.append(obs)
            obs.history = tuple(ep.history)
        with ep.clock("policy"):
            pred = self.policy.predict(obs)
        with ep.clock("geometry"):
            self.controller.plan_prediction(pred, self.cameras, obs.keypoints, *self.env.eef_pose())
        return obs, pred

    def _keep_plan(self, ep: _Episode, obs: Observation, pred, on_plan) -> None:
        """What is kept of a plan: the video's frame, ``on_plan``, the trace, the counts."""
        if ep.writer is not None:
            ep.writer.add(obs.images, obs.keypoints, pred.tracks)
        if on_plan is not None:
            on_plan(obs.images, obs.keypoints, pred)
        if self.cfg.trace:
            ep.trace.append(self._trace_point(ep.step))
        held = self.controller.last_plan.held  # (H,); an action chunk's: all False
        ep.all_held += bool(held.size and held.all())  # no motion: the gates rejected every step
        ep.cycles += 1

    def _execute(self, ep: _Episode, pred) -> None:
        """Step the plan until it is done, the episode's steps are spent, the task succeeds or
        the arm stands still (``stop_still_s``); observe what the next plan needs before it."""
        env, ctrl = self.env, self.controller
        s, n_hist = self.cfg.control.steps_per_track_step, ep.history.maxlen
        while not ctrl.done and ep.step < self.max_steps:
            with ep.clock("control"):
                action = ctrl.act(*env.eef_pose())
            with ep.clock("sim"):
                env.step(action)
            ep.outcome.update(env, action)
            ep.step += 1
            frame = ctrl.step % s == 0
            if ep.writer is not None and frame:
                ep.writer.add(self.render_views(), self.current_keypoints(), pred.tracks)
            if env._check_success():
                ep.success = True
                return
            if ep.outcome.should_stop:
                ep.stopped = True  # the arm, having moved, stood still: ended early
                return
            if frame and n_hist and ctrl.n_steps - ctrl.step <= n_hist * s:
                with ep.clock("render"):  # an earlier observation for the next plan
                    ep.history.append(self.observe(ep.step))

    def _trace_point(self, step: int) -> dict:
        """What the plan just made means to do (``trace=true``), world metres, 4 decimals."""
        plan, (pos, _) = self.controller.last_plan, self.env.eef_pose()
        done = min(self.controller.n_steps, len(plan.ctrl_pos) - 1)  # executed before replanning

        def r(x):
            return [round(float(v), 4) for v in np.asarray(x).ravel()]

        point = {
            "step": step,
            "grip_pos": r(pos),
            "executed_to": r(plan.ctrl_pos[done]),
            "last_target": r(plan.target_pos[-1]),
            "closed": bool(plan.closed[0]),
            # predicted steps whose points the gates all rejected (views disagree, jumps): held
            "held_steps": int(np.sum(plan.held)),
            "out_of_reach": plan.out_of_reach,  # control.max_reach_m: held, not followed
        }
        if self.env.task_object:
            point["object_pos"] = r(self.env.body_pos(self.env.task_object))
        return point


# ---- running many episodes ------------------------------------------------------------
class _EvalWorker:
    def __init__(self, cfg: EvalConfig, policy_factory, video_dir: str | None):
        self.evaluator = Evaluator(cfg, policy_factory(), video_dir)

    def __call__(self, job: tuple[int, int, str | None]) -> dict:
        """Episode ``index`` from scene ``seed``; with ``picture``, also draw its plans there."""
        index, seed, picture = job
        frames = []

        def on_plan(images, keypoints, prediction):
            frames.append(tracks_frame(images, keypoints, prediction.tracks))

        result = self.evaluator.run_episode(index, seed, on_plan if picture else None)
        if picture:
            plans_picture(frames, picture)
        return result

    def close(self) -> None:
        self.evaluator.close()


def evaluate(
    cfg: EvalConfig,
    policy_factory,
    video_dir: str | None = None,
    picture: str | None = None,
) -> dict:
    """Run the test scenes of ``cfg`` (``range(num_episodes)`` or ``episodes``) of its
    ``split``; ``policy_factory()`` builds the policy (per worker). ``picture``: a PNG of the
    policy's plans at successive cycles of the first scene."""
    indices = range(cfg.num_episodes) if cfg.episodes is None else cfg.episodes
    jobs = [
        (i, scene_seed(cfg.seed, cfg.split, i), picture if k == 0 else None)
        for k, i in enumerate(indices)
    ]
    t0 = time.perf_counter()
    results = run_jobs(
        _EvalWorker,
        (cfg, policy_factory, video_dir),
        jobs,
        cfg.workers,
        f"eval {cfg.task.name}",
        cfg.progress,
    )
    results.sort(key=lambda r: r["index"])
    cycles = max(sum(r["cycles"] for r in results), 1)
    steps = max(sum(r["length_steps"] for r in results), 1)
    total = {k: sum(r["seconds"][k] for r in results) for k in STAGES}
    return {
        "task": cfg.task.name,
        "task_options": cfg.task.options(),
        "task_revision": task_spec(cfg.task.name).revision,  # the scene and demonstrator evaluated
        "split": cfg.split,
        "num_episodes": len(jobs),
        "success_rate": float(np.mean([r["success"] for r in results])) if results else 0.0,
        "outcomes": outcome_counts(cfg.task.name, results),
        "stuck_at_end": sum(r["stuck"] for r in results),
        # successes that had stood still for 3 s before (counted from the start)
        "stuck_then_succeeded": sum(
            r["success"] and r["first_stuck_step"] is not None for r in results
        ),
        "stopped_stuck": sum(r["stopped_stuck"] for r in results),  # with stop_still_s
        "episodes": results,
        "seeds": [r["seed"] for r in results],
        "timing_ms_per_cycle": {
            k: 1e3 * total[k] / cycles for k in ("render", "policy", "geometry")
        },
        "timing_ms_per_step": {k: 1e3 * total[k] / steps for k in ("control", "sim")},
        "wall_s": time.perf_counter() - t0,
        "control": asdict(cfg.control),
    }
