"""A sweep folder as one pandas DataFrame: a row per job, whatever became of it.

    df = load_sweep("multirun/heatmap_mini")
    cells = cell_summary(df, ["method", "data.robot_demos", "data.human_demos"])

A job is a folder with ``.hydra/overrides.yaml`` (written by Hydra when the job starts), so a
job that was killed, or is still running, is a row too (``status`` ``incomplete``). Columns:
``job`` (folder), ``overridden`` (its override keys, comma-separated), ``status`` (``ok``,
``failed``, ``skipped``, ``incomplete``), ``error``, every override of the job
(``data.robot_demos``, ``seed``, ...; numbers as numbers), every config group's choice
(``policy``, ``loss``, ``experiment``, ...), ``method`` (the policy's ``label``, e.g. ``MT-π``,
``DP``), ``successes``, ``episodes``, ``success_rate``, ``ci_low`` / ``ci_high`` (its 95% Wilson
interval), validation metrics (``val/robot/track_px``, ...), wall times (``wall_train_s``,
``wall_eval_s``), the training's ``torch_threads``, per-cycle times (``policy_ms``,
``render_ms``) and the median training throughput (``samples_per_s``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from mtpi.analysis.results import wilson_interval


def method_label(target: str | None) -> str | None:
    """A policy class's name in tables (its ``label``: ``MT-π``, ``DP``, ...)."""
    if not target:
        return None
    from hydra.utils import get_class

    cls = get_class(target)
    return getattr(cls, "label", cls.__name__)


