"""A sweep's figures and summary, from its folder alone.

    python -m mtpi.analysis.report multirun/heatmap_mini [--out DIR]
    python -m mtpi.analysis.report analysis/results/NAME --page docs/results/NAME.md

Writes into ``SWEEP/report`` (or ``--out``): ``jobs.csv`` (a row per job, ``sweep.load_sweep``),
``cells.csv``, ``summary.md`` (the cells with 95% intervals and the seed spread, jobs not
finished and why, timings per method) and ``heatmap.png`` when both the robot and the human
demo counts are swept, else ``success.png`` (bars per swept value and method). ``--page``:
a results page instead, from a committed record (``analysis/results/NAME``): the summary with
its figure beside it (``NAME.png``), which a test regenerates and compares.
"""

from __future__ import annotations

import functools
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from mtpi.analysis.convergence import TAIL, TOL, convergence_table
from mtpi.analysis.cost import cost_markdown
from mtpi.analysis.figures import HUMAN, ROBOT, bars, heatmap, scaling_figure
from mtpi.analysis.human_only import human_only_markdown
from mtpi.analysis.scaling import per_seed_rates, scaling_markdown
from mtpi.analysis.sweep import (
    cell_summary,
    format_rate,
    human_video_gain,
    load_sweep,
    outcome_table,
    paired_change,
)
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.paths import CONF

# seeds (and the checkpoints an evaluation job names: trained models) pool into a cell; the
# method column names the method
NOT_CELL = {"seed", "checkpoint", "experiment", "policy"}
PRESET = "preset"  # a factor's setting in the jobs that do not override it (their preset's)
PAIRED_STATS = ("seeds", "pairs", "lost", "gained", "change", "change_low", "change_high",
                "interval_excludes_0", "per_seed", "seed_p", "sign_flip_p", "agree",
                "established", "verdict", "p")  # fmt: skip
SEED_LEVEL = (
    "*Seed-level*: the per-seed differences and the two-sided t-test over them (df = seeds - 1;"
    " the sign-flip permutation p beside it, never below 0.25 with 3 seeds); **established**"
    " only where that test rejects at 0.05, else how many seeds lie in the mean's direction. The"
    " bootstrap interval says less than it seems to with few seeds: its ends are near the"
    " extreme seeds' values."
)


def seed_level(row, protocol: str | None = None) -> str:
    """A paired change's seed-level cell: ``+40, +36, +38: t p 0.004, sign-flip 0.25,
    **established**`` (``row``: a ``paired_change`` row). In a record of a ``protocol`` the
    claims are decided by its claims section (Holm within each family), so this uncorrected
    test never says established there."""
    values = ", ".join(f"{d:+.0f}" for d in row["per_seed"])
    if row["seeds"] < 2:
        return f"{values}: 1 seed, no seed-level test"
    if not any(row["per_seed"]):
        return f"{values}: no seed differs"
    if row["established"] and protocol:
        verdict = "uncorrected t p < 0.05 (the protocol decides: Holm in its claims)"
    else:
        verdict = "**established**" if row["established"] else row["verdict"]  # stats' wording
    return f"{values}: t p {row['seed_p']:.3f}, sign-flip {row['sign_flip_p']:.2f}, {verdict}"


def protocol_note(protocol: str | None) -> str:
    """What a paired table of a protocol's record does not decide (empty: exploratory)."""
    if not protocol:
        return ""
    return (
        f" These jobs belong to the protocol `{protocol}` (docs/results/protocols/{protocol}.md):"
        " its claims are decided by its own tests, with Holm's correction within each family, so"
        " this table's uncorrected tests call nothing established."
    )


def protocol_of(df: pd.DataFrame) -> str | None:
    """The protocol a record's jobs belong to (None: exploratory)."""
    if "protocol" not in df or df["protocol"].isna().all():
        return None
    return str(df["protocol"].dropna().iloc[0])


def change_cell(row) -> str:
    """``+12 [-4, +28]``: a paired change in points with its bootstrap interval."""
    return f"{row['change']:+.0f} [{row['change_low']:+.0f}, {row['change_high']:+.0f}]"


