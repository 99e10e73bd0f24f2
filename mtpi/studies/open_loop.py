"""Open-loop track error of trained models on demos they did not train on, by phase of the
episode: e.g. robot demos of the drawer pushed left, the motion only the human demos show. It
asks the generalization experiment's question before closed loop does: on robot images, do the
predicted tracks follow the human-only motion, and where along the episode do they leave it?

    python -m mtpi.collect task=drawer task.direction=left embodiment=robot num_episodes=20 \\
        seed=1000 out=data/probe/drawer_robot_left
    python -m mtpi.studies.open_loop multirun/demo_style_mini \\
        --store data/probe/drawer_robot_left --store data/probe/drawer_robot_right \\
        --out analysis/results/open_loop_drawer

Per job (a folder with ``train/checkpoints``, or a sweep of them; ``sweep`` names the folder
given) and store, over every window of every view: ``track_px`` the mean point error over the H
predicted steps (px of the training images), the same by fifth of the episode (``phase_1`` .. ``phase_5``: approach .. retreat),
``no_motion_px`` (predicting no motion, for reference), ``heading`` the share of windows whose
predicted mean displacement at step H points within 90 degrees of the true one (windows whose
true one is at least ``MIN_MOTION_PX``), and ``grasp_acc``. ``--kept``: every checkpoint kept along
training (``trainer.keep_every``) too, a row per training ``step``. ``--out`` keeps the table and its
provenance as a record (``results.json``, kind ``open_loop``) and the table as ``table.md``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError

PHASES = 5  # fifths of an episode
MIN_MOTION_PX = 2.0  # a window moving less has no heading to agree with


def checkpoints(root: str | Path, kept: bool = False) -> list[Path]:
    """The training checkpoints below ``root`` (a job folder or a sweep), sorted; with
    ``kept``, also those kept along training (``trainer.keep_every``: step_NNNNNN)."""
    from mtpi.core.checkpoint import FILE_NAME, KEPT_GLOB

    found = sorted(Path(root).rglob(f"checkpoints/{FILE_NAME}"))
    if kept:
        found = sorted([*found, *Path(root).rglob(KEPT_GLOB)])
    if not found:
        raise UserError(f"no checkpoint (checkpoints/{FILE_NAME}) below {root}")
    return found


def job_name(checkpoint: Path, root: Path) -> str:
    """The job folder's name relative to the sweep (``train/checkpoints/...`` dropped)."""
    job = checkpoint.parent.parent
    if job.name == "train":
        job = job.parent
    rel = job.relative_to(root) if job != root else Path(job.name)
    return str(rel)


def window_errors(policy, dataset, seed: int = 0) -> pd.DataFrame:
    """One row per window of ``dataset`` (a ``WindowDataset``): ``episode``, ``progress`` (the
    window's frame / the last frame, 0..1), ``err_px`` / ``still_px`` (mean over its unmasked
    future points of the predicted / no-motion error), ``heading_ok`` (NaN where the true
    displacement at step H is under ``MIN_MOTION_PX``) and ``grasp_ok`` (share of its H steps)."""
    from mtpi.training.validation import predict_windows

    idx = np.arange(len(dataset))
    p = predict_windows(policy, dataset, idx.tolist(), seed=seed)
    future, mask, now = p["future"], p["future_mask"], p["keypoints"]
    n = mask.sum(axis=(1, 2))
    d = np.where(mask, np.linalg.norm(p["tracks"] - future, axis=-1), 0.0).sum(axis=(1, 2))
    d0 = np.where(mask, np.linalg.norm(now[:, None] - future, axis=-1), 0.0).sum(axis=(1, 2))
    last = mask[:, -1].all(axis=-1)
    true_move = (future[:, -1] - now).mean(axis=1)  # (N, 2) mean over keypoints
    pred_move = (p["tracks"][:, -1] - now).mean(axis=1)
    moving = last & (np.linalg.norm(true_move, axis=-1) >= MIN_MOTION_PX)
    agree = (true_move * pred_move).sum(-1) > 0
    seq, t = dataset.index.T
    return pd.DataFrame(
        {
            "episode": dataset.seq_episode[seq],
            "progress": t / np.maximum(dataset.seq_len[seq] - 1, 1),
            "err_px": d / np.maximum(n, 1),
            "still_px": d0 / np.maximum(n, 1),
            "heading_ok": np.where(moving, agree.astype(float), np.nan),
            "grasp_ok": ((p["grasp"] > 0.5) == (p["true_grasp"] > 0.5)).mean(axis=1),
        }
    )[n > 0]


def summarise(windows: pd.DataFrame) -> dict:
    """The row of the table for one model and store (module doc)."""
    phase = np.minimum((windows["progress"] * PHASES).astype(int), PHASES - 1)
    row = {
        "track_px": windows["err_px"].mean(),
        **{f"phase_{i + 1}": windows["err_px"][phase == i].mean() for i in range(PHASES)},
        "no_motion_px": windows["still_px"].mean(),
        "heading": windows["heading_ok"].mean(),
        "grasp_acc": windows["grasp_ok"].mean(),
        "windows": len(windows),
        "episodes": windows["episode"].nunique(),
    }
    return {k: float(v) if k not in ("windows", "episodes") else int(v) for k, v in row.items()}


