"""Sweep tables: episodes grouped by config-group choices (also defaults nobody overrode), the
95% Wilson interval against its textbook values, training metrics per cell."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mtpi.analysis.stats import wilson_interval
from mtpi.analysis.sweep import load_episodes, load_runs, main, paired_change


def test_wilson_interval_matches_the_formula():
    lo, hi = wilson_interval(47, 50)  # p = 0.94, z = 1.96: (0.8378, 0.9794)
    assert lo == pytest.approx(0.8378, abs=5e-4) and hi == pytest.approx(0.9794, abs=5e-4)
    assert wilson_interval(0, 20)[0] == 0.0 and wilson_interval(0, 20)[1] == pytest.approx(
        0.1611, abs=5e-4
    )


def write_run(
    root: Path, name: str, loss: str, overrides: list[str], successes: list[bool], px: float
):
    run = root / name
    (run / "eval").mkdir(parents=True)
    (run / "train").mkdir()
    choices = {"loss": loss, "retarget": "on"}
    episodes = [
        {"index": i, "seed": i, "success": s, "length_steps": 10} for i, s in enumerate(successes)
    ]
    eval_res = {
        "status": "ok",
        "overrides": overrides,
        "choices": choices,
        "metrics": {"episodes": episodes},
    }
    (run / "eval" / "results.json").write_text(json.dumps(eval_res))
    train_res = {
        "status": "ok",
        "overrides": overrides,
        "choices": choices,
        "metrics": {"val/robot/track_px": px},
        "diagnostics": {"domain_probe_init": 1.0, "alarms": []},
    }
    (run / "train" / "results.json").write_text(json.dumps(train_res))
    outer = {
        "status": "ok",
        "overrides": overrides,
        "choices": choices,
        "metrics": {"success_rate": 0.5, "val/robot/track_px": px},
    }
    (run / "results.json").write_text(json.dumps(outer))


def test_tables_group_by_choices_and_count_each_run_once(tmp_path, capsys):
    write_run(tmp_path, "0", "diffusion", [], [True] * 9 + [False], 1.5)  # the default loss
    write_run(tmp_path, "1", "kl", ["loss=kl"], [True] * 5 + [False] * 5, 2.5)
    eps = load_episodes(tmp_path)
    assert sorted(eps.groupby("loss").size().items()) == [("diffusion", 10), ("kl", 10)]
    runs = load_runs(tmp_path)
    assert len(runs) == 2  # the training results, not also the mtpi.run summary around them
    main([str(tmp_path), "--rows", "loss", "--cols", "retarget", "--metrics", "val/robot/track_px"])
    out = capsys.readouterr().out
    assert "90% [60, 98] (9/10)" in out and "50% [24, 76] (5/10)" in out
    assert "1.5" in out and "2.5" in out


def test_the_tables_order_numbers_as_numbers(tmp_path, capsys):
    """Robot demos 5, 10 and 25 read 5, 10, 25 left to right, not "10", "25", "5"."""
    for name, count in (("a", 25), ("b", 5), ("c", 10)):
        write_run(tmp_path, name, "kl", [f"data.robot_demos={count}", "seed=3"], [1, 0], 1.0)
    episodes = load_episodes(tmp_path)
    assert episodes["data.robot_demos"].tolist().count(5) == 2
    assert set(episodes["seed"]) == {3} and set(episodes["scene_seed"]) == {0, 1}
    main([str(tmp_path), "--rows", "loss", "--cols", "data.robot_demos"])
    header = capsys.readouterr().out.splitlines()[1].split()
    assert header == ["data.robot_demos", "5", "10", "25"]


def test_paired_change_counts_the_scenes_a_setting_lost_and_gained():
    """The same 50 scenes: 15 successes, 11 of them lost and 1 scene gained under appearance
    by model a (exact McNemar p = P(X <= 1 or X >= 11 | 12, 1/2) = 26 / 4096), nothing changed
    for model b: -20 and 0 points, -10 the mean over models; a p-value only within one model."""
    import pandas as pd

    base = [i < 15 for i in range(50)]
    moved = [(i < 15 and i >= 11) or i == 20 for i in range(50)]
    rows = [
        {"method": "MT-π", "checkpoint": "a", "perturb": p, "episode": i, "successes": int(s),
         "status": "ok"}
        for p, successes in (("none", base), ("appearance", moved)) for i, s in enumerate(successes)
    ]  # fmt: skip
    rows += [{**r, "checkpoint": "b", "successes": 1} for r in rows]  # a second model, no change
    rows += [{"method": "MT-π", "checkpoint": "c", "perturb": "none", "episode": 0,
              "successes": 0, "status": "failed"}]  # fmt: skip
    table = paired_change(pd.DataFrame(rows), "perturb", "none").set_index("perturb")
    row = table.loc["appearance"]
    assert (row["pairs"], row["lost"], row["gained"]) == (100, 11, 1)
    assert row["change"] == pytest.approx(-10.0) and row["seeds"] == 2
    assert row["change_low"] < -10 < row["change_high"] and pd.isna(row["p"])
    one = paired_change(pd.DataFrame(rows[:100]), "perturb", "none").iloc[0]
    assert (one["lost"], one["gained"], one["change"]) == (11, 1, pytest.approx(-20.0))
    assert one["p"] == pytest.approx(26 / 4096) and one["interval_excludes_0"]
    assert not one["established"] and pd.isna(one["seed_p"])  # one seed: no seed-level test


def test_a_factor_is_paired_against_its_default_setting_even_a_boolean_one():
    """``control``: the eval config's default choice (topdown) is the base, whatever the sort
    order; ``data.mask_embodiment``: a boolean value (False), whose pair once read as a mask."""
    import pandas as pd

    from mtpi.analysis.report import factor_changes

    def rows(factor, settings, entry):
        return [
            {"entry": entry, "method": "DP", "checkpoint": "a", factor: value, "episode": i,
             "successes": int(i < wins), "status": "ok"}
            for value, wins in settings for i in range(20)
        ]  # fmt: skip

    control = factor_changes(
        pd.DataFrame(rows("control", [("sixdof", 4), ("topdown", 10)], "eval")), ["control"]
    )["control"].iloc[0]
    assert (control["base"], control["control"]) == ("topdown", "sixdof")
    assert (control["lost"], control["gained"], control["change"]) == (6, 0, pytest.approx(-30))
    mask = factor_changes(
        pd.DataFrame(rows("data.mask_embodiment", [(True, 15), (False, 5)], "run")),
        ["data.mask_embodiment"],
    )["data.mask_embodiment"].iloc[0]
    assert not mask["base"] and mask["change"] == pytest.approx(50) and mask["gained"] == 10
    # a preset every job shares sets the default: ACT's preset trains at 1e-3, the schema at 1e-4
    lr = pd.DataFrame(rows("trainer.lr", [(1e-4, 3), (1e-3, 2)], "run")).assign(
        experiment="quickstart_act", overridden="experiment,trainer.lr"
    )
    lr = factor_changes(lr, ["trainer.lr"])["trainer.lr"].iloc[0]
    assert lr["base"] == 1e-3 and lr["trainer.lr"] == 1e-4 and lr["change"] == pytest.approx(5)


PAGES = sorted(  # the generated pages (README.md: their index, by hand)
    p
    for p in (Path(__file__).resolve().parents[1] / "docs" / "results").glob("*.md")
    if p.name != "README.md"
)
# each generator's pages are checked against their records by its own test: the sweeps' and the
# reruns' here, the cluster estimate's in test_cluster_estimate.py
GENERATORS = ("mtpi.analysis.report", "mtpi.analysis.rerun", "mtpi.bench.cluster")


def _generator(page: Path) -> str | None:
    header = page.read_text().splitlines()[0]
    return next(
        (g for g in GENERATORS if header.startswith(f"<!-- generated by python -m {g} ")), None
    )


RESULTS_PAGES = [p for p in PAGES if _generator(p) == "mtpi.analysis.report"]
RERUN_PAGES = [p for p in PAGES if _generator(p) == "mtpi.analysis.rerun"]


def test_every_results_page_is_generated_by_a_checked_command():
    assert [p.name for p in PAGES if _generator(p) is None] == []


@pytest.mark.parametrize("page", RESULTS_PAGES, ids=lambda p: p.stem)
def test_a_results_page_is_what_its_record_generates(page, tmp_path, monkeypatch):
    """docs/results/NAME.md is regenerated from analysis/results/NAME by the command in its
    first line and compared: a hand-edited number, or a record changed without its page, fails."""
    from mtpi.analysis.report import write_page

    repo = page.parents[2]
    monkeypatch.chdir(repo)  # the page names its record relative to the repository
    header, *body = page.read_text().splitlines()
    record = header.split("mtpi.analysis.report ")[1].split(" --page")[0]
    assert record == f"analysis/results/{page.stem}", header
    again = write_page(record, tmp_path / page.name).read_text().splitlines()[1:]
    assert again == body


@pytest.mark.parametrize("page", RERUN_PAGES, ids=lambda p: p.stem)
def test_a_rerun_page_is_what_its_two_records_generate(page, tmp_path, monkeypatch):
    from mtpi.analysis.rerun import write_page

    monkeypatch.chdir(page.parents[2])
    header, *body = page.read_text().splitlines()
    record, rerun = header.split("mtpi.analysis.rerun ")[1].split(" --page")[0].split(" ")
    assert Path(rerun).parts[:3] == ("analysis", "results", page.stem), header
    again = write_page(Path(record), Path(rerun), tmp_path / page.name).read_text().splitlines()
    assert again[1:] == body


def test_every_sweep_record_has_its_results_page():
    from mtpi.analysis.sweep import job_folders
    from mtpi.core.records import read_record

    repo = Path(__file__).resolve().parents[1]

    def closed_loop(d: Path) -> bool:  # not a diagnostic of training jobs alone (its README)
        return any(read_record(j / "results.json")["kind"] != "train" for j in job_folders(d))

    records = [  # bench_cell: benchmark records, each with its README, not a sweep
        d
        for d in (repo / "analysis" / "results").iterdir()
        if d.is_dir() and d.name != "bench_cell" and job_folders(d) and closed_loop(d)
    ]
    assert records and {d.name for d in records} == {p.stem for p in RESULTS_PAGES + RERUN_PAGES}


def test_convergence_reads_the_last_quarter_of_each_validation_curve(tmp_path, capsys):
    """Two runs validated every 1000 of 8000 steps: one flat over its last quarter (6000 ->
    8000: 1.00 -> 0.98, -2%), one still falling (0.50 -> 0.40, -25%); a log without validation
    and a cut last line are skipped."""
    from mtpi.analysis.convergence import convergence_table, main

    curves = {
        "flat/train": ("val/robot/track_px", {2000: 3.0, 6000: 1.0, 7000: 0.99, 8000: 0.98}),
        "falling/train": ("val/robot/action_pos_mm", {2000: 2.0, 6000: 0.5, 7000: 0.45, 8000: 0.4}),
    }
    for run, (metric, points) in curves.items():
        (tmp_path / run).mkdir(parents=True)
        lines = [json.dumps({"step": s, metric: v}) for s, v in points.items()]
        lines += [json.dumps({"step": 8000, "train/total": 0.1}), '{"step": 80']
        (tmp_path / run / "metrics.jsonl").write_text("\n".join(lines))
    (tmp_path / "none").mkdir()
    (tmp_path / "none" / "metrics.jsonl").write_text(json.dumps({"step": 1, "train/total": 1}))
    table = convergence_table(tmp_path).set_index("run")
    assert table.loc["flat/train", "tail_change"] == pytest.approx(-0.02 / 0.98)
    assert table.loc["falling/train", "tail_change"] == pytest.approx(-0.25)
    assert table["still_falling"].to_dict() == {"falling/train": True, "flat/train": False}
    assert table.loc["falling/train", "metric"] == "val/robot/action_pos_mm"
    main([str(tmp_path)])
    assert "falling/train" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main([str(tmp_path / "none")])
    assert e.value.code == 2 and "no training log with validation" in capsys.readouterr().err


def test_the_readme_claims_quote_their_results_pages():
    """Each figure with an interval in a claims row of README.md or docs/results/README.md
    (``38% [21, 56]``, ``+26 points [+15, +38]``) is in a results page that row links to:
    numbers a user reads come from a record, not from a hand-typed table."""
    import re

    repo = Path(__file__).resolve().parents[1]
    for doc, folder in (
        (repo / "README.md", "docs/results/"),
        (repo / "docs/results/README.md", ""),
    ):
        link = re.compile(rf"\]\(({re.escape(folder)}[\w.-]+\.md)\)")
        rows = [r for r in doc.read_text().splitlines() if link.search(r)]
        assert rows, doc
        for row in rows:  # a row citing several records: the figure is in one of their pages
            pages = [(doc.parent / p).read_text() for p in link.findall(row)
                     if (doc.parent / p).name != "README.md"]  # fmt: skip
            for value, interval in re.findall(
                r"([+-]?\d+)(?:%| points) (\[[+-]?\d+, [+-]?\d+\])", row
            ):
                quoted = rf"{re.escape(value)}%? {re.escape(interval)}"
                assert any(re.search(quoted, page) for page in pages), (doc.name, value, row)


# each analysis notebook and the sweep record it reads when no sweep folder is present
NOTEBOOK_RECORDS = {
    "heatmap": "heatmap_cpu",  # its record (heatmap_mini where that is absent)
    "generalization": "drawer_final",
    "ablations": "ablations_mini",
    "robustness": "robustness_mini",
}
AWAITING_RECORD: set[str] = set()  # notebooks whose sweep has no committed record yet
RECORD = Path("analysis") / "results"


def test_every_notebook_has_its_committed_record():
    """Every notebook names its record, and exactly the notebooks in AWAITING_RECORD lack one
    (a record that goes missing, or one that lands without this list changing, fails)."""
    from mtpi.analysis.sweep import job_folders

    repo = Path(__file__).resolve().parents[1]
    assert {p.stem for p in (repo / "analysis").glob("*.ipynb")} == set(NOTEBOOK_RECORDS)
    missing = {n for n, s in NOTEBOOK_RECORDS.items() if not job_folders(repo / RECORD / s)}
    assert missing == AWAITING_RECORD


@pytest.mark.parametrize("notebook", sorted(set(NOTEBOOK_RECORDS) - AWAITING_RECORD))
def test_each_notebook_runs_from_its_record_as_on_a_fresh_clone(notebook, tmp_path, monkeypatch):
    """The notebook executed in a copy of the repository's tracked analysis/ files only (no
    multirun/, no $MTPI_SWEEP): it reads the committed record and draws its figure."""
    import shutil
    import subprocess

    import nbformat
    from nbclient import NotebookClient

    repo = Path(__file__).resolve().parents[1]
    tracked = subprocess.run(
        ["git", "ls-files", "analysis"], cwd=repo, capture_output=True, text=True, check=True
    ).stdout.split()
    for name in tracked:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(repo / name, tmp_path / name)
    monkeypatch.delenv("MTPI_SWEEP", raising=False)
    path = tmp_path / "analysis" / f"{notebook}.ipynb"
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=300, resources={"metadata": {"path": str(path.parent)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert f"reading ../{RECORD / NOTEBOOK_RECORDS[notebook]}" in text
    assert any("image/png" in o.get("data", {}) for o in outputs)  # the figure was drawn


def test_committed_notebooks_carry_no_outputs():
    """Outputs are made by executing a notebook on a record (the results pages hold the
    committed tables and figures), so none can go stale beside a changed source."""
    import nbformat

    repo = Path(__file__).resolve().parents[1]
    for path in sorted((repo / "analysis").glob("*.ipynb")):
        cells = nbformat.read(path, as_version=4).cells
        assert not [c for c in cells if c.cell_type == "code" and c.outputs], path.name


@pytest.mark.parametrize("folder", ["missing", "empty"])
def test_report_of_a_folder_without_jobs_is_a_one_line_error(folder, tmp_path, capsys):
    from mtpi.analysis.report import main

    (tmp_path / "empty").mkdir()
    with pytest.raises(SystemExit) as e:
        main([str(tmp_path / folder)])
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.startswith("error: no Hydra job") and err.count("\n") == 1
    assert not (tmp_path / folder / "report").exists()  # nothing written


@pytest.mark.parametrize("page", RESULTS_PAGES, ids=lambda p: p.stem)
def test_a_results_pages_figure_is_committed_beside_it(page):
    """The figure a page shows is in the repository, not only on the machine that made it."""
    import re
    import subprocess

    for name in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", page.read_text()):
        tracked = subprocess.run(
            ["git", "ls-files", "--error-unmatch", name],
            cwd=page.parent, capture_output=True, text=True,
        )  # fmt: skip
        assert tracked.returncode == 0, f"{page.name} shows {name}, which git does not track"


def test_report_of_a_training_sweep_is_a_one_line_error(tmp_path, capsys):
    """A multirun of mtpi.train has finished records but no closed-loop episodes to tabulate."""
    from mtpi.analysis.report import main
    from mtpi.core.records import write_record

    job = tmp_path / "sweep" / "0"
    (job / ".hydra").mkdir(parents=True)
    (job / ".hydra" / "overrides.yaml").write_text("- trainer.steps=1\n")
    (job / ".hydra" / "hydra.yaml").write_text(
        "hydra:\n  job:\n    name: train\n    config_name: train\n  runtime:\n    choices: {}\n"
    )
    (job / ".hydra" / "config.yaml").write_text("policy: {}\n")
    record = dict(status="ok", steps=1, checkpoint="c", metrics={}, diagnostics={})
    write_record(job, "train", record)
    with pytest.raises(SystemExit) as e:
        main([str(tmp_path / "sweep")])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "is a training job" in err and err.count("\n") == 1
    assert not (tmp_path / "sweep" / "report").exists()


def test_a_record_mixing_revisions_of_a_task_is_refused(tmp_path):
    """Jobs of the drawer's revision 1 and 2 (``TaskSpec.revision``) make no table: the
    scene or its demonstrator changed between them. The page names each task's revision."""
    import shutil

    from mtpi.analysis.report import revisions
    from mtpi.analysis.sweep import load_sweep
    from mtpi.core.errors import UserError

    record = tmp_path / "oracle_style"
    shutil.copytree(Path(__file__).resolve().parents[1] / RECORD / "oracle_style", record)
    before = load_sweep(record)
    drawer = sorted(before[before["task"] == "drawer"]["job"])
    assert len(drawer) == 2 and revisions(before).startswith("drawer ")
    results = Path(drawer[0]) / "results.json"
    evaluation = json.loads(results.read_text())
    evaluation["metrics"]["task_revision"] = 7
    results.write_text(json.dumps(evaluation))
    others = {r for t, r in before[["task", "task_revision"]].values if t == "drawer"}
    with pytest.raises(UserError, match=rf"mixes revisions \[{min(others)}, 7\] of the drawer"):
        load_sweep(record)