def swept_keys(df: pd.DataFrame) -> list[str]:
    """The overrides that vary within a method: a cell's coordinates besides its method. A key
    that each method has one value of names no more than the method does; jobs of one method
    and entry point (``mtpi.run``) that set a key and jobs that leave it to their presets
    (``style.follow_tau=0`` beside the matched style's own) are different cells, never pooled:
    not setting it is a setting (it reads ``-``). A key only one entry point has
    (``num_episodes`` of an ``mtpi.eval`` job beside ``mtpi.run`` jobs) is not a coordinate
    by that alone."""
    keys = dict.fromkeys(k for ks in df["overridden"].dropna() for k in ks.split(",") if k)
    by_method = df.groupby("method", dropna=False)
    by_entry = df.groupby(["method", "entry"] if "entry" in df else "method", dropna=False)

    def partly_set(column: pd.Series) -> bool:
        return column.isna().any() and column.notna().any()

    return [
        k
        for k in keys
        if k not in NOT_CELL
        and (by_method[k].nunique().max() > 1 or by_entry[k].agg(partly_set).any())
    ]


def splits(df: pd.DataFrame) -> str:
    """Which test split(s) the finished jobs ran (``test``, ``dev``, or ``dev and test``)."""
    found = sorted(df["split"].dropna().unique()) if "split" in df else []
    return " and ".join(found) if found else "unrecorded-split"


def markdown_table(frame: pd.DataFrame) -> str:
    """A markdown table; a missing value (a human-free model's style) reads ``-``."""
    cols = list(frame.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(map(_cell, row)) + " |" for row in frame.itertuples(False)]
    return "\n".join(lines)


def write_generated(path: Path, module: str, argv, body: str) -> None:
    """Write ``body`` (markdown) to ``path`` (its folder made if missing) under a header naming
    the command that made it: ``python -m MODULE`` with ``argv`` (this process's arguments when
    empty or None)."""
    command = " ".join([f"python -m {module}", *(argv or sys.argv[1:])])
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(f"<!-- generated by {command}; do not edit -->\n\n{body}\n")


def _cell(value) -> str:
    return "-" if np.ndim(value) == 0 and pd.isna(value) else str(value)


def _values(df: pd.DataFrame, column: str) -> str:
    """The distinct values of ``column`` over the finished jobs, ``not recorded`` for missing."""
    ok = df[df["status"] == "ok"]
    if column not in ok:
        return "not recorded"
    found = [str(v) for v in sorted(ok[column].dropna().unique(), key=str)]
    missing = int(ok[column].isna().sum())
    return ", ".join(found + ([f"not recorded ({missing} jobs)"] if missing else [])) or "-"


def revisions(df: pd.DataFrame) -> str:
    """``drawer 2, lift 1``: the revision each task's finished jobs ran (one per task:
    ``load_sweep`` refuses a mix)."""
    ok = df[df["status"] == "ok"]
    if "task_revision" not in ok or "task" not in ok:
        return "not recorded"
    pairs = ok[["task", "task_revision"]].dropna().drop_duplicates().sort_values("task")
    return ", ".join(f"{t} {int(r)}" for t, r in pairs.values) or "-"


def _human_values(df: pd.DataFrame, column: str) -> str:
    """The values of a column of how the jobs' human video was made (``human_grasp_labels``:
    ``tasks that grasp``, or ``every task``, the mask heuristic of a config without the field;
    ``human_start``: ``the gripper's rest``, or ``the hand's entry``, a config without the field;
    ``human_follow_tau``: ``0.16 s``, or ``0 s`` (at once), a config without the field)."""
    ok = df[(df["status"] == "ok") & df[column].notna()]
    return ", ".join(sorted(ok[column].unique())) or "-"


def provenance_markdown(df: pd.DataFrame) -> list[str]:
    """What made the record: the command, the split, the code and the machine."""
    pairs = df[["entry", "sweep"]].dropna().drop_duplicates() if "sweep" in df else []
    commands = [
        f"`python -m mtpi.{entry}`"
        if sweep == entry  # no sweep file: the entry's own config
        else f"`python -m mtpi.{entry} --config-dir sweeps --config-name {sweep}`"
        for entry, sweep in sorted(map(tuple, getattr(pairs, "values", pairs)))
    ]
    return [
        f"- command: {', '.join(commands) or 'not recorded'} (each job's overrides: its "
        "`.hydra/overrides.yaml`)",
        f"- test split: {splits(df)}",
        f"- code (commit of the evaluation): {_values(df, 'eval_commit')}",
        f"- scene and demonstrator revision (`TaskSpec.revision`): {revisions(df)}",
        *(
            f"- {line}: {_human_values(df, column)}"
            for column, line in (
                ("human_grasp_labels", "human grasp labels (`grasp_label.prehensile_only`)"),
                ("human_start", "where the hand's demos start (`style.start_at_robot_rest`)"),
                ("human_follow_tau", "the hand's lag behind its targets (`style.follow_tau`)"),
            )
            if column in df and df[column].notna().any()
        ),
        f"- uncommitted code: {_dirty(df)}",
        f"- protocol: {_values(df, 'protocol') if df.get('protocol') is not None and df['protocol'].notna().any() else 'none (exploratory)'}",
        f"- machine: CPU instruction set {_values(df, 'cpu_capability')}; torch "
        f"{_values(df, 'torch_version')}"
        + (
            f"; chip {_values(df, 'cpu_model')}"
            if "cpu_model" in df and df["cpu_model"].notna().any()
            else ""
        ),
    ]


