"""A finished job trained again (on a chip of another class, or to see whether a result
reproduces) compared with its record: the same overrides and scenes, each scene's outcome, and
the training curve at every logged step.

    python -m mtpi.analysis.rerun RECORD_JOB RERUN_JOB [--page docs/results/NAME.md]
    python -m mtpi.analysis.rerun analysis/results/heatmap_cpu analysis/results/heatmap_cpu_rerun

Job folders hold ``results.json``, ``eval/results.json`` and ``train/metrics.jsonl``: for
example a campaign record's job and the same overrides run into a sweep folder of its own and
archived (``mtpi.analysis.archive``). Given two sweep folders, each job of the second is
compared with the first's of the same name (one not there yet is listed). *Identical* means every scene's outcome and length in
steps and every logged training value are equal: the two trainings took the same path. Else
the page counts what differs and tests the success difference (exact McNemar over the scenes).
"""

from __future__ import annotations

import math
from pathlib import Path

from mtpi.analysis.report import write_generated
from mtpi.analysis.stats import mcnemar
from mtpi.analysis.sweep import job_folders
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.core.provenance import chip_class
from mtpi.core.records import read_record
from mtpi.training.loggers import CLOCK_METRICS, metrics_by_step

# an episode's fields that follow its whole path: equal in both only where the policy acted alike
PATH_FIELDS = ("success", "outcome", "length_steps")


def _job(folder: Path) -> tuple[dict, dict, dict[int, dict]]:
    """A job's run record, its evaluation record and its training log (step -> logged values)."""
    run = read_record(folder / "results.json")
    if run is None or run.get("status") != "ok":
        raise UserError(f"{folder} has no finished job (results.json with status ok)")
    evaluation = read_record(folder / run.get("eval_results", "eval/results.json"))
    if evaluation is None or "episodes" not in evaluation.get("metrics", {}):
        raise UserError(f"{folder} has no closed-loop evaluation (eval/results.json)")
    return run, evaluation, metrics_by_step(folder / "train" / "metrics.jsonl")


def _machine(run: dict) -> str:
    train = run.get("train", {})
    return (
        f"{chip_class(train.get('cpu')) or 'chip not recorded'},"
        f" torch kernels {train.get('cpu_capability', '?')}, {train.get('torch_threads', '?')}"
        f" torch thread(s), torch {train.get('torch_version', '?')}"
    )


def compare_jobs(first: Path, second: Path) -> dict:
    """What two trainings of one job share: ``scenes``, ``success`` (k each), ``agree`` (scene
    counts: both, neither, first only, second only), ``same_path`` (scenes whose
    ``PATH_FIELDS`` are equal), ``mcnemar_p``, ``curves`` (metric -> steps both logged, max
    absolute difference, each's last value), ``identical``."""
    (run_a, eval_a, log_a), (run_b, eval_b, log_b) = _job(first), _job(second)
    if sorted(run_a["overrides"]) != sorted(run_b["overrides"]):
        raise UserError(
            f"{first} and {second} ran different overrides ({run_a['overrides']} against"
            f" {run_b['overrides']}): a rerun repeats its record's job exactly"
        )
    eps_a, eps_b = eval_a["metrics"]["episodes"], eval_b["metrics"]["episodes"]
    if [e["seed"] for e in eps_a] != [e["seed"] for e in eps_b]:
        raise UserError(f"{first} and {second} were evaluated on different scenes")
    ok_a = [bool(e["success"]) for e in eps_a]
    ok_b = [bool(e["success"]) for e in eps_b]
    lost, gained, p = mcnemar(ok_a, ok_b)
    same_path = sum(
        all(a.get(f) == b.get(f) for f in PATH_FIELDS) for a, b in zip(eps_a, eps_b, strict=True)
    )
    curves = {}
    for metric in sorted({m for row in log_a.values() for m in row if m not in CLOCK_METRICS}):
        steps = [s for s in sorted(log_a) if metric in log_a[s] and metric in log_b.get(s, {})]
        if not steps:
            continue
        diffs = [abs(log_a[s][metric] - log_b[s][metric]) for s in steps]
        curves[metric] = {
            "steps": len(steps),
            "max_abs_diff": max(diffs),
            "first": log_a[steps[-1]][metric],
            "second": log_b[steps[-1]][metric],
            "last_step": steps[-1],
        }
    identical = same_path == len(eps_a) and all(c["max_abs_diff"] == 0 for c in curves.values())
    return {
        "overrides": sorted(run_a["overrides"]),
        "machines": (_machine(run_a), _machine(run_b)),
        "commits": (run_a["train"]["code"]["commit"], run_b["train"]["code"]["commit"]),
        "dirty": (run_a["train"]["code"]["dirty"], run_b["train"]["code"]["dirty"]),
        "scenes": len(eps_a),
        "success": (sum(ok_a), sum(ok_b)),
        "agree": {
            "both": sum(a and b for a, b in zip(ok_a, ok_b, strict=True)),
            "neither": sum(not (a or b) for a, b in zip(ok_a, ok_b, strict=True)),
            "first only": lost,
            "second only": gained,
        },
        "same_path": same_path,
        "mcnemar_p": p,
        "curves": curves,
        "identical": identical,
    }


