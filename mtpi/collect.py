"""Collect demonstrations into an episode store.

    python -m mtpi.collect task=lift embodiment=human num_episodes=20 seed=0 out=data/lift_human

Re-running the same command resumes: episodes already in the store are kept and only the missing
ones are collected. The summary is printed and written to ``results.json`` in the run dir. The
work is ``mtpi.data.collection.collect``.
"""

from __future__ import annotations

import sys

from omegaconf import DictConfig

from mtpi.cli import entry_point, hydra_overrides, run_dir
from mtpi.core.records import write_record


@entry_point("collect")
def main(cfg: DictConfig) -> None:
    from mtpi.config import typed
    from mtpi.data.collection import collect, format_summary

    summary = collect(typed(cfg))
    print(format_summary(summary))
    result = {"status": "ok", "metrics": summary, "overrides": hydra_overrides()}
    write_record(run_dir(), "collect", result)
    if summary["failed_episodes"]:
        print(
            f"error: episodes {summary['failed_episodes']} failed after all retries",
            file=sys.stderr,
        )
        sys.exit(1)


if __name__ == "__main__":
    main()
