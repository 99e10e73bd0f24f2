"""Every config a user can launch composes, converts to its typed schema and builds its policy.

In the style of lightning-hydra-template's ``tests/test_configs.py``: each option of each config
group, each ``experiment/`` preset and each job of each file in ``sweeps/`` (the cartesian product
of its sweeper params) is composed with the entry point that uses it, turned into its dataclass
schema (``OmegaConf.to_object``: a misspelt key or a wrong type fails here), and the policy it
names is instantiated and run once on a tiny input (a training loss, or an oracle prediction's
shapes), so a broken combination fails in CI instead of hours into a sweep.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.utils import instantiate
from omegaconf import OmegaConf

from mtpi.config import register
from mtpi.training.pipeline import build_policy
from mtpi.training.shapes import example_batch

ROOT = Path(__file__).resolve().parents[1]
CONF, SWEEPS = ROOT / "conf", ROOT / "sweeps"
GROUPS = {d.name: sorted(p.stem for p in d.glob("*.yaml")) for d in CONF.iterdir() if d.is_dir()}
TRAINING_GROUPS = ("encoder", "backbone", "loss", "retarget", "logger", "task", "experiment")
OUT = ["out=/tmp/mtpi-config-test"]  # ${hydra:runtime.output_dir} has no value outside a run
# ... nor do the ${hydra:job...} names a sweep gives its wandb runs
SWEEP_LOGGER = ["logger.group=test", "logger.run_name=test", "logger.tags=[test]"]

register()


def composed(name: str, overrides: list[str], config_dir: Path = CONF):
    search = [] if config_dir == CONF else [f"hydra.searchpath=[file://{CONF}]"]
    with initialize_config_dir(str(config_dir), version_base="1.3"):
        return compose(name, overrides=search + overrides)


def check_training(cfg) -> None:
    """Typed schema, then the policy's loss on a batch of 2 samples of the configured shapes
    (track windows or action windows, as its spec asks)."""
    typed = OmegaConf.to_object(cfg)
    _, policy = build_policy(typed)  # as train() builds it
    batch = example_batch(policy, 2, cfg.data.image_size, cfg.data.horizon)
    losses = policy.compute_loss(batch, progress=0.5)
    assert torch.isfinite(losses["total"]) and losses["total"].requires_grad
    if policy.spec.predicts == "actions":
        assert not typed.retarget.enabled  # nothing to retarget without keypoints
        return
    for term in ("kl", "da"):  # the loss group's weights reach the policy
        assert (term in losses) == (cfg.loss[f"{term}_weight"] > 0)


def check_eval(cfg) -> None:
    typed = OmegaConf.to_object(cfg)  # runs ControlConfig's checks
    assert typed.control.rotation == cfg.control.rotation
    if cfg.policy is not None:
        policy = instantiate(OmegaConf.to_container(cfg.policy, resolve=True))
        assert policy.steps_per_track_step == cfg.control.steps_per_track_step


@pytest.mark.parametrize(
    "group, option",
    [(g, o) for g in TRAINING_GROUPS for o in GROUPS[g]]
    + [("policy", o) for o in GROUPS["policy"] if o != "oracle"],  # the oracle is not trained
    ids="{0[0]}={0[1]}".format,
)
def test_every_training_option_composes_and_builds(group, option):
    check_training(composed("train", [f"{group}={option}", *OUT]))


@pytest.mark.parametrize("experiment", GROUPS["experiment"])
@pytest.mark.parametrize("task", GROUPS["task"])
def test_every_run_preset_composes_for_every_task(experiment, task):
    cfg = composed("run", [f"experiment={experiment}", f"task={task}", *OUT])
    check_training(cfg)
    # the preset's data follow the task (the CPU presets' quickstart stores, else the cache's)
    assert f"{task}_robot" in cfg.data.robot_path or f"cache/{task}/robot_" in cfg.data.robot_path
    assert OmegaConf.to_object(cfg).evaluate.control.rotation in ("full", "yaw", "none")


@pytest.mark.parametrize("control", GROUPS["control"])
@pytest.mark.parametrize("task", GROUPS["task"])
def test_every_eval_option_composes(control, task):
    check_eval(composed("eval", [f"control={control}", f"task={task}", "policy=oracle"]))


@pytest.mark.parametrize("task", GROUPS["task"])
@pytest.mark.parametrize("embodiment", GROUPS["embodiment"])
@pytest.mark.parametrize("style", GROUPS["style"])
def test_every_collect_option_composes(task, embodiment, style):
    overrides = [f"task={task}", f"embodiment={embodiment}", f"style@embodiment.style={style}"]
    typed = OmegaConf.to_object(composed("collect", [*overrides, "out=/tmp/x"]))
    assert typed.task.name == task and typed.embodiment.name == embodiment
    assert typed.embodiment.style.name == style


def sweep_params(name: str) -> dict[str, list[str]]:
    """A sweep file's sweeper params, over the sweep files it is built on (its defaults)."""
    raw = OmegaConf.load(SWEEPS / f"{name}.yaml")
    base = entry_point(name)
    parent = raw.defaults[0]
    params = sweep_params(parent) if (SWEEPS / f"{parent}.yaml").exists() else {}
    for key, value in (raw.hydra.sweeper.params or {}).items():  # as Hydra parses them
        (override,) = OverridesParser.create().parse_overrides([f"{key}={value}"])
        values = (
            override.sweep_string_iterator()
            if override.is_sweep_override()
            else [override.get_value_element_as_str()]
        )
        params[key] = list(map(str, values))  # quoted where the value has commas
    assert base in ("train", "run", "eval")
    return params


