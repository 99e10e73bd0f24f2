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

Any folder of runs (a sweep, dated ``multirun/`` folders, a single run), from its records:

    python -m mtpi.analysis.sweep multirun/oracle_noise/DATE --rows task,direction --cols policy.noise_px
    python -m mtpi.analysis.sweep multirun/quickstart_ablations/DATE --rows loss --cols retarget \
        --metrics val/robot/track_px,val/domain_probe_acc

``load_episodes`` gives one row per evaluated episode with its run's config-group choices and
overrides as columns (``task``, ``policy.noise_px``, ...) and the episode's ``task_info`` (the
drawer's ``direction``), its plan ``cycles`` and seconds per stage (``sim_s``, ``render_s``,
``policy_s``, ...); ``load_runs`` one row per training run with its metrics.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from mtpi.analysis.stats import (
    cell_estimate,
    mcnemar,
    paired_difference,
    seed_test,
    wilson_interval,
)
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.core.overrides import override_dict
from mtpi.core.provenance import chip_class
from mtpi.core.records import find_records, read_record
from mtpi.policies.registry import declared_spec
from mtpi.sim.tasks import task_names, task_spec
from mtpi.training.loggers import read_metrics


def method_label(target: str | None) -> str | None:
    """A policy's name in tables (its spec's ``label``: ``MT-π``, ``DP``, ...); a class outside
    the registry (a record of someone else's policy) by its class name, without importing it."""
    if not target:
        return None
    try:
        return declared_spec(target).label
    except UserError:
        return target.rpartition(".")[2]


def _value(text: str):
    """An override's value as a number where it is one (``5`` -> 5, ``0.5`` -> 0.5)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def override_values(items: list[str]) -> dict:
    """A record's overrides as ``{key: value}``, numbers as numbers (so tables sort 5 before 10)."""
    return {key: _value(value) for key, value in override_dict(items).items()}


def _median_samples_per_s(metrics_jsonl: Path) -> float | None:
    if not metrics_jsonl.exists():
        return None
    values = [
        r["train/samples_per_s"] for r in read_metrics(metrics_jsonl) if "train/samples_per_s" in r
    ]
    return float(np.median(values)) if values else None


def training_segments(metrics_jsonl: Path) -> list[float]:
    """Seconds of each process that trained the run: ``metrics.jsonl``'s ``time_s`` starts at 0
    in every process, so a resumed run has one segment per start (each its last ``time_s``).
    A results.json's ``wall_s`` counts its own process only; these add up all of them."""
    if not metrics_jsonl.exists():
        return []
    segments, last = [], None
    for row in read_metrics(metrics_jsonl):
        t = row.get("time_s")
        if t is None:
            continue
        if last is None or t < last:
            segments.append(0.0)
        segments[-1], last = t, t
    return segments


def _read_yaml(path: Path):
    """A Hydra job file (``.hydra/*.yaml``) parsed by libyaml where PyYAML has it: the pure
    Python parser made most of a sweep's loading time (the files are a few hundred lines)."""
    return yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def _identity(job: Path) -> tuple[dict, dict, dict | None]:
    """A job's row as far as any job has one (its overrides, config-group choices, method and
    status), its composed config and its record (None: not written yet)."""
    overrides = _read_yaml(job / ".hydra" / "overrides.yaml") or []
    hydra_cfg = _read_yaml(job / ".hydra" / "hydra.yaml")
    choices = hydra_cfg["hydra"]["runtime"]["choices"]
    job_cfg = hydra_cfg["hydra"]["job"]
    row: dict = {"job": str(job), "entry": job_cfg.get("name"), "sweep": job_cfg.get("config_name")}
    row.update(override_values(overrides))
    row["overridden"] = ",".join(row)[len("job,entry,sweep,") :]
    row.update({k: v for k, v in choices.items() if v is not None and not k.startswith("hydra")})
    res = read_record(job / "results.json")
    composed = _read_yaml(job / ".hydra" / "config.yaml") or {}
    target = ((composed.get("policy") or {}).get("_target_")) or (res or {}).get("policy")
    row["method"] = method_label(target)  # a checkpoint's policy: in results.json (mtpi.eval)
    row["status"] = res.get("status", "incomplete") if res else "incomplete"
    row["error"] = (res or {}).get("error") or (res or {}).get("reason")
    row["log"] = ((res or {}).get("scheduler") or {}).get("log")  # a cluster job's stdout file
    return row, composed, res