def test_jobs_that_set_a_field_and_jobs_that_leave_it_to_the_preset_are_not_pooled():
    """Matched-style H+R training jobs, one family also overriding ``style.follow_tau=0``: two
    cells, each its own seeds. ``num_episodes``, which only the evaluation of a checkpoint (an
    ``mtpi.eval`` job) sets, keeps that job in its training jobs' cell."""
    import pandas as pd

    from mtpi.analysis.report import swept_keys
    from mtpi.analysis.sweep import cell_summary

    tau = "collect.human.embodiment.style.follow_tau"

    def job(seed, wins, entry="run", **overrides):
        return {"method": "MT-π", "entry": entry, "seed": seed, "successes": wins,
                "overridden": ",".join(["seed", *overrides]), **overrides}  # fmt: skip

    jobs = pd.DataFrame(
        [job(0, 11), job(1, 49), job(0, 0, **{tau: 0.0}), job(1, 0, **{tau: 0.0})]
        + [job(2, 30, entry="eval", num_episodes=50)]
    ).assign(status="ok", episodes=50)
    keys = swept_keys(jobs)
    assert keys == [tau]
    cells = cell_summary(jobs, ["method", *keys])
    preset, zero = cells[cells[tau].isna()].iloc[0], cells[cells[tau] == 0].iloc[0]
    assert (preset["successes"], preset["seeds"]) == (90, 3)
    assert preset["success_rate"] == pytest.approx(0.6)
    assert (zero["successes"], zero["seeds"]) == (0, 2)


