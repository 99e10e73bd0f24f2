"""Every ``python -m mtpi...`` command in README.md and docs/*.md works as written: a Hydra
entry point's command composes into its typed config (with the options in ``[...]`` and the
first of each ``a|b`` choice), any other module answers ``--help``. A renamed group, key or
module fails here, not for a user."""

from __future__ import annotations

import contextlib
import importlib
import io
import re
import shlex
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from mtpi.cli import expand_alias
from mtpi.config import register
from mtpi.run import ALIASES

ROOT = Path(__file__).resolve().parents[1]
CONF, SWEEPS = ROOT / "conf", ROOT / "sweeps"
HYDRA = {"mtpi.run": "run", "mtpi.train": "train", "mtpi.eval": "eval", "mtpi.collect": "collect"}
# values a run has only inside Hydra's job (its output dir, a sweep's job name)
INSIDE_A_JOB = ["out=/tmp/mtpi-docs-test"]
SWEEP_LOGGER = ["logger.group=test", "logger.run_name=test", "logger.tags=[test]"]
COMMAND = re.compile(r"python -m (mtpi(?:\.\w+)+)([^`\n#;]*)")


def documented_commands() -> list[tuple[str, str, str]]:
    """(file, module, its arguments) of each distinct command in the docs."""
    found = {}
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = re.sub(r"\\\n\s*", " ", path.read_text())  # continued lines
        for module, args in COMMAND.findall(text):
            found.setdefault((module, args.strip()), path.name)
    return [(f, m, a) for (m, a), f in sorted(found.items())]


def arguments(args: str) -> list[str]:
    """The tokens of a documented command: ``[...]`` options included, ``a|b`` read as ``a``,
    ``...``, ``--multirun`` and the launcher's ``hydra/...`` / ``hydra.launcher`` settings left
    out."""
    args = re.sub(r"(?<![=\w'\"])\[|\](?=\s|$)", " ", args)
    tokens = []
    for token in shlex.split(args):
        key, sep, value = token.partition("=")
        if token in ("...", "--multirun", "-m") or token.startswith(
            ("hydra/", "hydra.launcher", "hydra.sweeper")
        ):
            continue
        if sep and "|" in value and not value.startswith(("'", '"', "[", "{")):
            token = f"{key}={value.split('|')[0]}"
        tokens.append(token)
    return tokens


def compose_command(module: str, tokens: list[str]):
    config_dir, name, overrides = CONF, HYDRA[module], []
    it = iter(tokens)
    for token in it:
        if token == "--config-dir":
            config_dir = ROOT / next(it)
        elif token == "--config-name":
            name = next(it)
        else:
            overrides.append(expand_alias(token, ALIASES) if module == "mtpi.run" else token)
    search = [] if config_dir == CONF else [f"hydra.searchpath=[file://{CONF}]"]
    extra = INSIDE_A_JOB if module in ("mtpi.run", "mtpi.train") else []
    extra += SWEEP_LOGGER if config_dir == SWEEPS and module == "mtpi.run" else []
    register()
    with initialize_config_dir(str(config_dir), version_base="1.3"):
        return compose(name, overrides=search + extra + overrides)


COMMANDS = [c for c in documented_commands() if c[1] != "mtpi.X"]


def test_the_docs_have_commands_of_every_entry_point():
    modules = {m for _, m, _ in COMMANDS}
    assert set(HYDRA) <= modules and "mtpi.analysis.report" in modules


@pytest.mark.parametrize("file, module, args", COMMANDS, ids=lambda x: str(x)[:60])
def test_a_documented_command_works(file, module, args):
    if module in HYDRA:
        cfg = compose_command(module, arguments(args))
        OmegaConf.to_object(cfg)  # the typed schema: a wrong key or value fails here
        return
    main = getattr(importlib.import_module(module), "main", None)
    assert main is not None, f"{file}: {module} has no main()"
    with contextlib.redirect_stdout(io.StringIO()), pytest.raises(SystemExit) as done:
        main(["--help"])
    assert done.value.code == 0, f"{file}: python -m {module} --help failed"


def test_a_renamed_group_fails_the_check():
    """What a stale doc would meet: a group or key that no longer exists."""
    with pytest.raises(Exception, match="sixdof_old|control"):
        compose_command("mtpi.run", arguments("experiment=quickstart control=sixdof_old"))
    assert arguments("a=1 [task=lift|serve] [b=2 c=3] 'episodes=[3,17]' ...") == [
        "a=1", "task=lift", "b=2", "c=3", "episodes=[3,17]"
    ]  # fmt: skip


def _slug(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def test_every_relative_link_and_anchor_in_the_docs_resolves():
    docs = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").rglob("*.md"))]
    broken = []
    for doc in docs:
        for target, anchor in re.findall(r"\]\(([^)#\s]*)(?:#([^)\s]*))?\)", doc.read_text()):
            if target.startswith(("http://", "https://", "mailto:")):
                continue
            path = (doc.parent / target) if target else doc
            if not path.exists():
                broken.append(f"{doc.name}: {target}")
            elif anchor and path.suffix == ".md":
                headings = re.findall(r"^#+ (.*)$", path.read_text(), flags=re.M)
                if anchor not in {_slug(h) for h in headings}:
                    broken.append(f"{doc.name}: {target}#{anchor}")
    assert not broken, broken
