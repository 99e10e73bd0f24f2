"""Pre-registered protocols: the scenes a reported result is measured on (``split=final``) are
evaluated only by a job that names a protocol committed before it ran, from committed code.

    evaluate.protocol=heatmap   ->  docs/results/protocols/heatmap.md of the evaluating checkout

Everything exploratory runs on ``dev``. ``test`` (the stream of the records made before the
protocols) still runs without a protocol, and its record says ``"protocol": null``
(exploratory); ``final`` refuses to.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

from mtpi.core.errors import UserError
from mtpi.core.seeds import PROTOCOL_SPLITS

PROTOCOLS = Path("docs") / "results" / "protocols"  # relative to the checkout's root
DRAFT = "Status: draft"  # a line of a protocol not yet in force: no job may run under it


def require_protocol(split: str, protocol: str | None) -> None:
    """Refuse (``UserError``) a split kept for protocols where none is named (the config's
    check; whether the protocol and the code are committed is ``check_protocol``'s, at a job's
    start)."""
    if protocol is None and split in PROTOCOL_SPLITS:
        raise UserError(
            f"split={split} is kept for the runs of a committed protocol ({PROTOCOLS}/NAME.md):"
            " explore on split=dev, or name the protocol (evaluate.protocol=NAME)"
        )


def check_protocol(split: str, protocol: str | None, code: dict) -> dict | None:
    """The ``protocol`` entry of an evaluation's record: ``{"name", "file", "commit"}`` (the last
    commit of the protocol file) or None for an exploratory evaluation; raises ``UserError``
    where the split needs a protocol and none is named, or the protocol or the code is not
    committed. ``code``: ``core.provenance.code_version()`` of the evaluating package."""
    require_protocol(split, protocol)
    if protocol is None:
        return None
    root = Path(code["path"]).parent
    rel = PROTOCOLS / f"{protocol}.md"
    if not (root / rel).is_file():
        raise UserError(
            f"protocol={protocol}: no {rel} in {root}; write and commit the protocol before its"
            " first job"
        )
    if code.get("commit") is None or code.get("dirty") is not False:
        raise UserError(
            f"protocol={protocol}: the code in {code['path']} has uncommitted changes (or no"
            " commit); a protocol job runs from a commit: run it from a clean worktree"
            " (git worktree add)"
        )
    if any(line.strip().strip("*_ ") == DRAFT for line in (root / rel).read_text().splitlines()):
        raise UserError(
            f"protocol={protocol}: {rel} is a draft (its line {DRAFT!r}); finish it, remove the"
            " line and commit it before its first job"
        )
    commit = _git(root, "log", "-1", "--format=%H", "--", str(rel))
    if not commit or _git(root, "status", "--porcelain", "--", str(rel)):
        raise UserError(
            f"protocol={protocol}: {rel} is not committed as it is; commit it before its first job"
        )
    return {"name": protocol, "file": str(rel), "commit": commit}


def _git(root: Path, *args: str) -> str:
    done = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else ""