def _dirty(df: pd.DataFrame) -> str:
    """How many finished jobs trained or evaluated from uncommitted code (``dirty``)."""
    ok = df[df["status"] == "ok"]
    if "dirty" not in ok or ok["dirty"].isna().all():
        return "not recorded"
    dirty = ok[ok["dirty"] == True]  # noqa: E712 (a column of True / False / None)
    if dirty.empty:
        return f"none (0 of {len(ok)} finished jobs)"
    return (
        f"**{len(dirty)} of {len(ok)} finished jobs** trained or evaluated from uncommitted code"
        f" (their commit is where they started, not all that ran): {', '.join(sorted(Path(j).name for j in dirty['job']))}"
    )


def gain_markdown(gain: pd.DataFrame, keys: list[str], protocol: str | None = None) -> list[str]:
    """The H+R-against-the-rest table: points, interval, the seed-level test, scenes only one
    solved."""
    if gain.empty:
        return []
    table = gain[["H+R", "against", *[k for k in keys if k in gain]]].copy()
    rows = [r for _, r in gain.iterrows()]
    table["H+R minus it, points [95% CI]"] = [change_cell(r) for r in rows]
    table["seed-level"] = [seed_level(r, protocol) for r in rows]
    table["paired seeds / scenes"] = [
        f"{s} / {n}" for s, n in gain[["seeds", "pairs"]].itertuples(False)
    ]
    table["solved by H+R only / by it only"] = [
        f"{a} / {b}" for a, b in gain[["lost", "gained"]].itertuples(False)
    ]
    return [
        "",
        "## Human video: MT-π (H+R) against each method without human demos",
        "",
        "Paired on the same (training seed, scene) pairs of the seeds both have; the interval "
        "from the two-level bootstrap. " + SEED_LEVEL + protocol_note(protocol),
        "",
        markdown_table(table),
    ]


@functools.cache
def default_setting(entry: str, key: str, overrides: tuple[str, ...] = ()):
    """What ``key`` is when a job of ``entry`` (``run``, ``eval``) with ``overrides`` (what every
    job of the sweep shares, e.g. ``experiment=quickstart_act``) does not override it: the
    group's default choice (``control`` -> ``topdown``), else the composed value (None if the
    config has no such key)."""
    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf

    from mtpi.config import register

    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        try:
            cfg = compose(entry, return_hydra_config=True, overrides=list(overrides))
        except HydraException:  # a shared override that composes only inside its sweep
            cfg = compose(entry, return_hydra_config=True, overrides=[])
    choices = cfg.hydra.runtime.choices
    for group, choice in choices.items():
        if group == key or group.startswith(key + "@"):
            return choice
    return OmegaConf.select(cfg, key, default=None)


