"""The entry points' schemas, registered with Hydra's ConfigStore so typos fail loudly.

Each schema lives beside the code that uses it, torch-free (``sim/config.py``,
``data/config.py``, ``control/config.py``, ``models/config.py``, ``training/config.py``,
``evaluation/config.py``); this module adds ``mtpi.run``'s (``RunConfig``: collect -> train ->
evaluate), registers the four entry points' schemas and the built-in policies'
(group ``policy_schema``, beside each policy: ``mtpi/policies/NAME/config.py``) and turns a
composed config into checked dataclasses (``typed``). Each entry point's yaml in ``conf/``
starts from one of them, each ``conf/policy/NAME.yaml`` from its policy's; group files
(``task/``, ``embodiment/``, ...) are merged onto the typed fields and validated.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore

from mtpi.core.typed import typed
from mtpi.data.config import CollectConfig
from mtpi.evaluation.config import EvalConfig
from mtpi.policies.act.config import ACTConfig
from mtpi.policies.diffusion_policy.config import DiffusionPolicyConfig
from mtpi.policies.mtpi.config import MTPiConfig
from mtpi.policies.oracle.config import OracleConfig
from mtpi.resolvers import register_resolvers
from mtpi.training.config import TrainConfig

# each conf/policy/NAME.yaml starts from its schema (``defaults: [/policy_schema@_here_: NAME,
# _self_]``, a group of its own so that ``policy=`` offers no schema): its
# policy's arguments and their defaults, so a yaml sets only what differs, ``policy.X=...`` needs
# no ``+`` and a misspelt key fails as the config is composed. Keys and defaults only: the fields
# are ``Any``, the constructor's annotations their types (``registry.check_arguments``), as a
# typed field would convert what that check refuses (3 given to a str field becomes '3').
POLICY_SCHEMAS = {
    "act": ACTConfig,
    "dp": DiffusionPolicyConfig,
    "mtpi": MTPiConfig,
    "oracle": OracleConfig,
}


@dataclass
class RunCollectConfig:
    """What ``mtpi.run`` collects when a store is missing: one collect config per embodiment
    (``conf/run.yaml`` points their task and store at the run's ``task`` and ``data.*_path``)."""

    robot: CollectConfig = field(default_factory=CollectConfig)
    human: CollectConfig = field(default_factory=CollectConfig)


@dataclass
class RunConfig(TrainConfig):
    """``mtpi.run``: collect (if missing) -> train -> evaluate -> report, in ``out``."""

    collect: RunCollectConfig = field(default_factory=RunCollectConfig)
    evaluate: EvalConfig = field(default_factory=EvalConfig)  # its checkpoint: the trained one
    cache_dir: str = (
        "data/cache"  # the stores ${mtpi.store:collect.robot} names (data/store_key.py)
    )
    progress: bool = True


def register() -> None:
    """The schemas in Hydra's ConfigStore, and the ``${mtpi.*:...}`` resolvers
    (``mtpi.resolvers``)."""
    register_resolvers()
    cs = ConfigStore.instance()
    cs.store(name="collect_schema", node=CollectConfig)
    cs.store(name="eval_schema", node=EvalConfig)
    cs.store(name="train_schema", node=TrainConfig)
    cs.store(name="run_schema", node=RunConfig)
    for name, schema in POLICY_SCHEMAS.items():
        cs.store(group="policy_schema", name=name, node=schema)


__all__ = ["CollectConfig", "EvalConfig", "RunConfig", "TrainConfig", "register", "typed"]
