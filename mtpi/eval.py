"""Evaluate a policy in closed loop on the robot.

    python -m mtpi.eval policy=oracle task=lift num_episodes=20 [policy.noise_px=2]
    python -m mtpi.eval checkpoint=PATH task=lift num_episodes=50 [video=true] [workers=2]
    python -m mtpi.eval checkpoint=PATH task=serve 'episodes=[3,17]' video=true   # two scenes again

Writes ``results.json`` (success rate, per-episode success / outcome / length / seed, outcome
counts, timing per stage) and, with ``video=true``, ``videos/episode_NNN.mp4`` into the Hydra
run dir. The work is ``mtpi.evaluation.job.run_eval``.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from mtpi.cli import config_choices, entry_point, hydra_overrides, run_dir
from mtpi.core.paths import group_options


@entry_point("eval")
def main(cfg: DictConfig) -> None:
    from mtpi.config import typed
    from mtpi.core.errors import UserError, unknown_option
    from mtpi.core.records import finished
    from mtpi.evaluation.job import run_eval

    ecfg, out, policy = typed(cfg), Path(run_dir()), config_choices().get("policy")
    if ecfg.policy is None and policy:  # conf/eval.yaml's policy is optional: Hydra skips it
        raise UserError(unknown_option("policy", policy, group_options("policy")))
    if ecfg.resume and finished(out):
        print(f"{out}: this evaluation already finished (resume=true); nothing to do")
        return
    run_eval(ecfg, out, hydra_overrides(), config_choices())


if __name__ == "__main__":
    main()