def test_a_field_some_jobs_override_is_paired_against_the_preset_of_the_others():
    """``style.follow_tau=0`` beside matched-style jobs that keep the preset's lag: the table
    reads the override minus ``preset``, paired by seed and scene."""
    import pandas as pd

    from mtpi.analysis.report import PRESET, factor_changes

    tau = "collect.human.embodiment.style.follow_tau"
    episodes = pd.DataFrame(
        [
            {
                "entry": "run",
                "method": "MT-π",
                "seed": seed,
                tau: value,
                "episode": i,
                "successes": int(i < wins),
                "status": "ok",
                "overridden": "seed",
            }
            for value, wins in ((None, 12), (0.0, 3))
            for seed in (0, 1)
            for i in range(20)
        ]  # fmt: skip
    )
    table = factor_changes(episodes, [tau])[tau].iloc[0]
    assert (table["base"], table[tau]) == (PRESET, 0.0)
    assert (table["seeds"], table["lost"], table["gained"]) == (2, 18, 0)
    assert table["change"] == pytest.approx(-45)


def test_a_missing_value_reads_as_a_dash_in_a_table():
    """A model trained without human video has no human style: ``-``, not ``nan``."""
    import numpy as np
    import pandas as pd

    from mtpi.analysis.report import markdown_table

    frame = pd.DataFrame({"style": ["matched", np.nan, None], "k": [3, 0, 1]})
    assert markdown_table(frame).splitlines()[2:] == ["| matched | 3 |", "| - | 0 |", "| - | 1 |"]