def _evaluation(job: Path, res: dict) -> dict:
    """The evaluation record of a finished job: mtpi.run's ``eval/``, mtpi.eval's own."""
    evaluation = read_record(job / res["eval_results"]) if res["kind"] == "run" else res
    if "episodes" not in evaluation["metrics"]:
        raise UserError(
            f"{job} is a training job (no closed-loop episodes in its results.json): sweep "
            "tables read the jobs of mtpi.run and mtpi.eval"
        )
    return evaluation


def _model_coordinates(row: dict, res: dict) -> None:
    """An mtpi.eval job's seed and demo counts, from its checkpoint, where no override set them
    (the coordinates an mtpi.run job has as overrides)."""
    trained = res["trained"] if res["kind"] == "eval" else {}
    if row.get("seed") is None and trained.get("seed") is not None:
        row["seed"] = trained["seed"]
    for key in ("robot_demos", "human_demos"):
        if trained.get(key) is not None and row.get(f"data.{key}") is None:
            row[f"data.{key}"] = trained[key]
            row["overridden"] = ",".join(filter(None, (row["overridden"], f"data.{key}")))


def _human_demos(row: dict, composed: dict) -> None:
    """How the job's human demos were made (from its composed config; a field the config lacks
    is the behaviour from before it existed); nothing for a model trained without them."""
    human = ((composed.get("collect") or {}).get("human") or {}).get("embodiment") or {}
    if row.get("data.human_demos") == 0:  # how human demos are made says nothing of a model
        for key in [k for k in row if "collect.human" in k]:  # trained without them (its style)
            row[key] = None
        return
    if not human:
        return
    task = row.get("task")
    if task not in task_names() or not task_spec(task).prehensile:  # no grasp: labels anyway?
        rule = (human.get("grasp_label") or {}).get("prehensile_only", False)
        row["human_grasp_labels"] = "tasks that grasp" if rule else "every task"
    style = human.get("style") or {}  # where the hand's demos start
    at_rest = style.get("start_at_robot_rest", False)
    row["human_start"] = "the gripper's rest" if at_rest else "the hand's entry"
    row["human_follow_tau"] = f"{style.get('follow_tau', 0.0):g} s"


def _success(episodes: list[dict]) -> dict:
    """``successes``, ``episodes``, ``success_rate`` and its Wilson interval."""
    k, n = sum(bool(e["success"]) for e in episodes), len(episodes)
    lo, hi = wilson_interval(k, n)
    return {"successes": k, "episodes": n, "success_rate": k / n, "ci_low": lo, "ci_high": hi}


def _costs(res: dict, evaluation: dict) -> dict:
    """Per-cycle times of the evaluation, wall and CPU seconds of an mtpi.run job's stages."""
    timing = evaluation["metrics"].get("timing_ms_per_cycle", {})
    run = res["kind"] == "run"
    wall, core = (res["wall_s"], res["core_s"]) if run else ({}, {})
    return {
        "policy_ms": timing.get("policy"),
        "render_ms": timing.get("render"),
        "wall_train_s": wall.get("train"),
        "wall_eval_s": wall.get("eval"),
        "wall_total_s": wall.get("total"),
        "core_total_s": sum(core.values()) if core else None,  # every stage and its workers
        "torch_threads": res["train"].get("torch_threads") if run else None,
    }