def _value(v: float) -> str:
    return "0" if v == 0 else f"{v:.3g}" if math.isfinite(v) else str(v)


def _verdict(c: dict) -> str:
    n, (k_a, k_b) = c["scenes"], c["success"]
    if c["identical"]:
        return (
            "**Identical**: every scene's outcome and length and every logged training value"
            " are equal; the two trainings took the same path."
        )
    return (
        f"**Not identical**: {n - c['same_path']} of {n} scenes differ in outcome or length;"
        f" success {k_a}/{n} against {k_b}/{n}, exact McNemar p {c['mcnemar_p']:.2f} over the"
        f" {c['agree']['first only'] + c['agree']['second only']} scenes solved by one only."
    )


def job_markdown(first: Path, second: Path) -> list[str]:
    """One job's comparison (a page's section, markdown lines)."""
    c = compare_jobs(first, second)
    n, (k_a, k_b) = c["scenes"], c["success"]
    lines = [
        f"## {second.name}",
        "",
        _verdict(c),
        "",
        "| | record | rerun |",
        "|---|---|---|",
        f"| job | `{first}` | `{second}` |",
        f"| machine | {c['machines'][0]} | {c['machines'][1]} |",
        f"| commit | {c['commits'][0][:10]}{' (dirty)' * c['dirty'][0]}"
        f" | {c['commits'][1][:10]}{' (dirty)' * c['dirty'][1]} |",
        f"| success | {k_a}/{n} | {k_b}/{n} |",
        "",
        f"Overrides: `{' '.join(c['overrides'])}`. Scenes: the same {n} (their seeds).",
        "",
        "| scenes solved by | both | neither | the record only | the rerun only |"
        " same outcome and length |",
        "|---|---|---|---|---|---|",
        f"| count | {c['agree']['both']} | {c['agree']['neither']} | {c['agree']['first only']}"
        f" | {c['agree']['second only']} | {c['same_path']} of {n} |",
        "",
        "Training log, at every step both logged:",
        "",
        "| metric | steps | largest difference | record, last | rerun, last |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {m} | {v['steps']} | {_value(v['max_abs_diff'])} | {v['first']:.6g} | {v['second']:.6g} |"
        for m, v in c["curves"].items()
    ]
    return lines


def rerun_markdown(record: Path, rerun: Path) -> list[str]:
    """The page: ``rerun`` (a job folder, or a sweep folder of jobs) against ``record`` (the
    job, or the sweep folder holding each job under the same name)."""
    if (rerun / "results.json").exists():
        return [f"# {rerun.name}: the record and its rerun", "", *job_markdown(record, rerun)]
    jobs = [j.relative_to(rerun) for j in job_folders(rerun)]
    if not jobs:
        raise UserError(f"{rerun} holds no job (.hydra/overrides.yaml): name a job or sweep folder")
    lines = [f"# {rerun.name}: its jobs trained again, against `{record}`", ""]
    # a rerun record may group its jobs in folders (how each ran); the record's are by name
    missing = [j for j in jobs if not (record / j.name / "results.json").exists()]
    if missing:
        lines += [f"Not in `{record}` (yet), so not compared:", ""]
        lines += [f"- `{j}`: {_success_line(rerun / j)}" for j in missing]
        lines += [""]
    for job in (j for j in jobs if j not in missing):
        section = job_markdown(record / job.name, rerun / job)
        lines += [f"## {job}", *section[1:], ""]
    return lines[:-1] if lines[-1] == "" else lines


def _success_line(job: Path) -> str:
    run, evaluation, _ = _job(job)
    eps = evaluation["metrics"]["episodes"]
    return f"{sum(bool(e['success']) for e in eps)}/{len(eps)} scenes, on {_machine(run)}"


def write_page(first: Path, second: Path, page: Path) -> Path:
    page.parent.mkdir(parents=True, exist_ok=True)
    argv = [str(first), str(second), "--page", str(page)]
    write_generated(page, "mtpi.analysis.rerun", argv, "\n".join(rerun_markdown(first, second)))
    return page


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("record", type=Path, help="the recorded job's folder, or its sweep's")
    p.add_argument("rerun", type=Path, help="the job trained again, or a sweep folder of such")
    p.add_argument("--page", type=Path, help="write the comparison here (markdown)")
    a = p.parse_args(argv)
    with bad_input_exits():
        if a.page:
            print(write_page(a.record, a.rerun, a.page))
        else:
            print("\n".join(rerun_markdown(a.record, a.rerun)))


if __name__ == "__main__":
    main()
