"""Benchmark: CPU time of the geometry and control part of one evaluation cycle.

    python -m mtpi.bench.control [--repeats 500]

One cycle = ``TrackController.plan`` (triangulate 2 views x (1 + 16) steps x 5 keypoints, gates,
rigid fits, optional smoothing, EE targets) plus ``action_horizon * steps_per_track_step``
calls of ``act``, on tracks of a smooth gripper motion seen by the task's two cameras with
1 px noise. Prints milliseconds per plan, per act and per cycle, smoothing on and off.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mtpi.control import ControlConfig, TrackController
from mtpi.geometry import axis_angle_to_matrix, intrinsics_from_fovy, look_at, project
from mtpi.sim.tasks.spec import DEFAULT_CAMERAS


def _inputs(rng: np.random.Generator, size: int = 128):
    cams = [
        (intrinsics_from_fovy(c.fovy, size, size), look_at(np.array(c.eye), np.array(c.target)))
        for c in DEFAULT_CAMERAS
    ]
    centre = np.array([0.0, 0.0, 0.95])
    kp = centre + np.array(
        [[0, 0, 0.05], [0, -0.03, 0.04], [0, -0.03, 0], [0, 0.03, 0.04], [0, 0.03, 0]]
    )
    s = np.arange(1, 17) / 16
    R = axis_angle_to_matrix(np.outer(0.3 * s, [0.0, 0.0, 1.0]))
    t = centre + np.outer(0.08 * s, [1.0, 0.5, -0.3]) - R @ centre
    fut = kp @ np.swapaxes(R, -1, -2) + t[:, None]

    def views(X):
        return np.stack([project(X, K, T)[0] for K, T in cams])

    tracks = views(fut) + rng.normal(size=(2, 16, 5, 2))
    current = views(kp) + rng.normal(size=(2, 5, 2))
    return cams, tracks, current, centre, np.diag([1.0, -1.0, -1.0])


def measure(cfg: ControlConfig, repeats: int) -> dict:
    cams, tracks, current, ee_pos, ee_R = _inputs(np.random.default_rng(0))
    grasp = np.zeros((2, 16))
    ctrl = TrackController(cfg)
    for _ in range(20):
        ctrl.plan(tracks, grasp, cams, current, ee_pos, ee_R)
    t0 = time.perf_counter()
    for _ in range(repeats):
        ctrl.plan(tracks, grasp, cams, current, ee_pos, ee_R)
    plan = (time.perf_counter() - t0) / repeats
    t0 = time.perf_counter()
    for _ in range(repeats):
        ctrl.act(ee_pos, ee_R)
    act = (time.perf_counter() - t0) / repeats
    steps = cfg.action_horizon * cfg.steps_per_track_step
    return {
        "plan": plan * 1e3,
        "act": act * 1e3,
        "cycle": (plan + steps * act) * 1e3,
        "steps": steps,
    }


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=500)
    a = p.parse_args(argv)
    for name, cfg in (
        ("smoothing on (default)", ControlConfig()),
        ("smoothing off", ControlConfig(smooth_degree=None)),
    ):
        r = measure(cfg, a.repeats)
        print(
            f"{name:24s} plan {r['plan']:.3f} ms  act {r['act']:.4f} ms  "
            f"cycle (plan + {r['steps']} acts) {r['cycle']:.3f} ms"
        )


if __name__ == "__main__":
    main()
