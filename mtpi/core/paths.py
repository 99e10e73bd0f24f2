"""Where the repository's own files are: its root and the config tree mtpi's commands compose."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CONF = REPO / "conf"  # conf/run.yaml, conf/eval.yaml, ... and their groups


def group_options(group: str, conf: Path = CONF) -> list[str]:
    """The options of a config group, sorted (``conf/<group>/*.yaml``; ``group`` "": the
    configs at the top of ``conf``)."""
    return sorted(p.stem for p in (conf / group).glob("*.yaml"))