def factor_changes(episodes: pd.DataFrame, keys: list[str]) -> dict[str, pd.DataFrame]:
    """For each swept factor besides the demo counts (``control``, ``perturb``, ``loss``, ...):
    every other setting against the default one on the same (training seed or checkpoint,
    scene) pairs, within each cell of the other coordinates (``paired_change``). A factor whose
    default was not run is left out; one that only some jobs override is paired against the
    others' (``PRESET``) where that pairs anything; the task is no factor (no shared scenes)."""
    ok = episodes[episodes["status"] == "ok"]
    entries = ok["entry"].dropna().unique() if "entry" in ok else []
    overridden = {k for row in ok.get("overridden", pd.Series(dtype=str)).dropna()
                  for k in str(row).split(",") if k}  # fmt: skip
    shared = {  # what every job sets alike: a preset's own default is the base
        k: f"{k}={ok[k].iloc[0]}"
        for k in sorted(overridden)
        if k in ok and ok[k].notna().all() and ok[k].nunique() == 1
    }
    changes = {}
    for factor in keys:
        # demo counts have their own tables; scenes of two tasks or directions are no pairs
        if factor in (ROBOT, HUMAN, "direction", "split", "task") or factor not in ok:
            continue
        others = tuple(o for k, o in shared.items() if k != factor)
        base = default_setting(str(entries[0]), factor, others) if len(entries) == 1 else None
        base = next((v for v in ok[factor].dropna().unique() if str(v) == str(base)), None)
        bases = [(ok, base)] if base is not None else []
        if ok[factor].isna().any():  # set by some jobs only: the others run their preset's value
            bases.append((ok.assign(**{factor: ok[factor].astype(object).fillna(PRESET)}), PRESET))
        group = ["method", *[k for k in keys if k != factor and k in ok]]
        for frame, base in bases:  # the default setting where it ran, else the preset's
            table = paired_change(frame, factor, base, group=group)
            if not table.empty:
                changes[factor] = table.assign(base=base)
                break
    return changes


def factor_markdown(changes: dict[str, pd.DataFrame], protocol: str | None = None) -> list[str]:
    """A table per factor: each setting minus the default, points, with its interval."""
    parts = []
    for factor, table in changes.items():
        base = table["base"].iloc[0]
        keep = [c for c in table.columns if c not in PAIRED_STATS and c != "base"]
        shown = table[keep].copy()
        rows = [r for _, r in table.iterrows()]
        shown[f"minus {factor}={base}, points [95% CI]"] = [change_cell(r) for r in rows]
        shown["seed-level"] = [seed_level(r, protocol) for r in rows]
        shown["paired seeds / scenes"] = [f"{s} / {n}" for s, n in table[["seeds", "pairs"]]
                                          .itertuples(False)]  # fmt: skip
        shown[f"solved at {base} only / here only"] = [
            f"{a} / {b}" for a, b in table[["lost", "gained"]].itertuples(False)
        ]
        shown["McNemar p (1 seed)"] = ["-" if pd.isna(p) else f"{p:.3f}" for p in table["p"]]
        parts += [
            "",
            f"## {factor}: each setting against {factor}={base}",
            "",
            "Paired on the same (trained model, scene) pairs; the interval from the two-level "
            "bootstrap (seeds, then scenes). With one seed the interval counts scenes only: "
            "another training seed may move the difference more (seed variance unknown). "
            "McNemar's exact test only within one seed. " + SEED_LEVEL + protocol_note(protocol),
            "",
            markdown_table(shown),
        ]
    return parts


OFFSET_BANDS_CM = (
    10,
    12,
    14,
    16,
)  # the drawer's door starts 10-16 cm open (sim/tasks/drawer/env.py)


def offset_markdown(episodes: pd.DataFrame, keys: list[str]) -> list[str]:
    """The drawer's outcomes by how far the door starts open: per cell (``keys`` with the
    direction) and band of ``OFFSET_BANDS_CM``, the scenes, successes and each outcome, counted
    over the cell's seeds ([]: no episode records a door offset)."""
    if "door_offset" not in episodes or episodes["door_offset"].isna().all():
        return []
    ep = episodes[episodes["door_offset"].notna()].copy()
    ep["door open, cm"] = pd.cut(
        100 * ep["door_offset"], OFFSET_BANDS_CM, right=False, include_lowest=True
    ).astype(str)
    table = outcome_table(ep, ["method", *keys, "door open, cm"])
    table.insert(0, "scenes", table.sum(axis=1))
    return [
        "",
        "## Outcomes by how far the door starts open",
        "",
        "Test scenes per band of the door's starting offset, counted over each cell's seeds.",
        "",
        markdown_table(table.reset_index()),
    ]


def outcomes_markdown(episodes: pd.DataFrame, keys: list[str]) -> list[str]:
    """Where each cell's episodes end: per cell (``method`` and ``keys``), its scenes counted
    over its seeds by outcome (the task's failure stages, ``sim/tasks/NAME/env.py``), successes
    first, then the outcomes by how often they occur ([]: no episode records an outcome)."""
    if "outcome" not in episodes or episodes["outcome"].isna().all():
        return []
    ep = episodes[episodes["outcome"].notna()]
    table = outcome_table(ep, ["method", *keys])
    order = (
        table.sum()
        .sort_values(ascending=False, kind="stable")
        .index.drop("success", errors="ignore")
    )
    table = table[[c for c in ("success", *order) if c in table]]
    table.insert(0, "scenes", table.sum(axis=1))
    return [
        "",
        "## Outcomes",
        "",
        "How each cell's scenes end, counted over its seeds (the stage a failed episode reached,"
        " as the task's evaluator names it).",
        "",
        markdown_table(table.reset_index()),
    ]


