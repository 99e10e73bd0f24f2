"""Which classes a policy config read from a file may build: the policy registry.

A policy is one of the ``_target_``s of ``conf/policy/`` (``policy=mtpi|dp|act|oracle``); its
parts (``encoder``, ``backbone``, the retargeter of ``retarget``) are ``_target_``s of those groups.
A class of your own is registered by a yaml in the group (``conf/policy/mine.yaml``), from
Python by ``register_policy("mypkg.MyPolicy")`` / ``register_component("mypkg.MyEncoder")``, or
from the command line by a module that makes those calls: ``MTPI_PLUGINS=mypkg.register
python -m mtpi.run policy._target_=mypkg.MyPolicy ...`` (every entry point imports it first).

    check_stored_policy(cfg, source)   # one-line UserError for anything else
    policy = build_policy(cfg, source) # checked, then instantiate_policy
    spec = declared_spec(target)       # its PolicySpec (config.py beside the class), nothing built

A checkpoint's ``policy_config`` is built only through ``build_policy``: a ``_target_`` outside
the registry (``os.system``, ``shutil.rmtree``, ...) is refused before anything is instantiated.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import types
import typing

import yaml

from mtpi.core.errors import UserError
from mtpi.core.paths import CONF
from mtpi.policies.base import PolicySpec

POLICY_GROUP = "policy"
COMPONENT_GROUPS = ("encoder", "backbone", "retarget")
_registered: dict[str, set[str]] = {"policy": set(), "component": set()}


def register_policy(target: str) -> None:
    """Allow ``target`` (``"package.module.Class"``) as the policy a checkpoint builds."""
    _registered["policy"].add(target)


def register_component(target: str) -> None:
    """Allow ``target`` as a part inside a policy config (an encoder, a backbone, ...)."""
    _registered["component"].add(target)


PLUGINS_ENV = "MTPI_PLUGINS"  # modules of your own to import first: they register their classes


def load_plugins(names: str | None = None) -> list[str]:
    """Import each module of ``names`` (comma-separated; default ``$MTPI_PLUGINS``), so that
    the ``register_policy`` / ``register_component`` calls they make at import take effect;
    returns the modules imported. A module that cannot be imported is a one-line ``UserError``."""
    import os

    names = os.environ.get(PLUGINS_ENV, "") if names is None else names
    modules = [n.strip() for n in names.split(",") if n.strip()]
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError as e:
            raise UserError(
                f"{PLUGINS_ENV}={names}: cannot import {name} ({e}); name modules importable"
                " from here (pip install -e your package, or set PYTHONPATH)"
            ) from e
    return modules


def _targets(node) -> list[str]:
    if isinstance(node, dict):
        own = [node["_target_"]] if isinstance(node.get("_target_"), str) else []
        return own + [t for v in node.values() for t in _targets(v)]
    if isinstance(node, list):
        return [t for v in node for t in _targets(v)]
    return []


@functools.cache
def _group_targets(group: str) -> frozenset[str]:
    """Every ``_target_`` in the yaml files of ``conf/<group>/``."""
    found = set()
    for f in sorted((CONF / group).glob("*.yaml")):
        found.update(_targets(yaml.safe_load(f.read_text()) or {}))
    return frozenset(found)


def policy_targets() -> frozenset[str]:
    return _group_targets(POLICY_GROUP) | _registered["policy"]


def component_targets() -> frozenset[str]:
    parts = (_group_targets(g) for g in COMPONENT_GROUPS)
    return frozenset().union(*parts) | _registered["component"]


def _walk(node, path: str):
    """``(path, key, value)`` of every dict entry and list item below ``node``."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield path, k, v
            yield from _walk(v, f"{path}.{k}" if path else str(k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield path, i, v
            yield from _walk(v, f"{path}[{i}]")


def check_policy_config(cfg, source: str) -> None:
    """Refuse (one-line ``UserError``) a policy config whose ``_target_`` is not a registered
    policy, any part of which names an unregistered class, or which holds an interpolation."""
    allowed = (
        "the policies of conf/policy/ or those given to mtpi.policies.registry.register_policy"
    )
    if not isinstance(cfg, dict) or cfg.get("_target_") not in policy_targets():
        target = cfg.get("_target_") if isinstance(cfg, dict) else None
        raise UserError(
            f"{source} names policy {target!r}, which is not a registered policy ({allowed}); "
            "nothing was built"
        )
    parts = component_targets()
    for path, key, value in _walk(cfg, "policy"):
        nested = path != "policy"  # the top _target_ is the policy, checked above
        if key == "_target_" and nested and value not in parts:
            raise UserError(
                f"{source} names {value!r} at {path}, which is not a registered policy part "
                f"(the classes of conf/{{{','.join(COMPONENT_GROUPS)}}}/ or those given to "
                "mtpi.policies.registry.register_component); nothing was built"
            )
        if isinstance(value, str) and "${" in value:
            raise UserError(
                f"{source} holds an interpolation at {path}.{key} ({value!r}); a stored policy "
                "config is plain values only; nothing was built"
            )


def check_stored_policy(cfg: dict, source: str) -> None:
    """A policy config read from a file (``source`` names it in errors): registered targets and
    plain values only (``check_policy_config``), and arguments its classes take
    (``check_arguments``)."""
    check_policy_config(cfg, source)
    check_arguments(cfg, source)


def build_policy(cfg: dict, source: str):
    """The policy of a config read from a file (``source`` names it in errors), checked first."""
    check_stored_policy(cfg, source)
    return instantiate_policy(cfg)


def instantiate_policy(cfg):
    """``hydra.utils.instantiate`` of a policy config whose arguments were checked; a policy's
    own ValueError on an argument's value (``policy.style=fancy``) is a one-line ``UserError``."""
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    try:
        return instantiate(cfg)
    except InstantiationException as e:
        if isinstance(e.__cause__, ValueError):
            raise UserError(str(e.__cause__)) from None
        raise


def declared_spec(target: str) -> PolicySpec:
    """The ``PolicySpec`` a registered policy declares (its label, whom it learns from, what it
    predicts) as ``SPEC`` in the ``config`` module beside its class (``mtpi.policies.act.ACTPolicy``
    -> ``mtpi.policies.act.config``), read without building or importing the class: how a sweep
    skips a job and a table names a method. A ``target`` outside the registry is refused
    (one-line ``UserError``), nothing imported."""
    if target not in policy_targets():
        raise UserError(
            f"policy {target!r} is not a registered policy (the policies of conf/policy/ or "
            "those given to mtpi.policies.registry.register_policy)"
        )
    package = target.rpartition(".")[0]
    try:
        spec = importlib.import_module(f"{package}.config").SPEC
    except (ModuleNotFoundError, AttributeError):
        raise UserError(
            f"policy {target!r} declares no spec: a policy's folder holds config.py with "
            f"SPEC = mtpi.policies.base.PolicySpec(...) ({package}.config)"
        ) from None
    return spec


_SIMPLE = (bool, int, float, str)


def _accepts(hint, value) -> bool:
    """Whether ``value`` (from a config) fits the annotation ``hint``; hints other than simple
    types, their unions with None, and tuples / lists of them are not checked (True)."""
    if hint is typing.Any or (value is None and hint is type(None)):
        return True
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):  # an unchecked member accepts anything
        return any(_accepts(a, value) for a in args)
    if origin in (tuple, list):
        item = args[0] if args else typing.Any
        return isinstance(value, list | tuple) and all(_accepts(item, v) for v in value)
    if hint in _SIMPLE:
        if hint is float:
            return isinstance(value, int | float) and not isinstance(value, bool)
        if hint is int:
            return isinstance(value, int) and not isinstance(value, bool)
        return isinstance(value, hint)
    return True


def check_arguments(cfg: dict, source: str | None = None) -> None:
    """Refuse (one-line ``UserError``) a policy config with a key its class's constructor does
    not take, or a value of the wrong type for an annotated simple argument (``policy.d_model=
    abc``), in the policy and in each of its ``_target_`` parts (``policy.encoder``,
    ``policy.backbone``, ...): a constructor's signature is its schema, its annotations the only
    types (a built-in policy's keys and defaults: its config dataclass, which its constructor's
    defaults read; ``mtpi.config.POLICY_SCHEMAS``). ``source``: where the config comes from
    (``checkpoint PATH``), named first."""
    _check_arguments(cfg, "policy", f"{source}: " if source else "")


def _signature(target: str, where: str) -> tuple[str, dict, dict]:
    """``(name, parameters, type hints)`` of the class or function ``target`` builds with."""
    from hydra.utils import get_object

    try:
        obj = get_object(target)
    except Exception as e:  # an unimportable module or a missing attribute
        why = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise UserError(f"{where}._target_={target!r} cannot be imported ({why})") from None
    fn = obj.__init__ if isinstance(obj, type) else obj
    try:
        hints = typing.get_type_hints(fn)
    except Exception:  # an annotation that does not resolve: its types go unchecked
        hints = {}
    params = dict(inspect.signature(fn).parameters)
    params.pop("self", None)
    return getattr(obj, "__name__", target), params, hints


def _check_arguments(cfg, path: str, prefix: str) -> None:
    """``check_arguments`` of the component at ``path`` (``policy.encoder``), then its parts."""
    from omegaconf import DictConfig, ListConfig, OmegaConf

    name, params, hints = _signature(cfg["_target_"], f"{prefix}{path}")
    takes_any = any(p.kind is p.VAR_KEYWORD for p in params.values())
    for key, value in cfg.items():
        if key.startswith("_") and key.endswith("_"):
            continue  # _target_, _partial_, ...
        if key not in params and not takes_any:
            known = ", ".join(params)
            raise UserError(
                f"{prefix}{path}.{key} is not an argument of {name} (its arguments: {known})"
            )
        if isinstance(value, DictConfig | ListConfig):
            value = OmegaConf.to_container(value, resolve=True)
        if isinstance(value, dict) and "_target_" in value:
            _check_arguments(value, f"{path}.{key}", prefix)
            continue
        for i, item in enumerate(value if isinstance(value, list) else []):
            if isinstance(item, dict) and "_target_" in item:
                _check_arguments(item, f"{path}.{key}[{i}]", prefix)
        if key in hints and not _accepts(hints[key], value):
            raise UserError(
                f"{prefix}{path}.{key}={value!r} does not fit {name}'s argument {key}: {hints[key]}"
            )