def test_drawer_outcomes_are_counted_by_the_doors_starting_offset():
    import pandas as pd

    from mtpi.analysis.report import offset_markdown

    def ep(offset, outcome, seed, style=None):
        return {"method": "MT-π", "style": style, "direction": "left", "door_offset": offset,
                "outcome": outcome, "seed": seed}  # fmt: skip

    episodes = pd.DataFrame(
        [
            ep(0.100, "success", 0, "matched"),  # a band's lower edge is in it
            ep(0.119, "pushed_short", 1, "matched"),
            ep(0.120, "never_touched", 0, "matched"),
            ep(0.159, "success", 0, "matched"),
            ep(0.135, "never_touched", 0),  # a human-free model has no style: "-"
        ]
    )
    lines = "\n".join(offset_markdown(episodes, ["style", "direction"])).splitlines()
    rows = [line for line in lines if line.startswith("| MT-π")]
    assert rows == [
        "| MT-π | - | left | [12, 14) | 1 | 1 | 0 | 0 |",
        "| MT-π | matched | left | [10, 12) | 2 | 0 | 1 | 1 |",
        "| MT-π | matched | left | [12, 14) | 1 | 1 | 0 | 0 |",
        "| MT-π | matched | left | [14, 16) | 1 | 0 | 0 | 1 |",
    ]
    assert lines[-6].endswith("| door open, cm | scenes | never_touched | pushed_short | success |")
    assert offset_markdown(episodes.drop(columns="door_offset"), ["direction"]) == []