def entry_point(name: str) -> str:
    """train, run or eval: the entry point a sweep file (or the one it extends) launches."""
    parent = OmegaConf.load(SWEEPS / f"{name}.yaml").defaults[0]
    return entry_point(parent) if (SWEEPS / f"{parent}.yaml").exists() else parent


def sweep_jobs() -> list[tuple[str, list[str]]]:
    """(sweep file, overrides of one job) for the jobs of every sweep in sweeps/: all of them
    up to 16, else every value of each parameter once (the others at their first value)."""
    jobs = []
    for path in sorted(SWEEPS.glob("*.yaml")):
        params = sweep_params(path.stem)
        keys, values = list(params), list(params.values())
        combos = list(itertools.product(*values))
        if len(combos) > 16:
            firsts = [v[0] for v in values]
            combos = {tuple(firsts)} | {
                tuple(firsts[:i] + [x] + firsts[i + 1 :]) for i, v in enumerate(values) for x in v
            }
        for combo in sorted(combos):
            jobs.append((path.stem, [f"{k}={v}" for k, v in zip(keys, combo, strict=True)]))
    return jobs


@pytest.mark.parametrize(
    "sweep, job", sweep_jobs(), ids=lambda x: x if isinstance(x, str) else ",".join(x)
)
def test_every_sweep_job_composes_and_builds(sweep, job):
    trains = entry_point(sweep) in ("train", "run")
    cfg = composed(sweep, job + (OUT + SWEEP_LOGGER if trains else []), SWEEPS)
    if "trainer" in cfg:  # a training / mtpi.run sweep
        check_training(cfg)
    else:
        check_eval(cfg)


def test_sweep_files_are_found():
    names = {s for s, _ in sweep_jobs()}
    assert {"oracle_noise", "heatmap", "heatmap_mini", "ablations_mini", "robustness"} <= names
    assert len(sweep_jobs()) >= 8 * 2


def test_typo_in_a_key_fails_at_composition():
    with pytest.raises(Exception, match="trainer.stesp|stesp"):
        composed("train", ["trainer.stesp=10", *OUT])