def _value(text: str):
    """An override's value as a number where it is one (``5`` -> 5, ``0.5`` -> 0.5)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def _read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def _median_samples_per_s(metrics_jsonl: Path) -> float | None:
    if not metrics_jsonl.exists():
        return None
    values = []
    for line in metrics_jsonl.read_text().splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:  # a line cut by a kill
            continue
        if "train/samples_per_s" in row:
            values.append(row["train/samples_per_s"])
    return float(np.median(values)) if values else None


def load_job(job: Path, episodes: bool = False) -> dict | list[dict]:
    """One job folder (``mtpi.run`` or ``mtpi.eval``) as a row; with ``episodes``, a row per
    test episode of a finished job (``successes`` 0/1, ``episodes`` 1, its ``task_info`` such
    as the drawer's ``direction`` and its ``outcome``)."""
    overrides = yaml.safe_load((job / ".hydra" / "overrides.yaml").read_text()) or []
    hydra_cfg = yaml.safe_load((job / ".hydra" / "hydra.yaml").read_text())
    choices = hydra_cfg["hydra"]["runtime"]["choices"]
    row: dict = {"job": str(job)}
    for item in overrides:
        key, _, value = item.lstrip("+~").partition("=")
        row[key] = _value(value)
    row["overridden"] = ",".join(row)[len("job,") :]
    row.update({k: v for k, v in choices.items() if v is not None and not k.startswith("hydra")})
    res = _read_json(job / "results.json")
    composed = yaml.safe_load((job / ".hydra" / "config.yaml").read_text()) or {}
    target = ((composed.get("policy") or {}).get("_target_")) or (res or {}).get("policy")
    row["method"] = method_label(target)  # a checkpoint's policy: in results.json (mtpi.eval)
    row["status"] = res.get("status", "incomplete") if res else "incomplete"
    row["error"] = (res or {}).get("error") or (res or {}).get("reason")
    if row["status"] != "ok":
        return [row] if episodes else row
    evaluation = _read_json(job / res["eval_results"]) if "eval_results" in res else res
    metrics = evaluation["metrics"]
    k = sum(bool(e["success"]) for e in metrics["episodes"])
    n = len(metrics["episodes"])
    lo, hi = wilson_interval(k, n)
    row.update(successes=k, episodes=n, success_rate=k / n, ci_low=lo, ci_high=hi)
    row.update({m: v for m, v in res["metrics"].items() if m.startswith("val/")})
    timing = metrics.get("timing_ms_per_cycle", {})
    row.update(policy_ms=timing.get("policy"), render_ms=timing.get("render"))
    wall = res.get("wall_s", {})
    row.update(wall_train_s=wall.get("train"), wall_eval_s=wall.get("eval"))
    row["torch_threads"] = res.get("train", {}).get("torch_threads")
    row["cpu_capability"] = res.get("train", {}).get("cpu_capability")
    row["eval_commit"] = (evaluation.get("code") or {}).get("commit")  # None: before it was kept
    row["samples_per_s"] = _median_samples_per_s(job / "train" / "metrics.jsonl")
    if not episodes:
        return row
    return [
        {
            **row,
            **e.get("task_info", {}),
            **e.get("perturbation", {}),  # what a perturbed test scene drew (perturb=...)
            "episode": e["index"],
            "outcome": e.get("outcome"),
            "successes": int(e["success"]),
            "episodes": 1,
            "success_rate": float(e["success"]),
        }
        for e in metrics["episodes"]
    ]


def job_folders(root: str | Path) -> list[Path]:
    """The Hydra job folders below ``root`` (each has ``.hydra/overrides.yaml``), sorted."""
    return sorted(p.parent.parent for p in Path(root).rglob(".hydra/overrides.yaml"))


def load_sweep(root: str | Path, episodes: bool = False) -> pd.DataFrame:
    """Every job below ``root`` (a sweep folder, or a folder of sweeps), one row each; with
    ``episodes``, one row per test episode (e.g. to split the drawer's two directions), a
    row per job that did not finish. ``cell_summary`` takes either."""
    jobs = job_folders(root)
    if not jobs:
        raise FileNotFoundError(f"no Hydra job (.hydra/overrides.yaml) below {root}")
    if not episodes:
        return pd.DataFrame([load_job(j) for j in jobs])
    return pd.DataFrame([r for j in jobs for r in load_job(j, episodes=True)])


def variant(row) -> str:
    """A cell's method with its data: ``MT-π (H+R)`` with human demos, ``MT-π (R)`` without,
    the robot-only baselines by name."""
    if row["method"] != "MT-π" or "data.human_demos" not in row:
        return row["method"]
    return f"{row['method']} ({'H+R' if row['data.human_demos'] else 'R'})"


def cell_summary(df: pd.DataFrame, cell: list[str], seed: str = "seed") -> pd.DataFrame:
    """Per cell (the ``cell`` columns): the episodes of its finished jobs pooled (``successes``,
    ``episodes``, ``success_rate`` and its Wilson ``ci_low`` / ``ci_high``), the spread across
    training seeds (``seeds``, ``seed_mean``, ``seed_std``: mean and sample std of the per-seed
    rates; std NaN with one seed) and the jobs not finished (``failed``, ``incomplete``).
    Skipped jobs (a robot-only method in a human > 0 column) make no cell."""
    df = df[df["status"] != "skipped"]
    ok = df[df["status"] == "ok"]
    rows = []
    for key, group in df.groupby(cell, dropna=False, sort=True):
        done = ok.loc[ok.index.intersection(group.index)]
        k, n = int(done["successes"].sum()), int(done["episodes"].sum())
        lo, hi = wilson_interval(k, n) if n else (np.nan, np.nan)
        by_seed = done.groupby(seed) if seed in done else done.groupby(lambda _: 0)
        per_seed = by_seed["successes"].sum() / by_seed["episodes"].sum()
        rows.append(
            {
                **dict(zip(cell, key if isinstance(key, tuple) else (key,), strict=True)),
                "successes": k,
                "episodes": n,
                "success_rate": k / n if n else np.nan,
                "ci_low": lo,
                "ci_high": hi,
                "seeds": len(per_seed),
                "seed_mean": per_seed.mean() if len(per_seed) else np.nan,
                "seed_std": per_seed.std(ddof=1) if len(per_seed) > 1 else np.nan,
                "failed": int((group["status"] == "failed").sum()),
                "incomplete": int((group["status"] == "incomplete").sum()),
            }
        )
    return pd.DataFrame(rows)


def paired_change(
    episodes: pd.DataFrame, factor: str, base, group: list[str] | None = None
) -> pd.DataFrame:
    """Each setting of ``factor`` against ``base`` on the same test scenes. Episode rows
    (``load_sweep(..., episodes=True)``) are paired by ``episode`` (and ``seed`` /
    ``checkpoint``: a pair is one model on one scene) within each ``group`` (default
    ``method``). Per group and setting: ``pairs``, ``lost`` (success at ``base``, failure
    here), ``gained``, ``change`` (success-rate difference, points) and ``p``, the exact McNemar
    test (two-sided binomial on the discordant pairs): it sees changes that two overlapping
    Wilson intervals hide."""
    from scipy.stats import binomtest

    group = ["method"] if group is None else group
    ok = episodes[episodes["status"] == "ok"]
    pair = ["episode"] + [c for c in ("seed", "checkpoint") if c in ok]  # the same model too
    rows = []
    for key, g in ok.groupby(group, sort=True):
        success = g.pivot_table(index=pair, columns=factor, values="successes", aggfunc="first")
        if base not in success:
            continue
        for setting in [c for c in success.columns if c != base]:
            both = success[[base, setting]].dropna().astype(bool)
            lost = int((both[base] & ~both[setting]).sum())
            gained = int((~both[base] & both[setting]).sum())
            rows.append(
                {
                    **dict(zip(group, key if isinstance(key, tuple) else (key,), strict=True)),
                    factor: setting,
                    "pairs": len(both),
                    "lost": lost,
                    "gained": gained,
                    "change": 100 * (gained - lost) / len(both) if len(both) else np.nan,
                    "p": binomtest(lost, lost + gained).pvalue if lost + gained else 1.0,
                }
            )
    return pd.DataFrame(rows)


def format_rate(row) -> str:
    """``62% [48, 74] (31/50)``, or ``-`` for a cell without a finished job."""
    if not row["episodes"]:
        return "-"
    return (
        f"{100 * row['success_rate']:.0f}% [{100 * row['ci_low']:.0f}, {100 * row['ci_high']:.0f}]"
        f" ({row['successes']}/{row['episodes']})"
    )