def test_each_cells_outcomes_are_counted_over_its_seeds_successes_first():
    import pandas as pd

    from mtpi.analysis.report import outcomes_markdown

    def ep(method, robot, outcome, seed):
        return {"method": method, "data.robot_demos": robot, "outcome": outcome, "seed": seed}

    episodes = pd.DataFrame(
        [
            ep("DP", 5, "never_grasped", 0),
            ep("DP", 5, "never_grasped", 1),  # another seed of the same cell: counted with it
            ep("DP", 5, "dropped", 1),
            ep("MT-π", 5, "success", 0),
            ep("MT-π", 5, "never_grasped", 0),
            ep("MT-π", 10, "dropped", 2),
        ]
    )
    lines = outcomes_markdown(episodes, ["data.robot_demos"])
    header = "| method | data.robot_demos | scenes | success | never_grasped | dropped |"
    assert lines[-1].splitlines() == [
        header,  # success first, then the failures by how often they occur (3, then 2)
        "|---|---|---|---|---|---|",
        "| DP | 5 | 3 | 0 | 2 | 1 |",
        "| MT-π | 5 | 2 | 1 | 1 | 0 |",
        "| MT-π | 10 | 1 | 0 | 0 | 1 |",
    ]
    # a key that only some cells have (a number, missing elsewhere) is "-" where it is missing
    tau = episodes.assign(tau=[None, None, None, 0.5, 0.5, 0.5])
    assert outcomes_markdown(tau, ["tau"])[-1].splitlines()[2:] == [
        "| DP | - | 3 | 0 | 2 | 1 |",
        "| MT-π | 0.5 | 3 | 1 | 1 | 1 |",
    ]
    assert outcomes_markdown(episodes.assign(outcome=None), ["data.robot_demos"]) == []


