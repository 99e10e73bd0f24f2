"""Test-time scene perturbations (robustness): move the two calibrated cameras, change the
lighting, recolour the objects and tint the table, each drawn from a seed.

    perturbation = ScenePerturbation(env, PerturbConfig(camera_eye_m=0.05))
    info = perturbation.apply(seed)      # after env.reset(...); then re-read the calibration

Every ``apply`` starts from the model's parameters as built, so perturbations never accumulate
across episodes. The cameras are moved as fixed look-at cameras (``mtpi.sim.cameras``), so a
controller that re-reads ``camera_params`` knows where they are, as after a re-calibration.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mtpi.sim.cameras import jitter_look_at, set_camera_pose
from mtpi.sim.config import PerturbConfig

_MODEL_FIELDS = (
    "cam_pos",
    "cam_quat",
    "light_diffuse",
    "light_pos",
    "light_dir",
    "geom_rgba",
    "mat_rgba",
)
_SURFACE_BODIES = ("world", "table")  # floor, walls, table: tinted through their materials


class ScenePerturbation:
    """Applies one :class:`PerturbConfig` to ``env`` (an ``MtpiEnv``), episode by episode."""

    def __init__(self, env, cfg: PerturbConfig):
        m = env.mj_model
        self.env, self.cfg = env, cfg
        self._built = {f: getattr(m, f).copy() for f in _MODEL_FIELDS}
        self._headlight = (m.vis.headlight.diffuse.copy(), m.vis.headlight.ambient.copy())
        robot = set(env.robot_geoms.tolist())
        visual = [g for g in range(m.ngeom) if m.geom_group[g] == 1 and g not in robot]
        body = [env._body_name(m.geom_bodyid[g]) for g in visual]
        self.object_geoms = np.array(
            [g for g, b in zip(visual, body, strict=True) if b not in _SURFACE_BODIES], dtype=int
        )
        self.surface_materials = np.unique(
            [m.geom_matid[g] for g, b in zip(visual, body, strict=True) if b in _SURFACE_BODIES]
        )
        self.surface_materials = self.surface_materials[self.surface_materials >= 0]

    def restore(self) -> None:
        m = self.env.mj_model
        for f, v in self._built.items():
            getattr(m, f)[:] = v
        m.vis.headlight.diffuse[:], m.vis.headlight.ambient[:] = self._headlight

    def apply(self, seed: int) -> dict:
        """Perturb the scene as drawn from ``seed`` (one stream per factor, so turning one factor
        on never changes what another draws); returns what was drawn (JSON-able)."""
        m, c = self.env.mj_model, self.cfg
        self.restore()
        info: dict = {}
        if c.camera_eye_m or c.camera_target_m:
            rng = np.random.default_rng([seed, 0])
            for spec in self.env.camera_specs:
                T = jitter_look_at(spec, rng, c.camera_eye_m, c.camera_target_m)
                set_camera_pose(m, spec.name, T)
                info[f"{spec.name}_eye_shift_m"] = float(np.linalg.norm(T[:3, 3] - spec.eye))
        if c.light:
            rng = np.random.default_rng([seed, 1])
            scale = rng.uniform(1 - c.light, 1 + c.light)
            m.light_diffuse[:] = np.clip(self._built["light_diffuse"] * scale, 0, 1)
            m.vis.headlight.diffuse[:] = np.clip(self._headlight[0] * scale, 0, 1)
            m.vis.headlight.ambient[:] = np.clip(self._headlight[1] * scale, 0, 1)
            m.light_pos[:, :2] += rng.uniform(-c.light, c.light, (m.nlight, 2))
            tilt = (
                self._built["light_dir"]
                + np.c_[rng.uniform(-c.light, c.light, (m.nlight, 2)), np.zeros(m.nlight)]
            )
            m.light_dir[:] = tilt / np.linalg.norm(tilt, axis=1, keepdims=True)
            info["light_scale"] = float(scale)
        if c.appearance:
            rng = np.random.default_rng([seed, 2])
            shift = rng.uniform(-c.appearance, c.appearance, (len(self.object_geoms), 3))
            rgb = self._built["geom_rgba"][self.object_geoms, :3] + shift
            m.geom_rgba[self.object_geoms, :3] = np.clip(rgb, 0, 1)
            tint = rng.uniform(1 - c.appearance, 1 + c.appearance, (len(self.surface_materials), 3))
            rgb = self._built["mat_rgba"][self.surface_materials, :3] * tint
            m.mat_rgba[self.surface_materials, :3] = np.clip(rgb, 0, 1)
            info["object_rgb_shift"] = float(np.abs(shift).mean())
        mujoco.mj_forward(m, self.env.mj_data)
        return info
