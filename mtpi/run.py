"""One configuration end to end: collect (if missing) -> train -> closed-loop eval -> report.

    python -m mtpi.run experiment=quickstart
    python -m mtpi.run experiment=quickstart loss=kl data.human_demos=50   # any train override

Its config composes the collect, train and eval configs (``collect.robot``, ``collect.human``,
``evaluate``), so sweeps can launch it per configuration. In ``out``: ``train/`` (checkpoint,
metrics), ``eval/results.json`` and ``eval/plans.png`` (the policy's predicted tracks on both
views at successive plans of the first test scene), ``results.json`` (everything a sweep table
needs) and ``report.md``. Re-running with ``out=DIR resume=true`` continues an interrupted run.
The work is ``mtpi.experiment.run_experiment``.
"""

from __future__ import annotations

from omegaconf import DictConfig

from mtpi.cli import config_choices, entry_point, hydra_overrides, sweep_params

# the groups conf/run.yaml mounts under evaluate, by the names mtpi.eval gives them
ALIASES = {"control": "control@evaluate.control", "perturb": "perturb@evaluate.perturb"}


@entry_point("run", aliases=ALIASES)
def main(cfg: DictConfig) -> None:
    from mtpi.config import typed
    from mtpi.experiment import run_experiment

    run_experiment(typed(cfg), hydra_overrides(), config_choices(), sweep_params())


if __name__ == "__main__":
    main()