def test_a_record_says_how_the_human_video_of_a_task_without_a_grasp_was_labelled():
    """The drawer's H+R jobs trained before grasp labels were kept to the tasks that grasp are
    marked "every task" (their configs lack ``prehensile_only``); a serve record, where the rule
    changes nothing, has no such mark."""
    from mtpi.analysis.report import provenance_markdown
    from mtpi.analysis.sweep import load_sweep

    results = Path(__file__).resolve().parents[1] / "analysis" / "results"
    old = load_sweep(results / "demo_style_mini_mask_labels")
    assert set(old["human_grasp_labels"]) == {"every task"}
    assert "- human grasp labels (`grasp_label.prehensile_only`): every task" in (
        provenance_markdown(old)
    )
    serve = load_sweep(results / "heatmap_mini")
    assert "human_grasp_labels" not in serve or serve["human_grasp_labels"].isna().all()
    assert not any("grasp labels" in line for line in provenance_markdown(serve))
    # and where its hand started: configs without ``start_at_robot_rest`` entered at its own pose
    assert set(old["human_start"]) == {"the hand's entry"}
    assert set(old["human_follow_tau"]) == {"0 s"}
    assert "- where the hand's demos start (`style.start_at_robot_rest`): the hand's entry" in (
        provenance_markdown(serve)
    )


