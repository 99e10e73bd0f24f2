"""Where along training a behaviour appears and disappears: every checkpoint a run kept
(``trainer.keep_every``) evaluated in closed loop on the same scenes, success per step.

    python -m mtpi.studies.along_training multirun/drawer_dev [--out analysis/results/drawer_dev_along] \\
        [--by direction] [-- task.direction=left num_episodes=20 workers=2]

For each training run below ROOT with kept checkpoints (``checkpoints/step_NNNNNN.safetensors``;
a sweep job's is ``JOB/train``) and each of them, ``python -m mtpi.eval checkpoint=...`` runs
into ``RUN/along/step_NNNNNN`` on the task it was trained on, with the overrides after ``--``
(dev scenes unless they say otherwise; ``split=final`` is refused there as anywhere without a
protocol; give ``camera.width=... camera.height=...`` where the run's stores were not recorded
at the default size: ``mtpi.run`` evaluates at the stores' size). A finished one is not run
again. The table: success per run and step (and per ``--by`` column of the episodes, e.g. the
drawer's direction), with its 95% Wilson interval; a run is named by its folder below ROOT.
``--out``: the evaluation records and ``table.md`` copied there, to commit.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd

from mtpi.analysis.report import markdown_table, write_generated
from mtpi.analysis.sweep import load_episodes, success_table
from mtpi.core.checkpoint import KEPT_GLOB, kept_checkpoints, read_checkpoint_info
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.core.records import finished

ALONG = "along"  # RUN/along/step_NNNNNN: the evaluation of the checkpoint of that step


def kept_runs(root: str | Path) -> dict[Path, dict[int, Path]]:
    """The training runs below ``root`` (or ``root`` itself) that kept checkpoints, with them by
    step."""
    found = sorted({p.parent.parent for p in Path(root).rglob(KEPT_GLOB)})
    runs = {run: kept_checkpoints(run) for run in found}
    if not runs:
        raise UserError(
            f"no job below {root} kept checkpoints ({KEPT_GLOB}): train with trainer.keep_every=N"
        )
    return runs


def run_command(command: list[str]) -> int:
    """Run one ``python -m mtpi.eval ...`` command line; its exit code."""
    return subprocess.run(command).returncode


def evaluate_along(root: str | Path, overrides: list[str]) -> list[Path]:
    """Evaluate every kept checkpoint below ``root`` (``python -m mtpi.eval``, one at a time),
    skipping finished ones; returns the evaluation folders."""
    done = []
    for run, kept in kept_runs(root).items():
        for step, checkpoint in kept.items():
            out = run / ALONG / checkpoint.stem
            if not finished(out):
                task = read_checkpoint_info(checkpoint)["task"]
                command = [  # quoted: a sweep job's folder name holds = and ,
                    sys.executable, "-m", "mtpi.eval", f"checkpoint='{checkpoint}'",
                    f"task={task}", f"hydra.run.dir='{out}'", "progress=false", *overrides,
                ]  # fmt: skip
                print(f"{run_name(run, root)} step {step}: {' '.join(command[2:])}", flush=True)
                if run_command(command) != 0:
                    raise UserError(f"the evaluation of {checkpoint} failed (its log: {out})")
            done.append(out)
    return done


def run_name(run: Path, root: str | Path) -> str:
    """A run's folder below ``root`` (its own name where it is ``root``)."""
    return str(run.relative_to(root)) if run != Path(root) else run.name


def along_episodes(folders: list[Path], root: str | Path) -> pd.DataFrame:
    """One row per episode of the given evaluations (``RUN/along/step_N``), with its run's name
    (``job``) and the training ``step``."""
    frames = []
    for folder in folders:
        episodes = load_episodes(folder)
        episodes["job"] = run_name(folder.parent.parent, root)
        episodes["step"] = int(folder.name.removeprefix("step_"))
        frames.append(episodes)
    return pd.concat(frames, ignore_index=True)


def along_table(episodes: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Success per job (and ``by`` value: rows) and training step (columns ``step N``)."""
    table = success_table(episodes, ["job", *by], ["step"])
    table.columns = [f"step {step}" for step in table.columns]
    return table.reset_index()


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("root", help="a sweep folder (or one job folder) whose jobs kept checkpoints")
    p.add_argument("--out", type=Path, help="copy the evaluation records and table.md here")
    p.add_argument("--by", default="", help="episode columns to split by, e.g. direction")
    argv = sys.argv[1:] if argv is None else list(argv)
    cut = argv.index("--") if "--" in argv else len(argv)
    a = p.parse_args(argv[:cut])
    a.overrides = argv[cut + 1 :]  # mtpi.eval's own, after --
    with bad_input_exits():
        folders = evaluate_along(a.root, a.overrides)
        by = [c for c in a.by.split(",") if c]
        episodes = along_episodes(folders, a.root)
        missing = [c for c in by if c not in episodes]
        if missing:
            raise UserError(f"--by {','.join(missing)}: not a column of these episodes")
        table = markdown_table(along_table(episodes, by))
        print(table)
        if a.out is not None:
            for folder in folders:
                target = a.out / run_name(folder.parent.parent, a.root) / folder.name
                target.mkdir(parents=True, exist_ok=True)
                shutil.copy2(folder / "results.json", target / "results.json")
            write_generated(a.out / "table.md", "mtpi.studies.along_training", argv, table)


if __name__ == "__main__":
    main()
