"""Hydra override strings (``data.robot_demos=5``, ``+extra=1``, ``~key``), read in one place."""

from __future__ import annotations


def split_override(item: str) -> tuple[str, str]:
    """``"+data.robot_demos=5"`` -> ``("data.robot_demos", "5")`` (the value as written)."""
    key, _, value = item.lstrip("+~").partition("=")
    return key, value


def override_dict(items: list[str]) -> dict[str, str]:
    """The overrides as ``{key: value}``, values as written."""
    return dict(split_override(item) for item in items)