def _provenance(res: dict, evaluation: dict) -> dict:
    """Where and from what code the job ran: mtpi.run's training, or mtpi.eval's machine."""
    where = res["train"] if res["kind"] == "run" else res["machine"]
    codes = [res["train"]["code"], evaluation["code"]] if res["kind"] == "run" else [res["code"]]
    dirty = [(c or {}).get("dirty") for c in codes]  # None: not recorded
    return {
        "cpu_capability": where["cpu_capability"],
        "cpu_model": chip_class(where["cpu"]),  # with its class: AVX-512 or not
        "torch_version": where["torch_version"],
        "eval_commit": (evaluation["code"] or {}).get("commit"),
        # uncommitted code in the training or the evaluation
        "dirty": True if True in dirty else (False if False in dirty else None),
        "protocol": (evaluation["protocol"] or {}).get("name"),  # None: exploratory
    }


def _training_log(job: Path) -> dict:
    """The median training throughput, and how many processes trained the job (2+: resumed;
    its ``wall_s`` counts the last one only) for how long, from its ``metrics.jsonl``."""
    log = job / "train" / "metrics.jsonl"
    segments = training_segments(log)
    return {
        "samples_per_s": _median_samples_per_s(log),
        "train_starts": len(segments),
        "train_log_s": sum(segments) if segments else None,
    }


def scene_column(embodiment: str, key: str, value: str = "") -> str:
    """A job row's column of how many training demos drew scene option ``key=value``:
    ``human_direction_left``; without ``value``, the prefix of every value's column."""
    return f"{embodiment}_{key}_{value}"


def _training_scenes(row: dict, res: dict) -> None:
    """How many of an mtpi.run job's training demos had each drawn scene option, per
    embodiment (``training.pipeline.scene_counts``): ``human_direction_left`` = 47."""
    if res["kind"] != "run":  # an mtpi.eval job: its checkpoint's demos are not in its record
        return
    for embodiment, info in res["train"]["data"].items():
        for key, counts in (info.get("scenes") or {}).items():
            for value, n in counts.items():
                row[scene_column(embodiment, key, value)] = n


def _job_row(job: Path) -> tuple[dict, dict | None]:
    """One job folder (``mtpi.run`` or ``mtpi.eval``) as a row, and its evaluation record
    (None: the job did not finish)."""
    row, composed, res = _identity(job)
    if row["status"] != "ok":
        return row, None
    evaluation = _evaluation(job, res)
    metrics = evaluation["metrics"]
    row["split"], row["task_revision"] = metrics["split"], metrics["task_revision"]
    _model_coordinates(row, res)
    _human_demos(row, composed)
    row.update(_success(metrics["episodes"]))
    row.update({m: v for m, v in res["metrics"].items() if m.startswith("val/")})
    row.update(_costs(res, evaluation))
    row.update(_provenance(res, evaluation))
    row.update(_training_log(job))
    _training_scenes(row, res)
    return row, evaluation


def load_job(job: Path) -> dict:
    """One job folder (``mtpi.run`` or ``mtpi.eval``) as a row, whatever became of it."""
    return _job_row(job)[0]


FACT_UNITS = ("_cm", "_deg")  # the outcome trackers' facts name their unit (mtpi.sim.outcomes)


def outcome_facts(episode: dict) -> dict:
    """An evaluated episode's numeric facts with a unit in their name (``max_tilt_deg``,
    ``first_close_z_cm``, serve's ``item_to_plate_cm``)."""
    return {
        k: v
        for k, v in episode.items()
        if k.endswith(FACT_UNITS) and isinstance(v, int | float) and not isinstance(v, bool)
    }


