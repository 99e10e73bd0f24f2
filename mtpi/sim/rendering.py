"""Offscreen rendering of just the stored views, with cheap settings.

Uses ``mujoco.Renderer`` directly instead of robosuite's camera observations, so frames are
rendered only when stored, without 4x MSAA and reflections. Images come out top-down.
"""

from __future__ import annotations

import functools
import importlib.util

import mujoco
import numpy as np


@functools.cache
def _load_triton_before_gl() -> None:
    """Load triton's library (installed beside CUDA builds of torch) before the first GL context:
    it and Mesa's software EGL each bring their own LLVM, and triton loaded after an EGL context
    exists crashes the process (a segfault when torch later imports it, e.g. through diffusers),
    while the other order works. Nothing happens where triton is absent."""
    if importlib.util.find_spec("triton") is not None:
        importlib.import_module("triton._C.libtriton")


class FastRenderer:
    """Renders RGB (H, W, 3) uint8 and segmentation (H, W) int32 geom ids (-1 = background)."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, shadows: bool = True):
        model.vis.quality.offsamples = 0
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self.model = model
        _load_triton_before_gl()
        self._rgb = mujoco.Renderer(model, height=height, width=width)
        self._seg = None
        for r in (self._rgb,):
            r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
            r.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = 0
            r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(shadows)
        self.width, self.height = width, height
        # robosuite keeps collision meshes in geom group 0: render only visual groups 1-2, no sites
        self.option = mujoco.MjvOption()
        self.option.geomgroup[:] = [0, 1, 1, 0, 0, 0]
        self.option.sitegroup[:] = 0

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        self._rgb.update_scene(data, camera=camera, scene_option=self.option)
        return self._rgb.render()

    def segmentation(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Geom id per pixel (H, W) int32, -1 for background."""
        if self._seg is None:
            self._seg = mujoco.Renderer(self.model, height=self.height, width=self.width)
            self._seg.enable_segmentation_rendering()
        self._seg.update_scene(data, camera=camera, scene_option=self.option)
        seg = self._seg.render()
        ids = seg[..., 0].astype(np.int32)
        ids[seg[..., 1] != mujoco.mjtObj.mjOBJ_GEOM] = -1
        return ids

    def close(self) -> None:
        for r in (self._rgb, self._seg):
            if r is not None:
                r.close()