def test_training_segments_add_up_the_processes_of_a_resumed_run(tmp_path):
    """time_s restarts at 0 in each process that trained a run: a run killed at 30 s and
    resumed for 20 s trained 50 s; a cut last line is skipped."""
    from mtpi.analysis.sweep import training_segments

    lines = [{"step": 1, "time_s": 10.0}, {"step": 2, "time_s": 30.0}, {"step": 2, "x": 1},
             {"step": 3, "time_s": 5.0}, {"step": 4, "time_s": 20.0}]  # fmt: skip
    path = tmp_path / "metrics.jsonl"
    path.write_text("\n".join(json.dumps(r) for r in lines) + '\n{"step": 5, "ti')
    assert training_segments(path) == [30.0, 20.0]
    assert training_segments(tmp_path / "none.jsonl") == []


def test_a_protocols_paired_table_calls_nothing_established():
    """In a protocol's record the claims are decided by its Holm-corrected tests; the paired
    tables' uncorrected t-test keeps its p but never says established there."""
    from mtpi.analysis.report import protocol_note, seed_level

    row = {"per_seed": [6.0, 12.0, 8.0], "seeds": 3, "seed_p": 0.039, "sign_flip_p": 0.25,
           "established": True, "verdict": "established"}  # fmt: skip
    assert seed_level(row).endswith("**established**")
    assert "established**" not in seed_level(row, "heatmap")
    assert "t p 0.039" in seed_level(row, "heatmap") and "Holm" in seed_level(row, "heatmap")
    assert protocol_note(None) == "" and "protocols/heatmap.md" in protocol_note("heatmap")