def store_windows(
    store_path: str | Path, ckpt_info: dict, checkpoint: Path, cache: dict | None = None
):
    """The store's windows as the checkpoint was trained on them (horizon, image size, mask,
    gap filling), after checking the store's task and revision are the checkpoint's; ``cache``
    keeps each store's windows per cut, so checkpoints trained alike share one load."""
    from mtpi.data.store import EpisodeStore, StoreError
    from mtpi.data.windows import WindowDataset

    try:
        store = EpisodeStore.open(store_path)
    except StoreError as e:
        raise UserError(str(e)) from e
    if store.task != ckpt_info["task"]:
        raise UserError(
            f"{store_path} holds task {store.task!r}, checkpoint {checkpoint} was trained on "
            f"{ckpt_info['task']!r}"
        )
    episodes = store.episode_indices()
    if not episodes:
        raise UserError(f"{store_path} holds no episodes: collect some first")
    trained, recorded = ckpt_info.get("revision") or 1, store.read_attrs(episodes[0]).revision
    if trained != recorded:
        raise UserError(
            f"{store_path} was recorded on revision {recorded} of the {store.task} scene, "
            f"checkpoint {checkpoint} trained on revision {trained}: collect it again"
        )
    data = ckpt_info["config"]["data"]
    cut = dict(
        horizon=data["horizon"],
        image_size=data["image_size"],
        mask_embodiment=data.get("mask_embodiment", False),
        fill_gaps=data.get("fill_gaps", 0),
    )
    cache = {} if cache is None else cache
    key = (str(store_path), *cut.values())
    if key not in cache:
        cache[key] = WindowDataset(store, episodes, **cut)
    return cache[key]


def store_summary(path: str | Path) -> dict:
    """What a record says of a store it measured on: its path, task, embodiment, episodes and
    the scene's revision and drawer direction(s) of its episodes."""
    from mtpi.data.store import EpisodeStore

    store = EpisodeStore.open(path)
    attrs = [store.read_attrs(e) for e in store.episode_indices()]
    return {
        "path": str(path),
        "task": store.task,
        "embodiment": store.embodiment,
        "episodes": len(attrs),
        "revision": sorted({a.revision for a in attrs}),
        "directions": sorted(
            {a.task_info["direction"] for a in attrs if "direction" in a.task_info}
        ),
        "styles": sorted({a.style.get("name", "not recorded") for a in attrs}),
    }


def open_loop_table(
    roots: list[str], stores: list[str], seed: int = 0, kept: bool = False
) -> pd.DataFrame:
    """One row per (checkpoint below ``roots``, store): the module doc's columns, and the
    checkpoint's training ``step`` (``kept``: every checkpoint kept along training too)."""
    import torch

    from mtpi.core.checkpoint import read_checkpoint_info
    from mtpi.policies.learned import load_policy

    rows, windows = [], {}
    for root in roots:
        for ckpt in checkpoints(root, kept):
            info = read_checkpoint_info(ckpt)
            policy = load_policy(str(ckpt))
            if policy.spec.predicts != "tracks":
                continue  # an action policy has no tracks to compare
            data = info["config"]["data"]
            for store in stores:
                with torch.no_grad():
                    w = window_errors(policy, store_windows(store, info, ckpt, windows), seed)
                rows.append(
                    {
                        "sweep": Path(root).name,
                        "job": job_name(ckpt, Path(root)),
                        "step": (info.get("train_state") or {}).get("step"),
                        "store": Path(store).name,
                        "seed": info["config"].get("seed"),
                        "human_demos": data.get("human_demos"),
                        **summarise(w),
                    }
                )
    if not rows:
        raise UserError(f"no track-predicting checkpoint below {', '.join(roots)}")
    return pd.DataFrame(rows)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("runs", nargs="+", help="job folders or sweeps holding train/checkpoints")
    p.add_argument("--store", action="append", required=True, help="an episode store (repeat)")
    p.add_argument("--seed", type=int, default=0, help="the policies' sampling seed")
    p.add_argument("--kept", action="store_true", help="also every checkpoint kept along training")
    p.add_argument("--out", help="a folder to keep the table in (results.json)")
    a = p.parse_args(argv)
    from mtpi.analysis.report import markdown_table, write_generated

    with bad_input_exits():
        table = open_loop_table(a.runs, a.store, a.seed, a.kept)
    print(markdown_table(table.round(3)))
    if a.out:
        from mtpi.core.provenance import code_version
        from mtpi.core.records import write_record

        record = {
            "status": "ok",
            "metrics": {"rows": table.to_dict(orient="records")},
            "runs": a.runs,
            "stores": [store_summary(s) for s in a.store],
            "seed": a.seed,
            "kept": a.kept,
            "code": code_version(),
            "overrides": [],
            "choices": {},
        }
        path = write_record(a.out, "open_loop", record)
        body = markdown_table(table.round(3))
        write_generated(path.parent / "table.md", "mtpi.studies.open_loop", argv, body)
        print(f"kept in {path} and table.md beside it")


if __name__ == "__main__":
    main()
