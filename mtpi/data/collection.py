"""Filling an episode store: seeded episodes recorded with retries by a pool of workers.

``collect(cfg)`` fills the store at ``cfg.out`` up to ``cfg.num_episodes``, resuming where an
earlier run stopped, optionally with worker processes (spawned, so no OpenGL context crosses a
fork). Episode ``i`` of embodiment ``e`` uses ``episode_seed(cfg.seed, e, i, attempt)``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from filelock import FileLock

from mtpi.core import schema
from mtpi.core.errors import UserError
from mtpi.core.parallel import run_jobs
from mtpi.core.seeds import episode_seed
from mtpi.data.config import CollectConfig
from mtpi.data.gaps import SHORT_GAP_FRAMES, gap_counts
from mtpi.data.recorder import Recorder


class _CollectWorker:
    """Records episode ``index`` with retries and writes it; one per process."""

    def __init__(self, task, embodiment, record, out):
        from mtpi.data.store import EpisodeStore

        self.recorder = Recorder(task, embodiment, record)
        self.store = EpisodeStore.create_or_open(out, task.name, embodiment.name)

    def __call__(self, job: tuple[int, int, int]) -> dict:
        index, seed, max_retries = job
        rec = self.recorder
        t0 = time.perf_counter()
        for attempt in range(max_retries + 1):
            ep = rec.record(episode_seed(seed, rec.emb.name, index, attempt), index=index)
            if ep is not None:
                ep.attrs.attempts = attempt + 1
                self.store.write_episode(index, ep)
                return _stats(index, ep, attempt, time.perf_counter() - t0)
        return {
            "index": index,
            "ok": False,
            "failures": max_retries + 1,
            "seconds": time.perf_counter() - t0,
        }

    def close(self) -> None:
        self.recorder.close()


def _stats(index: int, ep: schema.Episode, failures: int, seconds: float) -> dict:
    contact = ep.arrays["truth/contact"]
    agree = [float(np.mean(ep.arrays[f"views/{v}/grasp"] == contact)) for v in ep.attrs.views]
    return {
        "index": index,
        "ok": True,
        "failures": failures,
        "frames": ep.attrs.length,
        "agreement": float(np.mean(agree)),
        "seconds": seconds,
    }


def visibility(store) -> dict:
    """Over every episode of ``store``, the share of frames whose 5 keypoints are all in both
    views: ``all_framed`` by the exact projections (the cameras' framing), ``all_visible`` by
    the stored ones (tracked: also the tracker's drops); and the gaps of the stored tracks
    (``mtpi.data.gaps.gap_counts``: short, long, at an end)."""
    from mtpi.geometry.camera import in_image

    visible, framed, frames = 0, 0, 0
    gaps = {"short": 0, "long": 0, "edge": 0}
    for ep in store.episode_indices():
        attrs = store.read_attrs(ep)
        kps, inside = [], []
        for v in attrs.views:
            kps.append(np.asarray(store.read_array(ep, f"views/{v}/keypoints")))
            exact = np.asarray(store.read_array(ep, f"truth/views/{v}/keypoints"))
            cam = attrs.cameras[v]
            inside.append(in_image(exact, cam["width"], cam["height"]).all(-1))
        visible += int(np.logical_and.reduce([np.isfinite(k).all(axis=(1, 2)) for k in kps]).sum())
        framed += int(np.logical_and.reduce(inside).sum())
        frames += len(kps[0])
        for k in kps:
            gaps = {n: gaps[n] + c for n, c in gap_counts(k).items()}
    if not frames:
        return {"all_framed": None, "all_visible": None, "gaps": gaps}
    return {"all_framed": framed / frames, "all_visible": visible / frames, "gaps": gaps}


def collect(cfg: CollectConfig) -> dict:
    """Fill the store at ``cfg.out`` up to ``cfg.num_episodes`` episodes; returns a summary.
    Holds ``{out}.lock`` meanwhile: a second process filling the same store waits, then finds
    the episodes there (and no process reads a store while this one writes it)."""
    if cfg.out is None:
        raise UserError("out= is required: the episode store path, e.g. out=data/lift_robot")
    from mtpi.data.store import refuse_a_file

    out = Path(cfg.out)
    refuse_a_file(out)  # before the lock file is written beside it
    out.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(f"{out}.lock"):
        return _fill(cfg)


def _fill(cfg: CollectConfig) -> dict:
    from mtpi.data.store import EpisodeStore

    task, embodiment, seed, workers = cfg.task, cfg.embodiment, cfg.seed, cfg.workers
    store = EpisodeStore.create_or_open(cfg.out, task.name, embodiment.name)
    have = set(store.episode_indices())
    todo = [i for i in range(cfg.num_episodes) if i not in have]
    jobs = [(i, seed, cfg.max_retries) for i in todo]
    t0 = time.perf_counter()
    results = run_jobs(
        _CollectWorker,
        (task, embodiment, cfg.record, cfg.out),
        jobs,
        workers,
        f"collect {task.name}/{embodiment.name}",
        cfg.progress,
    )
    wall = time.perf_counter() - t0
    ok = [r for r in results if r["ok"]]
    failures = sum(r["failures"] for r in results)
    frames = sum(r["frames"] for r in ok)
    return {
        "task": task.name,
        "embodiment": embodiment.name,
        "requested": cfg.num_episodes,
        "already_present": len(have),
        "collected": len(ok),
        "failed_episodes": [r["index"] for r in results if not r["ok"]],
        "in_store": len(have) + len(ok),
        "retries": failures,
        "attempts": len(ok) + failures,
        "demo_success_rate": len(ok) / max(len(ok) + failures, 1),
        "mean_length_frames": frames / max(len(ok), 1),
        "frames_per_s": frames / wall if wall > 0 else 0.0,
        "grasp_label_agreement": float(np.mean([r["agreement"] for r in ok])) if ok else None,
        "wall_s": wall,
        "workers": workers,
        "visibility": visibility(store),
    }


def format_summary(s: dict) -> str:
    """One line: what was collected, retries, frame rate, grasp-label agreement, then the
    store's keypoint visibility and gaps."""
    if s["attempts"] == 0:
        line = (
            f"{s['task']}/{s['embodiment']}: {s['in_store']} episodes in store, nothing to collect"
        )
    else:
        agree = s["grasp_label_agreement"]
        line = (
            f"{s['task']}/{s['embodiment']}: {s['collected']} collected now, {s['in_store']} in "
            f"store (requested {s['requested']}); retries {s['retries']} "
            f"(demonstrator success {100 * s['demo_success_rate']:.0f}%); "
            f"mean length {s['mean_length_frames']:.1f} frames; {s['frames_per_s']:.1f} frames/s; "
            f"grasp-label agreement {'n/a' if agree is None else f'{100 * agree:.1f}%'}"
        )
    vis = s.get("visibility") or {}
    if vis.get("all_visible") is None:
        return line
    g = vis["gaps"]
    return (
        f"{line}\n  keypoints: all 5 in both views in {100 * vis['all_framed']:.1f}% of frames "
        f"(framing), {100 * vis['all_visible']:.1f}% as tracked; "
        f"gaps (per keypoint and view) of <= {SHORT_GAP_FRAMES} frames {g['short']}, longer "
        f"{g['long']}, at an episode's start or end {g['edge']}"
    )
