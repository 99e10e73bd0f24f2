"""Where the repository's own files are: its root and the config tree mtpi's commands compose."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CONF = REPO / "conf"  # conf/run.yaml, conf/eval.yaml, ... and their groups