def convergence_markdown(root: Path) -> list[str]:
    """Each training run's validation error over the last ``TAIL`` of training
    (``mtpi.analysis.convergence``); nothing for a folder without training logs (an evaluation sweep of given checkpoints)."""
    try:
        table = convergence_table(root)
    except FileNotFoundError:
        return []
    shown = pd.DataFrame(
        {
            "run": table["run"],
            "metric": table["metric"].str.removeprefix("val/robot/"),
            "steps": table["steps"],
            f"last {TAIL:.0%}: from -> to": [
                f"{a:.3g} -> {b:.3g}"
                for a, b in table[["at_tail_start", "final"]].itertuples(False)
            ],
            "change": [f"{100 * c:+.0f}%" for c in table["tail_change"]],
            "still falling": ["**yes**" if f else "no" for f in table["still_falling"]],
        }
    )
    return [
        "",
        f"## Convergence: validation error over the last {TAIL:.0%} of training",
        "",
        "Robot validation episodes (track error in pixels, or action position error in mm); "
        f"*still falling*: it fell by more than {TOL:.0%} of its final value there, so more "
        "steps would likely change the result.",
        "",
        markdown_table(shown),
    ]


def summary_markdown(root: Path, df: pd.DataFrame, cells: pd.DataFrame, keys: list[str],
                     gain: pd.DataFrame | None = None,
                     changes: dict[str, pd.DataFrame] | None = None,
                     episodes: pd.DataFrame | None = None) -> str:  # fmt: skip
    status, protocol = df["status"].value_counts().to_dict(), protocol_of(df)
    table = cells[["method", *keys]].copy()
    table["success [95% CI] (k/n, seeds)"] = cells.apply(format_rate, axis=1)
    table["seed std"] = ["-" if pd.isna(s) else f"{100 * s:.0f}" for s in cells["seed_std"]]
    table["not finished"] = cells["failed"] + cells["incomplete"]
    parts = [
        f"# Sweep {root}",
        "",
        "Jobs: " + ", ".join(f"{n} {s}" for s, n in sorted(status.items())),
        "",
        *provenance_markdown(df),
        "",
        f"Closed-loop success on the {splits(df)} scenes: the mean over training seeds of the "
        "per-seed rates, 95% interval from a two-level bootstrap (seeds, then scenes); a cell "
        "with one seed has the Wilson interval of its scenes (seed variance unknown). Beside it "
        "the standard deviation of the per-seed rates (points).",
        "",
        markdown_table(table),
        *gain_markdown(gain if gain is not None else pd.DataFrame(), keys, protocol),
        *factor_markdown(changes or {}, protocol),
        *(outcomes_markdown(episodes, keys) if episodes is not None else []),
        *(offset_markdown(episodes, keys) if episodes is not None else []),
        *(scaling_markdown(episodes) if heatmap_keys(keys) and episodes is not None else []),
        # the drawer's claims, Holm over a family: a protocol's record only
        *(human_only_markdown(episodes, keys) if protocol and episodes is not None else []),
        *convergence_markdown(root),
    ]
    bad = df[df["status"].isin(["failed", "incomplete"])]
    if len(bad):
        parts += ["", "## Jobs not finished", ""]
        logs = bad["log"] if "log" in bad else [None] * len(bad)
        parts += [
            f"- `{j}`: {s}" + (f" ({e})" if e else "") + (f"; its log: `{log}`" if log else "")
            for (j, s, e), log in zip(
                bad[["job", "status", "error"]].itertuples(False), logs, strict=True
            )
        ]
    ok = df[df["status"] == "ok"]
    if len(ok):
        timing = ok.groupby("method")[
            ["policy_ms", "render_ms", "samples_per_s", "wall_train_s", "wall_eval_s"]
        ].median()
        parts += [
            "",
            "## Timings (median per job)",
            "",
            markdown_table(timing.round(1).reset_index()),
            *cost_markdown(ok, keys),
        ]
    return "\n".join(parts) + "\n"


