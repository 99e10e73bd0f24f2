"""Recording one demonstration: run a scripted demonstrator in a task, render, label, return it.

``Recorder.record(seed)`` runs one seeded attempt and returns an ``Episode`` (or ``None`` when
the demonstrator failed). Robot episodes store exact projected keypoints, the wrist view and the
robot state; human episodes store tracked hand joints and grasp labels from the hand mask.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mtpi.core import schema
from mtpi.data.config import EmbodimentConfig, RecordConfig
from mtpi.data.grasp_label import grasp_labels, labels_grasps, mask_distance
from mtpi.geometry.camera import in_image, project
from mtpi.geometry.rotations import matrix_to_quat_xyzw
from mtpi.sim.config import TaskConfig
from mtpi.sim.tasks import task_spec
from mtpi.sim.tracker import TrackerConfig, track


@dataclasses.dataclass
class _Frames:
    """What an attempt stores per frame: ``per_frame`` (keypoints, contact, grip, the hand's
    joints or the robot's state), ``rgb`` per camera and the object-mask distances per view."""

    per_frame: dict[str, list]
    rgb: dict[str, list]
    dist: dict[str, list]

    @classmethod
    def of(cls, views: list[str], wrist: bool) -> _Frames:
        from mtpi.sim.cameras import WRIST_CAMERA

        return cls(
            {k: [] for k in ("kp3d", "joints3d", "contact", "grip", "robot")},
            {v: [] for v in views + ([WRIST_CAMERA] if wrist else [])},
            {v: [] for v in views},
        )


class Recorder:
    """Owns one environment and renderer; records seeded episodes of one task and embodiment."""

    def __init__(self, task: TaskConfig, embodiment: EmbodimentConfig, record: RecordConfig):
        from mtpi.sim.rendering import FastRenderer
        from mtpi.sim.tasks import make_env

        self.task, self.emb, self.rec = task, embodiment, record
        self.labels_grasps = labels_grasps(task.name, embodiment.grasp_label)
        self.env = make_env(task.name, embodiment.name, task_options=task.options(0))
        cam = record.camera
        self.renderer = FastRenderer(self.env.mj_model, cam.width, cam.height, shadows=cam.shadows)
        self.specs = {c.name: c for c in self.env.camera_specs}
        self.views = list(self.specs)
        self.human = embodiment.name == "human"
        self.palm_anchor = self.human and embodiment.hand_anchor == "palm"
        self.store_wrist = cam.wrist and not self.human

    def close(self) -> None:
        self.renderer.close()
        self.env.close()

    def _place_cameras(self, rng: np.random.Generator) -> None:
        from mtpi.geometry.camera import look_at
        from mtpi.sim.cameras import jitter_look_at, set_camera_pose

        cam = self.rec.camera
        for name, spec in self.specs.items():
            if self.human and cam.viewpoint_jitter:
                T = jitter_look_at(spec, rng, cam.eye_jitter_m, cam.target_jitter_m)
            else:
                T = look_at(np.array(spec.eye), np.array(spec.target))
            set_camera_pose(self.env.mj_model, name, T)

    def record(self, seed: int, on_frame=None, index: int = 0) -> schema.Episode | None:
        """One attempt from scene ``seed`` of episode ``index`` (whose task options it takes:
        ``direction=alternate``); ``None`` if the demonstrator did not succeed.

        ``on_frame(env, renderer)``, if given, is called at every stored frame (for checks).
        """
        expert, cams = self._start(seed, index)
        frames = _Frames.of(self.views, self.store_wrist)
        if not self._demonstrate(expert, frames, on_frame) or not self.env._check_success():
            return None
        P = {v: (np.asarray(c.K), np.asarray(c.cam_to_world)) for v, c in cams.items()}
        return self._episode(seed, cams, P, frames.per_frame, frames.rgb, frames.dist)

    def _start(self, seed: int, index: int) -> tuple:
        """Place the cameras and reset the scene of ``seed`` with episode ``index``'s task
        options; ``(expert, cameras)``: the seeded demonstrator and each view's calibration."""
        import mujoco

        from mtpi.sim.cameras import camera_params
        from mtpi.sim.experts import ScriptedExpert

        env, cam = self.env, self.rec.camera
        self._place_cameras(np.random.default_rng([seed, 3]))
        env.task_options = self.task.options(index)
        env.reset(seed=seed)
        mujoco.mj_forward(env.mj_model, env.mj_data)
        expert = ScriptedExpert(env, np.random.default_rng([seed, 1]), self.emb.style)
        cams = {
            v: camera_params(env.mj_model, env.mj_data, v, cam.width, cam.height)
            for v in self.views
        }
        return expert, cams

    def _demonstrate(self, expert, frames: _Frames, on_frame) -> bool:
        """Step the demonstrator, storing every ``frame_skip``-th step, until it is done and
        ``hold_frames`` more are stored (True) or the task's steps are spent (False)."""
        env, step, hold = self.env, 0, 0
        while True:
            stored = step % self.rec.frame_skip == 0
            if stored:
                self._store(expert, frames)
                if on_frame is not None:
                    on_frame(env, self.renderer)
                if expert.done:
                    hold += 1
                    if hold > self.rec.hold_frames:
                        return True
            if step >= self.task.max_steps:
                return False
            out = expert.act(env)
            action = out if out is not None else np.zeros(env.action_dim)
            if stored and not self.human:
                frames.per_frame["robot"][-1]["action"] = action.copy()
            env.step(action)
            step += 1

    def _store(self, expert, frames: _Frames) -> None:
        """One stored frame: the images, the keypoints, contact and grip, and the hand's joints
        and object-mask distances (human) or the robot's state (robot)."""
        env = self.env
        for v in frames.rgb:
            frames.rgb[v].append(self.renderer.rgb(env.mj_data, v))
        kp3d = env.keypoints_3d()
        if self.palm_anchor:
            kp3d[0] = env.hand.palm_anchor_3d(env.mj_data)
        frames.per_frame["kp3d"].append(kp3d)
        frames.per_frame["contact"].append(env.in_contact())
        frames.per_frame["grip"].append(expert.grip_closed)
        if not self.human:
            frames.per_frame["robot"].append(self._robot_state())
            return
        frames.per_frame["joints3d"].append(env.hand_joints_3d())
        for v in self.views:
            if self.labels_grasps:  # the object mask serves the grasp labels only
                seg = self.renderer.segmentation(env.mj_data, v)
                frames.dist[v].append(mask_distance(np.isin(seg, env.object_geoms)))

    def _robot_state(self) -> dict:
        env = self.env
        robot = env.robots[0]
        sid = robot.eef_site_id["right"]
        return {
            "eef_pos": env.mj_data.site_xpos[sid].copy(),
            "eef_quat": matrix_to_quat_xyzw(env.mj_data.site_xmat[sid].reshape(3, 3)),
            "joint_pos": env.joint_pos(),
            "gripper_qpos": env.gripper_qpos(),
            "action": np.zeros(env.action_dim),
        }

    def _episode(self, seed, cams, P, frames, rgb, dist) -> schema.Episode:
        T = len(frames["kp3d"])
        cam = self.rec.camera
        arrays: dict[str, np.ndarray] = {}
        kp3d = np.asarray(frames["kp3d"], dtype=np.float32)
        contact = np.asarray(frames["contact"], dtype=np.uint8)
        arrays["truth/keypoints_3d"] = kp3d
        arrays["truth/contact"] = contact
        tracker_rng = np.random.default_rng([seed, 2])
        if self.human:
            j3d = np.asarray(frames["joints3d"], dtype=np.float32)
            arrays["truth/hand_joints_3d"] = j3d
        subset = list(schema.DEFAULT_HAND_SUBSET)
        if self.palm_anchor:  # tracked as a 22nd joint, the anchor in place of the wrist
            j3d = np.concatenate([j3d, kp3d[:, :1]], axis=1)
            subset[0] = schema.NUM_HAND_JOINTS
        for v in self.views:
            K, T_cw = P[v]
            pts = j3d if self.human else kp3d
            uv, _ = project(pts.astype(np.float64), K, T_cw)
            exact = uv.astype(np.float32)
            if self.human:
                tracked = track(
                    exact, cam.width, cam.height, self.emb.tracker or TrackerConfig(), tracker_rng
                )
                hand = tracked[:, : schema.NUM_HAND_JOINTS]  # without a palm anchor's column
                arrays[f"views/{v}/hand_joints"] = hand
                kp = tracked[:, subset]
                arrays[f"truth/views/{v}/keypoints"] = exact[:, subset]
                grasp = (
                    grasp_labels(hand, np.asarray(dist[v]), self.emb.grasp_label)
                    if self.labels_grasps
                    else np.zeros(len(hand), dtype=np.uint8)  # a push: no grasp to label
                )
            else:
                kp = exact.copy()
                kp[~in_image(kp, cam.width, cam.height)] = np.nan
                arrays[f"truth/views/{v}/keypoints"] = exact
                grasp = np.asarray(frames["grip"], dtype=np.uint8)
            arrays[f"views/{v}/rgb"] = np.asarray(rgb[v], dtype=np.uint8)
            arrays[f"views/{v}/keypoints"] = kp.astype(np.float32)
            arrays[f"views/{v}/grasp"] = grasp
            arrays[f"views/{v}/visible"] = np.isfinite(kp).all(-1).astype(np.uint8)
        if self.store_wrist:
            from mtpi.sim.cameras import WRIST_CAMERA

            arrays[f"views/{schema.WRIST_VIEW}/rgb"] = np.asarray(rgb[WRIST_CAMERA], dtype=np.uint8)
        if not self.human:
            for key in ("eef_pos", "eef_quat", "joint_pos", "gripper_qpos", "action"):
                name = "actions" if key == "action" else key
                arrays[f"robot/{name}"] = np.asarray(
                    [f[key] for f in frames["robot"]], dtype=np.float32
                )
        attrs = schema.EpisodeAttrs(
            task=self.task.name,
            embodiment=self.emb.name,
            seed=int(seed),
            success=True,
            length=T,
            fps=float(self.env.control_freq / self.rec.frame_skip),
            cameras={v: c.__dict__ for v, c in cams.items()},
            views=list(self.views),
            hand_subset=subset,
            task_info=dict(self.env.episode_info),
            style=dataclasses.asdict(self.emb.style),
            revision=task_spec(self.task.name).revision,
        )
        return schema.Episode(attrs=attrs, arrays=arrays)