def load_job_episodes(job: Path) -> list[dict]:
    """A row per test episode of a finished job (``successes`` 0/1, ``episodes`` 1, its
    ``task_info`` such as the drawer's ``direction``, its ``outcome`` and the facts it was
    decided from, ``outcome_facts``); one row otherwise."""
    row, evaluation = _job_row(job)
    if evaluation is None:
        return [row]
    return [
        {
            **row,
            **e.get("task_info", {}),
            **e.get("perturbation", {}),  # what a perturbed test scene drew (perturb=...)
            "episode": e["index"],
            "outcome": e.get("outcome"),
            "cycles": e.get("cycles"),  # plans made
            **outcome_facts(e),  # max_tilt_deg, item_to_plate_cm, ...
            **{
                f"{stage}_s": s for stage, s in e.get("seconds", {}).items()
            },  # sim_s, render_s, ...
            "successes": int(e["success"]),
            "episodes": 1,
            "success_rate": float(e["success"]),
        }
        for e in evaluation["metrics"]["episodes"]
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
    rows = [r for j in jobs for r in load_job_episodes(j)] if episodes else map(load_job, jobs)
    frame = pd.DataFrame(list(rows))
    _check_one_revision_per_task(frame, root)
    return frame


def _check_one_revision_per_task(frame: pd.DataFrame, root) -> None:
    """Jobs of one task on two revisions of its scene or demonstrator do not make one table."""
    if "task_revision" not in frame or "task" not in frame:
        return
    seen = frame.dropna(subset=["task_revision"]).groupby("task")["task_revision"].unique()
    mixed = {task: sorted(int(r) for r in revs) for task, revs in seen.items() if len(revs) > 1}
    if mixed:
        task, revs = next(iter(mixed.items()))
        raise UserError(
            f"{root} mixes revisions {revs} of the {task} scene (TaskSpec.revision); "
            "archive each revision's jobs into a record of their own"
        )


def variant(row) -> str:
    """A cell's method with its data: ``MT-π (H+R)`` with human demos, ``MT-π (R)`` without,
    the robot-only baselines by name."""
    if row["method"] != "MT-π" or "data.human_demos" not in row:
        return row["method"]
    return f"{row['method']} ({'H+R' if row['data.human_demos'] else 'R'})"


def model_ids(frame: pd.DataFrame, seed: str = "seed") -> pd.Series:
    """Which trained model each row is: its training ``seed``, else its ``checkpoint`` (an
    evaluation job of a given checkpoint), else its job folder."""
    ids = frame[seed] if seed in frame else pd.Series(pd.NA, index=frame.index, dtype=object)
    for fallback in ("checkpoint", "job"):
        if fallback in frame:
            ids = ids.astype(object).where(ids.notna(), frame[fallback])
    return ids


def cell_summary(df: pd.DataFrame, cell: list[str], seed: str = "seed") -> pd.DataFrame:
    """Per cell (the ``cell`` columns), seed-aware (``mtpi.analysis.stats``): ``success_rate``
    the mean over training seeds of the per-seed rates and ``ci_low`` / ``ci_high`` its 95%
    interval (two-level bootstrap; one seed: the Wilson interval of its scenes, ``seeds`` 1);
    the episodes of its finished jobs (``successes``, ``episodes``), ``seed_std`` (sample std of
    the per-seed rates; NaN with one seed) and the jobs not finished (``failed``,
    ``incomplete``). Takes job rows or episode rows. Skipped jobs (a robot-only method in a
    human > 0 column) make no cell."""
    df = df[df["status"] != "skipped"]
    ok = df[df["status"] == "ok"]
    rows = []
    for key, group in df.groupby(cell, dropna=False, sort=True):
        done = ok.loc[ok.index.intersection(group.index)]
        k, n = int(done["successes"].sum()), int(done["episodes"].sum())
        counts = done.groupby(model_ids(done, seed))[["successes", "episodes"]].sum()
        outcomes = {  # a seed's scenes as 0/1 (order does not matter for a rate)
            s: np.r_[np.ones(int(c.successes)), np.zeros(int(c.episodes - c.successes))]
            for s, c in counts.iterrows()
        }
        est = cell_estimate(outcomes) if n else None
        per_seed = counts["successes"] / counts["episodes"]
        rows.append(
            {
                **dict(zip(cell, key if isinstance(key, tuple) else (key,), strict=True)),
                "successes": k,
                "episodes": n,
                "success_rate": est.value if est else np.nan,
                "ci_low": est.low if est else np.nan,
                "ci_high": est.high if est else np.nan,
                "seeds": len(per_seed),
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
    (``load_sweep(..., episodes=True)``) are paired by ``episode`` and training ``seed`` (a pair
    is one model on one scene; ``checkpoint`` too where evaluated checkpoints are the jobs)
    within each ``group`` (default ``method``). Per group and setting: ``seeds``, ``pairs``,
    ``lost`` (success at ``base``, failure here), ``gained``, ``change`` (points: the mean over
    seeds of the per-seed difference) with its 95% interval ``change_low`` / ``change_high``
    (two-level bootstrap over seeds and paired scenes, ``mtpi.analysis.stats``),
    ``interval_excludes_0``; the seed-level test (``stats.seed_test``, a model as the unit):
    ``per_seed`` (each model's difference, points), ``seed_p`` (the t-test over them, NaN with
    one), ``sign_flip_p``, ``agree`` (models in the mean's direction), ``established``
    (``seed_p`` < 0.05); and, with one seed only, ``p``: the exact McNemar test (a p-value
    within one model pair says nothing about another seed; NaN with several)."""
    group = ["method"] if group is None else group
    ok = episodes[episodes["status"] == "ok"]
    model = [c for c in ("seed", "checkpoint") if c in ok]
    rows = []
    for key, g in ok.groupby(group, sort=True, dropna=False):  # a missing coordinate is one
        success = g.pivot_table(
            index=[*model, "episode"], columns=factor, values="successes", aggfunc="first"
        )
        if base not in success:
            continue
        for setting in [c for c in success.columns if c != base]:
            # by name, not success[[base, setting]]: a boolean factor's pair reads as a mask
            both = pd.DataFrame({"base": success[base], "here": success[setting]})
            both = both.dropna().astype(bool)
            by_model = {m: p for m, p in both.groupby(level=model)} if model else {0: both}
            a = {m: p["base"].to_numpy() for m, p in by_model.items()}
            b = {m: p["here"].to_numpy() for m, p in by_model.items()}
            lost, gained, p = mcnemar(both["base"].to_numpy(), both["here"].to_numpy())
            est = paired_difference(a, b) if len(both) else None
            seed = seed_test([100 * (b[m].mean() - a[m].mean()) for m in a]) if len(both) else None
            rows.append(
                {
                    **dict(zip(group, key if isinstance(key, tuple) else (key,), strict=True)),
                    factor: setting,
                    "seeds": len(by_model),
                    "pairs": len(both),
                    "lost": lost,
                    "gained": gained,
                    "change": 100 * est.value if est else np.nan,
                    "change_low": 100 * est.low if est else np.nan,
                    "change_high": 100 * est.high if est else np.nan,
                    "interval_excludes_0": bool(est and est.excludes_zero),
                    "per_seed": seed.per_seed if seed else (),
                    "seed_p": seed.p if seed else np.nan,
                    "sign_flip_p": seed.sign_flip_p if seed else np.nan,
                    "agree": seed.agree if seed else 0,
                    "established": bool(seed and seed.established()),
                    "verdict": seed.wording() if seed else "",
                    "p": p if len(by_model) == 1 else np.nan,
                }
            )
    return pd.DataFrame(rows)


def setting_labels(ok: pd.DataFrame, keys: list[str]) -> tuple[pd.Series, pd.Series, list[str]]:
    """Each episode row's setting: ``MT-π (H+R, 100 human[, style matched, ...])`` for MT-π with
    human demos, naming the ``keys`` only those jobs set (how their human demos were made, e.g.
    the demonstrator's style); ``variant`` otherwise (``MT-π (R)``, ``DP``, ``ACT``). Returns
    the labels, which rows are H+R, and the other ``keys`` (shared coordinates, e.g. the robot
    demos or the drawer's direction)."""
    human = "data.human_demos"
    is_hr = (ok["method"] == "MT-π") & (ok[human].fillna(0) > 0)
    where = [k for k in keys if k != human and k in ok]
    own = [k for k in where if ok.loc[~is_hr, k].isna().all() and ok.loc[is_hr, k].notna().any()]

    def hr_setting(row) -> str:
        extra = "".join(f", {k.rsplit('.', 1)[-1]} {row[k]}" for k in own if pd.notna(row[k]))
        return f"MT-π (H+R, {int(row[human])} human{extra})"

    labels = [
        hr_setting(r) if hr else variant(r) for hr, (_, r) in zip(is_hr, ok.iterrows(), strict=True)
    ]
    return pd.Series(labels, index=ok.index), is_hr, [k for k in where if k not in own]


def human_video_gain(episodes: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """MT-π with human demos (H+R) against each method without them, at the same coordinates
    (``keys`` other than the human-demo count, e.g. the robot-demo count or the drawer's
    direction): ``change`` = H+R minus the other, points, paired by (training seed, scene) on
    the seeds both have, with its two-level bootstrap interval and the seed-level test
    (``paired_change``). Empty when the sweep has no H+R job."""
    # different models by design: paired by training seed and scene, never by checkpoint
    ok = episodes[episodes["status"] == "ok"].drop(columns="checkpoint", errors="ignore")
    if ok.empty or "data.human_demos" not in ok:
        return pd.DataFrame()
    ok["setting"], is_hr, where = setting_labels(ok, keys)
    rows = []
    for hr in sorted(ok.loc[is_hr, "setting"].unique()):
        others = ok[~is_hr]
        both = pd.concat([ok[ok["setting"] == hr], others]).assign(_g=0)
        table = paired_change(both, "setting", hr, group=["_g", *where])
        if table.empty:
            continue
        for c in ("change", "change_low", "change_high"):
            table[c] = 0.0 - table[c]  # H+R minus the other (0.0 - : no "-0")
        table["per_seed"] = [tuple(0.0 - d for d in ds) for ds in table["per_seed"]]
        table = table.rename(columns={"change_low": "change_high", "change_high": "change_low"})
        rows.append(
            table.drop(columns="_g").assign(**{"H+R": hr}).rename(columns={"setting": "against"})
        )
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def format_rate(row) -> str:
    """``62% [48, 74] (31/50, 1 seed)``, or ``-`` for a cell without a finished job."""
    if not row["episodes"]:
        return "-"
    seeds = row.get("seeds", 1)
    return (
        f"{100 * row['success_rate']:.0f}% [{100 * row['ci_low']:.0f}, {100 * row['ci_high']:.0f}]"
        f" ({row['successes']}/{row['episodes']}, {seeds} seed{'s' if seeds != 1 else ''})"
    )


# ---- tables of any folder of runs (not only a sweep's job folders) ---------------------------
def load_episodes(root: str | Path) -> pd.DataFrame:
    """One row per episode of every evaluation ``results.json`` below ``root`` (its scene's seed
    ``scene_seed``; ``seed`` is the run's training seed where it was overridden)."""
    rows = []
    for path, res in find_records(root, "eval"):
        metrics = res.get("metrics") or {}
        base = {
            "run": str(path.parent),
            "status": res.get("status"),
            **res.get("choices", {}),  # every config group's option, overridden or default
            **override_values(res.get("overrides", [])),
        }
        base.setdefault("task", metrics.get("task"))
        for ep in metrics.get("episodes", []):
            rows.append(
                {
                    **base,
                    **ep.get("task_info", {}),
                    **{k: ep[k] for k in ("index", "success", "length_steps")},
                    "scene_seed": ep["seed"],  # the training ``seed`` stays the run's
                    **{k: ep[k] for k in ("outcome", "stuck") if k in ep},
                }
            )
    if not rows:
        raise FileNotFoundError(f"no evaluation results.json with episodes below {root}")
    return pd.DataFrame(rows)


def _cell(s: pd.Series) -> str:
    k, n = int(s.sum()), len(s)
    lo, hi = wilson_interval(k, n)
    return f"{100 * k / n:.0f}% [{100 * lo:.0f}, {100 * hi:.0f}] ({k}/{n})"


def success_table(df: pd.DataFrame, rows: list[str], cols: list[str]) -> pd.DataFrame:
    """Success rate, its 95% Wilson interval and the episode count per cell, e.g.
    rows=[task, direction], cols=[noise]: ``94% [84, 98] (47/50)``."""
    return df.groupby(rows + cols)["success"].apply(_cell).unstack(cols)


def load_runs(root: str | Path) -> pd.DataFrame:
    """One row per training run below ``root`` (each ``results.json`` written by the training
    pipeline, also inside ``mtpi.run``'s ``train/``): its choices and overrides as columns, then
    every metric (``val/robot/track_px``, ``val/domain_probe_acc``, ...), ``domain_probe_init``
    and the number of alarms."""
    rows = []
    for path, res in find_records(root, "train"):
        if "diagnostics" not in res:  # not finished (or from before diagnostics existed)
            continue
        metrics, diag = res.get("metrics") or {}, res["diagnostics"]
        rows.append(
            {
                "run": str(path.parent),
                **res.get("choices", {}),
                **override_values(res.get("overrides", [])),
                **{k: v for k, v in metrics.items() if isinstance(v, int | float)},
                "domain_probe_init": diag.get("domain_probe_init"),
                "alarms": len(diag.get("alarms", [])),
            }
        )
    return pd.DataFrame(rows)


def outcome_table(df: pd.DataFrame, rows: list[str]) -> pd.DataFrame:
    """Episodes per outcome (columns, the failure stages and ``success``) for each row group;
    a row key missing in some rows (a factor some cells lack, a number elsewhere) reads ``-``."""
    if "outcome" not in df.columns:
        raise KeyError("these results have no per-episode outcome (evaluated before outcomes)")
    return pd.crosstab([df[r].fillna("-") for r in rows], df["outcome"])


def metrics_table(df: pd.DataFrame, rows: list[str], cols: list[str], metrics: list[str]):
    """Mean of each metric per cell (over seeds / repeated runs), one column block per metric."""
    missing = [m for m in metrics if m not in df.columns]
    if missing:
        raise KeyError(f"no runs report {', '.join(missing)}; known: {', '.join(df.columns)}")
    return df.groupby(rows + cols)[metrics].mean().unstack(cols).round(3)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("root", help="a folder of runs (results.json records below it)")
    p.add_argument("--rows", default="task", help="columns for the rows, comma-separated")
    p.add_argument("--cols", default="policy.noise_px", help="columns for the columns")
    p.add_argument(
        "--metrics", default="", help="training metrics to tabulate too, comma-separated"
    )
    a = p.parse_args(argv)
    with bad_input_exits(KeyError):
        df = load_episodes(a.root)
        missing = [c for c in a.cols.split(",") if c not in df.columns]
        if missing:
            raise UserError(f"no column {missing} in these runs; known: {', '.join(df.columns)}")
    rows = [r for r in a.rows.split(",") if r in df.columns]
    df = df.fillna({r: "-" for r in rows})
    print("closed-loop success [95% Wilson interval] (successes/episodes)")
    print(success_table(df, rows, a.cols.split(",")).to_string())
    if "outcome" in df.columns:
        print()
        print("episodes per outcome")
        print(outcome_table(df, rows + a.cols.split(",")).to_string())
    if a.metrics:
        runs = load_runs(a.root).fillna({r: "-" for r in rows})
        print()
        print(metrics_table(runs, rows, a.cols.split(","), a.metrics.split(",")).to_string())


if __name__ == "__main__":
    main()