def test_oracle_predicts_the_configured_shapes():
    """The eval config's oracle builds and answers with (V, H, K, 2) tracks on a real scene."""
    from mtpi.policies.base import EpisodeContext, Observation
    from mtpi.sim.cameras import camera_params
    from mtpi.sim.tasks import make_env
    from mtpi.sim.tasks.spec import DEFAULT_CAMERAS

    cfg = composed("eval", ["task=lift", "policy=oracle"])
    policy = instantiate(OmegaConf.to_container(cfg.policy, resolve=True))
    env = make_env("lift", "robot")
    try:
        env.reset(seed=3)
        cams = [camera_params(env.mj_model, env.mj_data, c.name, 64, 64) for c in DEFAULT_CAMERAS]
        policy.reset(EpisodeContext("lift", 3, {}))
        pred = policy.predict(Observation(np.zeros((2, 64, 64, 3), np.uint8), None, cams, 0))
        assert np.asarray(pred.tracks).shape == (2, cfg.policy.horizon, 5, 2)
    finally:
        env.close()
        getattr(policy, "close", lambda: None)()


def test_the_configs_import_without_torch_or_the_simulator():
    """Composing and checking a config, and reading every task's declaration, needs neither
    (the layering contract of pyproject.toml checks the imports statically; this runs them)."""
    import subprocess
    import sys

    code = (
        "import sys, mtpi.config; from mtpi.config import register; register(); "
        "from mtpi.sim.tasks import task_names, task_spec; [task_spec(t) for t in task_names()]; "
        "print(sorted(m for m in ('torch', 'diffusers', 'robosuite', 'mujoco', 'cv2') "
        "if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize(
    "override, message",
    [
        ("policy.d_model=abc", "policy.d_model='abc' does not fit ACTPolicy's argument d_model"),
        ("policy.cameras=[cam_left,3]", "policy.cameras=\\['cam_left', 3\\] does not fit"),
    ],
)
def test_a_policy_argument_of_another_name_or_type_is_one_line(override, message):
    """The constructor's signature is the policy's schema: a key it does not take, or a value
    of another type than its annotation, is refused before anything is built."""
    from mtpi.config import typed
    from mtpi.core.errors import UserError

    cfg = typed(composed("train", ["experiment=quickstart_act", "out=x", override]))
    with pytest.raises(UserError, match=message):
        build_policy(cfg)


def test_a_policy_key_its_schema_lacks_fails_before_anything_is_built():
    """conf/policy/act.yaml starts from ACTConfig (mtpi/policies/act/config.py): a key the
    dataclass has no field for fails as the config is composed, and with ``+`` (which OmegaConf
    sets on a dataclass node, unread) when it becomes the typed config, as ``+trainer.stepz``."""
    from hydra.errors import ConfigCompositionException

    from mtpi.config import typed
    from mtpi.core.errors import UserError

    with pytest.raises(ConfigCompositionException, match="d_modle"):
        composed("train", ["experiment=quickstart_act", "out=x", "policy.d_modle=64"])
    cfg = composed("train", ["experiment=quickstart_act", "out=x", "+policy.d_modle=64"])
    with pytest.raises(UserError, match="policy.d_modle: policy has no key 'd_modle'"):
        typed(cfg)


def test_no_policy_default_is_spelled_twice():
    """A built-in policy's defaults are its config dataclass's (``mtpi.config.POLICY_SCHEMAS``):
    its fields are the constructor's arguments (MT-π's ``num_keypoints`` and ``retargeter``
    aside: the schema's K and the pipeline's), the constructor's defaults are theirs, and
    conf/policy/NAME.yaml starts from it and sets none of them to its default."""
    import dataclasses
    import inspect

    from hydra.utils import get_object

    from mtpi.config import POLICY_SCHEMAS

    assert sorted(POLICY_SCHEMAS) == GROUPS["policy"]
    for name, schema in POLICY_SCHEMAS.items():
        given = OmegaConf.to_container(OmegaConf.load(CONF / "policy" / f"{name}.yaml"))
        assert (
            given["defaults"][0] == {"/policy_schema@_here_": name}
            and given["defaults"][-1] == "_self_"
        )
        params = inspect.signature(get_object(given["_target_"])).parameters
        fields = {f.name: f.default for f in dataclasses.fields(schema)}
        assert set(params) - set(fields) <= {"num_keypoints", "retargeter"}, name
        for key, default in fields.items():
            if default == "???":  # MISSING: _target_ and the parts, which the yaml gives
                continue
            assert params[key].default is default, f"{name}: {key}"
            assert given.get(key, object()) != default, f"conf/policy/{name}.yaml: {key}"
