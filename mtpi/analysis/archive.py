"""A sweep's measured results, small enough to commit beside the notebooks: the files
``sweep.load_sweep`` reads, without checkpoints, stores or logs.

    python -m mtpi.analysis.archive multirun/ablations_mini analysis/results/ablations_mini

Per job: ``.hydra/{overrides,hydra,config}.yaml``, ``results.json``, the evaluation it names
(``eval/results.json``) and ``train/metrics.jsonl`` (samples/s). Jobs already in ``OUT`` are
replaced by the sweep's, others kept (so a sweep finished in two sittings archives in two).
The notebooks read ``multirun/NAME`` where a sweep ran, else this record (``sweep_folder``).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from mtpi.analysis.sweep import job_folders
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.records import read_record

HYDRA_FILES = ("overrides.yaml", "hydra.yaml", "config.yaml")
RECORD = Path("analysis") / "results"  # the committed records, relative to the repository


def archive_sweep(sweep: str | Path, out: str | Path) -> list[Path]:
    """Copy each job's results below ``sweep`` to the same place below ``out``; returns the
    archived job folders (under ``out``)."""
    sweep, out = Path(sweep), Path(out)
    jobs = job_folders(sweep)
    if not jobs:
        raise FileNotFoundError(f"no Hydra job (.hydra/overrides.yaml) below {sweep}")
    if out.resolve().is_relative_to(sweep.resolve()):
        raise ValueError(f"the archive {out} must not lie inside the sweep {sweep}")
    return [archive_job(job, sweep, out) for job in jobs]


def archive_job(job: Path, sweep: Path, out: Path) -> Path:
    """Copy one job's results (``job`` below ``sweep``) to the same place below ``out``,
    replacing an earlier copy; returns the archived folder."""
    files = [Path(".hydra") / f for f in HYDRA_FILES]
    results = job / "results.json"
    if results.exists():
        files.append(Path("results.json"))
        named = (read_record(results) or {}).get("eval_results")
        if named and not Path(named).is_absolute():
            files.append(Path(named))
    files.append(Path("train") / "metrics.jsonl")
    dst = out / job.relative_to(sweep)
    if dst.exists():
        shutil.rmtree(dst)
    for rel in files:
        if (job / rel).exists():
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(job / rel, dst / rel)
    return dst


def sweep_folder(name: str, repo: str | Path = "..") -> Path:
    """The sweep folder a notebook reads: ``$MTPI_SWEEP`` if set, else ``repo/multirun/NAME``
    where that sweep ran, else the committed record ``repo/analysis/results/NAME``."""
    if os.environ.get("MTPI_SWEEP"):
        return Path(os.environ["MTPI_SWEEP"])
    for folder in (Path(repo) / "multirun" / name, Path(repo) / RECORD / name):
        if job_folders(folder):
            return folder
    raise FileNotFoundError(
        f"no sweep {name} in {Path(repo) / 'multirun'} nor a record of it in {Path(repo) / RECORD}:"
        f" run `python -m mtpi.run --config-dir sweeps --config-name {name}` (or mtpi.eval for"
        " robustness) first, or set MTPI_SWEEP to a sweep folder"
    )


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("sweep", help="a sweep folder (multirun/NAME)")
    p.add_argument("out", help="where the record goes (analysis/results/NAME)")
    a = p.parse_args(argv)
    with bad_input_exits(ValueError):
        jobs = archive_sweep(a.sweep, a.out)
    size = sum(f.stat().st_size for j in jobs for f in j.rglob("*") if f.is_file())
    print(f"archived {len(jobs)} jobs of {a.sweep} into {a.out} ({size / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
