"""One configuration end to end: collect (if missing) -> train -> closed-loop eval -> report.

    result = run_experiment(cfg)   # cfg: a RunConfig (conf/run.yaml)

In ``cfg.out``: ``train/`` (checkpoint, metrics), ``eval/results.json`` and ``eval/plans.png``,
``results.json`` (everything a sweep table needs) and ``report.md``.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from pathlib import Path

from mtpi.config import RunConfig
from mtpi.core.errors import UserError
from mtpi.core.parallel import core_seconds
from mtpi.core.provenance import code_version, scheduler
from mtpi.core.records import finished, write_record
from mtpi.data.collection import collect, format_summary
from mtpi.evaluation.job import refuse_ignored_policy, run_eval
from mtpi.evaluation.protocol import check_protocol
from mtpi.policies.registry import declared_spec
from mtpi.run_report import write_report
from mtpi.training.pipeline import train

log = logging.getLogger(__name__)


def collect_missing(cfg: RunConfig) -> dict:
    """Fill the robot / human stores (``collect.robot.out`` = ``data.robot_path`` etc.) up to
    the episodes each asks for."""
    summaries = {}
    for emb, ccfg in (("robot", cfg.collect.robot), ("human", cfg.collect.human)):
        if ccfg.out is None or ccfg.num_episodes == 0 or getattr(cfg.data, f"{emb}_demos") == 0:
            continue
        summaries[emb] = collect(ccfg)
        log.info(format_summary(summaries[emb]))
        if summaries[emb]["failed_episodes"]:
            raise UserError(f"{emb} demonstrations {summaries[emb]['failed_episodes']} failed")
    return summaries


def human_free_twin(
    human_demos: int | None, overrides: list[str], sweep: dict[str, list[str]]
) -> str | None:
    """Why a job is the twin of another (None: it is not). A model trained without human demos
    (``data.human_demos=0``) does not depend on how they are made: where its sweep file varies
    that (a swept key naming ``collect.human``, e.g. the demonstrator's style), only the job at
    the key's first value trains; the others would train the same model. ``sweep``: the sweep
    file's parameters, key -> values."""
    if human_demos != 0:
        return None
    given = dict(o.lstrip("+~").split("=", 1) for o in overrides if "=" in o)
    for key, values in sweep.items():
        if "collect.human" in key and len(values) > 1 and given.get(key, values[0]) != values[0]:
            return (
                f"trained without human demos, it does not depend on {key}: its twin at "
                f"{key}={values[0]} is the cell"
            )
    return None


def skip_reason(cfg: RunConfig, overrides: list[str], sweep: dict[str, list[str]]) -> str | None:
    """Why a sweep's job has nothing to train (None: it trains): a robot-only method (DP, ACT)
    in a human > 0 column (its human = 0 job is the cell), or a ``human_free_twin``."""
    target = cfg.policy["_target_"]
    if "human" not in declared_spec(target).learns_from and cfg.data.human_demos:
        return f"{target} learns from robot demos only"
    return human_free_twin(cfg.data.human_demos, overrides, sweep)


def run_experiment(
    cfg: RunConfig,
    overrides: list[str] | None = None,
    choices: dict[str, str] | None = None,
    sweep: dict[str, list[str]] | None = None,
) -> dict | None:
    """Collect, train, evaluate and report; returns ``results.json`` (None: already finished).
    A run that fails still writes ``results.json`` (``status: failed`` and the error) before the
    error propagates, so a sweep's tables show it. ``sweep``: the sweep file's parameters (key
    -> values), for the twins it skips (``human_free_twin``)."""
    out, choices = Path(cfg.out), choices or {}
    if cfg.resume and finished(out):
        log.info(f"{out}: this run already finished (see {out / 'report.md'}); nothing to do")
        return None
    why = skip_reason(cfg, overrides or [], sweep or {})
    if why:
        _record_status(cfg, overrides, choices, status="skipped", reason=why)
        log.info(f"{out}: skipped (data.human_demos={cfg.data.human_demos}): {why}")
        return None
    refuse_ignored_policy(
        cfg.evaluate.policy,
        overrides or [],
        "in mtpi.run: it evaluates the policy it trains (set policy.X=... to train it so)",
        where="evaluate.",
    )
    if cfg.evaluate.checkpoint is not None:
        raise UserError(
            f"evaluate.checkpoint={cfg.evaluate.checkpoint} has no effect in mtpi.run: it "
            "evaluates the checkpoint it trains (python -m mtpi.eval checkpoint=... evaluates "
            "another)"
        )
    try:
        # a protocol's job runs from committed code: refused here, before any training
        check_protocol(cfg.evaluate.split, cfg.evaluate.protocol, code_version())
        return _run(cfg, out, overrides, choices)
    except Exception as e:
        error = f"{type(e).__name__}: {e}".splitlines()[0]
        _record_status(cfg, overrides, choices, status="failed", error=error)
        raise


def _record_status(cfg: RunConfig, overrides, choices, **fields) -> None:
    """``results.json`` of a run that did not finish (skipped / failed), for the sweep tables."""
    record = {**fields, "overrides": overrides or [], "choices": choices, "task": cfg.task.name,
              "scheduler": scheduler()}  # fmt: skip
    write_record(cfg.out, "run", record)


def _run(cfg: RunConfig, out: Path, overrides: list[str] | None, choices: dict) -> dict:
    wall, cpu, t0, c0 = {}, {}, time.time(), core_seconds()
    collected = collect_missing(cfg)
    wall["collect"], cpu["collect"] = time.time() - t0, core_seconds() - c0
    progress = cfg.progress and cfg.trainer.progress  # progress=false: no bars anywhere
    train_cfg = dataclasses.replace(
        cfg, out=str(out / "train"), trainer=dataclasses.replace(cfg.trainer, progress=progress)
    )
    t0, c0 = time.time(), core_seconds()
    trained = train(train_cfg, overrides, choices)
    wall["train"], cpu["train"] = time.time() - t0, core_seconds() - c0
    ecfg = dataclasses.replace(cfg.evaluate, checkpoint=trained["checkpoint"])
    t0, c0 = time.time(), core_seconds()
    evaluation = run_eval(ecfg, out / "eval", overrides, choices, picture=True)
    wall["eval"], cpu["eval"] = time.time() - t0, core_seconds() - c0
    wall["total"] = sum(wall.values())
    result = {
        "status": "ok",
        "overrides": overrides or [],
        "choices": choices,
        "task": cfg.task.name,
        "metrics": {"success_rate": evaluation["success_rate"], **trained["metrics"]},
        "collect": collected,
        "train": {
            k: trained.get(k)
            for k in (
                "steps",
                "checkpoint",
                "device",
                "torch_threads",
                "torch_version",
                "cpu_capability",
                "cpu",
                "versions",
                "code",
                "data",
                "retargeter",
                "diagnostics",
            )
        },
        "eval_results": "eval/results.json",  # relative to the job's folder (a sweep can move)
        "scheduler": scheduler(),  # the cluster job (Slurm id, its log), if any
        "wall_s": wall,
        "core_s": cpu,  # CPU seconds of each stage, its worker processes included
    }
    write_record(out, "run", result)
    control = choices.get("control@evaluate.control", "custom")
    log.info(write_report(out, cfg, trained, evaluation, wall, control))
    log.info(f"report: {out / 'report.md'}")
    return result