def test_the_cost_table_adds_up_each_jobs_hours_and_the_sweeps_total():
    import pandas as pd

    from mtpi.analysis.cost import cost_markdown

    ok = pd.DataFrame(
        {
            "job": ["a", "b", "c"],
            "method": ["MT-π", "DP", "MT-π"],
            "data.robot_demos": [5, 5, 10],
            "seed": [1, 0, 0],
            "train_starts": [2, 1, 1],
            "train_log_s": [3600.0, 1800.0, 1800.0],
            "wall_total_s": [5400.0, 2700.0, 3600.0],
            "core_total_s": [1800.0, 900.0, 3600.0],
        }
    )
    lines = cost_markdown(ok, ["data.robot_demos"])
    # per method, then per job sorted by method and coordinates
    assert "| DP | 1 | 0.50 | 0.75 | 0.25 |" in lines
    assert "| MT-π | 2 | 1.50 | 2.50 | 1.50 |" in lines
    jobs = [line for line in lines if line.startswith("| MT-π | ") and line.count("|") == 8]
    assert jobs == [
        "| MT-π | 5 | 1 | 2 | 1.00 | 1.50 | 0.50 |",
        "| MT-π | 10 | 0 | 1 | 0.50 | 1.00 | 1.00 |",
    ]
    assert lines[-1] == (
        "In all, 3 finished jobs: 2.00 h of training over every start; their last processes "
        "3.25 wall hours and 1.75 core hours."
    )
    assert not any("chip" in line for line in lines)  # one machine class: nothing to tell apart
    # a campaign over two machine classes names each job's chip
    mixed = ok.assign(cpu_model=["EPYC (no AVX-512)", "EPYC (AVX-512)", "EPYC (AVX-512)"])
    jobs = [line for line in cost_markdown(mixed, ["data.robot_demos"]) if "| 5 | 1 | 2 |" in line]
    assert jobs == ["| MT-π | 5 | 1 | 2 | 1.00 | 1.50 | 0.50 | EPYC (no AVX-512) |"]
    # records from before the costs were kept: no table rather than a table of dashes
    assert cost_markdown(ok.assign(core_total_s=float("nan")), ["data.robot_demos"]) == []


def test_job_files_parse_with_libyaml_as_with_pyyaml():
    """The sweep loader's fast parser reads a committed record's Hydra files as yaml.safe_load."""
    import yaml

    from mtpi.analysis.sweep import _read_yaml

    record = Path(__file__).resolve().parents[1] / "analysis" / "results" / "heatmap_mini"
    files = sorted(record.glob("*/.hydra/*.yaml"))
    assert len(files) >= 3 * 8  # overrides, hydra and config of each of its jobs
    for f in files:
        assert _read_yaml(f) == yaml.safe_load(f.read_text()), f
