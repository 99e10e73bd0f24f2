"""Where a run's demonstrations live: one store per (task + options, embodiment, recording,
seed, count), so the jobs of a sweep that ask for the same demonstrations share one store, and
jobs that differ in any of these never mix.

    data.robot_path: ${mtpi.store:collect.robot}    (conf/run.yaml)
    -> data/cache/lift/robot_27x_seed0_1f3a9c2e

The hash covers the task (name, options, max_steps), its cameras and its revision
(``TaskSpec.revision``: a changed scene or plan), the embodiment (and its
demonstrator's style) and the recording settings;
the count and the seed are in the name too. Collection fills a store under a file lock
(``data/collection.py``), so parallel jobs wait for one another instead of collecting the same
episodes twice, and none reads a store while another writes it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json

from omegaconf import DictConfig, OmegaConf

RESOLVER = "mtpi.store"


def store_name(collect: dict) -> str:
    """``{task}/{embodiment}_{N}x_seed{S}_{hash8}`` of a collect config (as plain data); the
    hash also covers the task's calibrated views (``TaskSpec.cameras``) and its revision past
    the first (``TaskSpec.revision``)."""
    from mtpi.sim.tasks import task_spec

    task = collect["task"]["name"]
    keyed = {k: collect[k] for k in ("task", "embodiment", "record")}
    keyed["embodiment"] = _without_style_anchor(keyed["embodiment"])
    spec = task_spec(task)
    keyed["cameras"] = [dataclasses.asdict(c) for c in spec.cameras]
    if spec.revision > 1:  # a first revision is not in the key: its stores keep theirs
        keyed["revision"] = spec.revision
    digest = hashlib.sha256(json.dumps(keyed, sort_keys=True).encode()).hexdigest()[:8]
    emb = collect["embodiment"]["name"]
    return f"{task}/{emb}_{collect['num_episodes']}x_seed{collect['seed']}_{digest}"


def _without_style_anchor(embodiment: dict) -> dict:
    """The embodiment without its style's ``hand_anchor``: the anchor in effect is keyed once,
    as ``embodiment.hand_anchor`` (a store made before styles named one keeps its name)."""
    style = embodiment.get("style")
    if not isinstance(style, dict) or "hand_anchor" not in style:
        return embodiment
    return {**embodiment, "style": {k: v for k, v in style.items() if k != "hand_anchor"}}


def _resolve(key: str, *, _root_: DictConfig) -> str:
    """``${mtpi.store:collect.robot}``: the cache path of that collect node (under
    ``cache_dir``)."""
    node = OmegaConf.select(_root_, key, throw_on_missing=True)
    if node is None:
        raise ValueError(f"${{{RESOLVER}:{key}}}: there is no {key} in this config")
    plain = {
        k: OmegaConf.to_container(node[k], resolve=True) for k in ("task", "embodiment", "record")
    }
    plain.update(num_episodes=node.num_episodes, seed=node.seed)
    return f"{_root_.cache_dir}/{store_name(plain)}"


def register_resolver() -> None:
    if not OmegaConf.has_resolver(RESOLVER):
        OmegaConf.register_new_resolver(RESOLVER, _resolve)