def heatmap_keys(keys: list[str]) -> bool:
    """A heatmap sweep: the robot and the human demo counts are its only coordinates."""
    return ROBOT in keys and HUMAN in keys and not set(keys) - {ROBOT, HUMAN}


def _scenes(episodes: pd.DataFrame) -> str:
    """``50 scenes per job`` (the most any finished job ran)."""
    ok = episodes[episodes["status"] == "ok"]
    per_job = ok.groupby("job")["episode"].nunique()
    return f"{int(per_job.max()) if len(per_job) else 0} scenes per job"


def write_report(root: str | Path, out: str | Path | None = None) -> Path:
    """The report files of the sweep below ``root``; returns their folder."""
    root = Path(root)
    df = load_sweep(root)  # before anything is written: a folder without jobs is left alone
    out = Path(out) if out else root / "report"
    out.mkdir(parents=True, exist_ok=True)
    keys = swept_keys(df)
    df.to_csv(out / "jobs.csv", index=False)
    episodes = load_sweep(root, episodes=True)
    split = "direction" in episodes and episodes["direction"].nunique() > 1  # the drawer's
    if "split" in episodes and episodes["split"].nunique() > 1 and "split" not in keys:
        keys = [*keys, "split"]  # dev and test scenes in one folder: never pooled
    cells = cell_summary(episodes, ["method", *keys, "direction"] if split else ["method", *keys])
    cells.to_csv(out / "cells.csv", index=False)
    cell_keys = [*keys, "direction"] if split else keys
    gain = human_video_gain(episodes, cell_keys)
    changes = factor_changes(episodes, cell_keys)
    (out / "summary.md").write_text(
        summary_markdown(root, df, cells, cell_keys, gain, changes, episodes)
    )
    if ROBOT in keys and HUMAN in keys and not split:
        title = f"closed-loop success, {splits(df)} scenes ({_scenes(episodes)})"
        rates = per_seed_rates(episodes) if heatmap_keys(keys) else None
        heatmap(cells, per_seed=rates, title=title).savefig(out / "heatmap.png", dpi=120)
        if rates is not None and "MT-π" in rates.index.get_level_values(0):
            scaling_figure(rates, title).savefig(out / "heatmap_scaling.png", dpi=120)
    elif keys or split:
        x = "direction" if split else keys[0]  # the bars' groups; a bar per method and the rest
        label = cells["method"].astype(str)
        for k in keys:
            if k != x:  # a coordinate a cell has no value of (R's style) is left out of its label
                name = k.split(".")[-1]
                label += cells[k].map(lambda v, n=name: "" if pd.isna(v) else f", {n}={v}")
        bars(cells.assign(label=label), x, "label").savefig(out / "success.png", dpi=120)
    return out


def write_page(root: str | Path, page: str | Path) -> Path:
    """A results page: the summary of the record at ``root`` in ``page`` (markdown), its figure
    beside it (same name, ``.png``); returns the page."""
    page = Path(page)
    page.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        out = write_report(root, tmp)
        text = (out / "summary.md").read_text()
        figures = sorted(out.glob("*.png"))  # the first is NAME.png, the others NAME-STEM.png
        names = [page.with_suffix(".png")] + [
            page.with_name(f"{page.stem}-{f.stem}.png") for f in figures[1:]
        ]
        for figure, name in zip(figures, names, strict=False):
            shutil.copyfile(figure, name)
        if figures:
            title, _, rest = text.partition("\n")
            shown = "\n".join(
                f"![{f.stem}]({n.name})" for f, n in zip(figures, names, strict=False)
            )
            text = f"{title}\n\n{shown}\n{rest}"
    header = (
        f"<!-- generated by python -m mtpi.analysis.report {root} --page {page}; do not edit -->\n"
    )
    page.write_text(header + text)
    return page


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("sweep", help="a sweep folder (multirun/NAME)")
    p.add_argument("--out", default=None, help="where to write (default SWEEP/report)")
    p.add_argument("--page", default=None, help="write a results page (markdown) here instead")
    a = p.parse_args(argv)
    with bad_input_exits():
        if a.page:
            print(f"page: {write_page(a.sweep, a.page)}")
            return
        out = write_report(a.sweep, a.out)
    print((out / "summary.md").read_text())
    print(f"report: {out}")


if __name__ == "__main__":
    main()
