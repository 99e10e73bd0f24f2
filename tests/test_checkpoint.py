"""Checkpoints: what is saved is what is read, and opening a file runs no code from it."""

from __future__ import annotations

import math
import os
import pickle
import random
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from safetensors.torch import save_file

from mtpi.checkpoint import describe, main, upgrade
from mtpi.config import register, typed
from mtpi.core.checkpoint import (
    checkpoint_path,
    read_checkpoint,
    read_checkpoint_info,
    save_checkpoint,
)
from mtpi.core.errors import UserError
from mtpi.policies import registry
from mtpi.policies.learned import load_policy
from mtpi.training import pipeline
from mtpi.training.rng import rng_state
from tests.cli import run_cli

CONF = str(Path(__file__).resolve().parents[1] / "conf")
register()


class Payload:
    """Unpickling this runs ``touch MARKER``: the attack a shared .pt file can carry."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


def evil_pickle(path: Path, marker: Path) -> Path:
    torch.save({"policy_config": Payload(marker), "state_dict": {}, "task": "lift"}, path)
    return path


def unregistered(path: Path, marker: Path, where: str = "top") -> Path:
    """A well-formed checkpoint whose policy config would create MARKER if built (hydra's own
    blocklist of targets does not hold ``builtins.open``)."""
    bad = {"_target_": "builtins.open", "_args_": [str(marker), "w"]}
    cfg = bad if where == "top" else {"_target_": "mtpi.policies.oracle.OraclePolicy", "seed": bad}
    save_checkpoint(path, {"policy_config": cfg, "state_dict": {}, "task": "lift"})
    return path


def smoke_policy():
    """A real (untrained) MT-π of the smoke preset and the config it was built from."""
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(
            "train", overrides=["experiment=smoke", "data.robot_path=unused", "out=unused"]
        )
    torch.manual_seed(0)
    return pipeline.build_policy(typed(cfg))


def assert_same(a, b, path="payload"):
    """Equal values of the very same types (an OrderedDict reads back as a dict, in its order),
    tensors and arrays bit for bit with their dtype."""
    dicts = isinstance(a, dict) and isinstance(b, dict)
    assert dicts or type(a) is type(b), (path, type(a), type(b))
    if isinstance(a, torch.Tensor):
        assert a.dtype == b.dtype and a.shape == b.shape and torch.equal(a, b), path
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and np.array_equal(a, b), path
    elif isinstance(a, dict):
        assert list(a) == list(b), path
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and math.isnan(a):
        assert math.isnan(b), path
    else:
        assert a == b, path


def test_a_checkpoint_reads_back_exactly_what_was_saved(tmp_path):
    gen = torch.Generator().manual_seed(0)
    weight = torch.randn(4, 3, generator=gen)
    payload = {
        "policy_config": {"_target_": "mtpi.policies.oracle.OraclePolicy", "horizon": 16},
        "task": "lift",
        "state_dict": {"w": weight, "half": torch.randn(5, generator=gen).to(torch.bfloat16)},
        "ema": {"w": weight},  # the same tensor twice: stored once, read back twice
        "view": weight[1:, ::2],  # a strided view of it: its own copy
        "counts": torch.arange(6, dtype=torch.int64).reshape(2, 3),
        "flags": torch.tensor([True, False]),
        "rng": rng_state(),  # torch bytes, numpy's (str, uint32 array, int, int, float), python's
        "optimizer": {"state": {0: {"step": torch.tensor(3.0)}}, "param_groups": [{"params": [0]}]},
        "betas": (0.9, 0.999),
        "metrics": {"val/px": 1.25, "nan": float("nan"), "inf": float("inf"), "n": np.int64(7)},
        "array": np.linspace(0, 1, 6, dtype=np.float32).reshape(2, 3),
        # arrays of one size: each its own data (their temporary tensors had shared an address)
        "arrays": [np.full(6, float(i)) for i in range(5)],
        "nothing": None,
        "empty": {"list": [], "dict": {}, "tuple": ()},
        "step": 30,
        "finished": True,
    }
    path = tmp_path / "c.safetensors"
    save_checkpoint(path, payload)
    back = read_checkpoint(path)
    assert_same(payload, back)
    assert back["ema"]["w"] is back["state_dict"]["w"]  # one stored copy
    random.setstate(back["rng"]["python"])  # the RNG states restore
    np.random.set_state(back["rng"]["numpy"])  # noqa: NPY002
    info = read_checkpoint_info(path)  # no tensor data read: the nodes stay encoded
    assert info["step"] == 30 and info["state_dict"]["w"]["__mtpi__"] == "tensor"
    with pytest.raises(TypeError, match="cannot store a Payload at bad"):
        save_checkpoint(tmp_path / "x.safetensors", {"bad": Payload(tmp_path / "m")})


def test_a_checkpoint_whose_header_length_starts_like_a_pickle_still_reads(tmp_path):
    """A safetensors file starts with its header's length: a low byte of 0x80 is also how a
    pickle starts (the bench's checkpoint that was refused as one)."""
    path = tmp_path / "c.safetensors"
    for n in range(300):
        payload = {"policy_config": {}, "state_dict": {"w": torch.ones(3)}, "task": "x" * n}
        save_checkpoint(path, payload)
        if path.read_bytes()[0] == 0x80:
            break
    assert path.read_bytes()[0] == 0x80
    assert_same(read_checkpoint(path), payload)


def test_a_policy_reloads_to_identical_weights_and_predictions(tmp_path):
    cfg, policy = smoke_policy()
    path = checkpoint_path(tmp_path)
    save_checkpoint(path, {"policy_config": cfg, "state_dict": policy.state_dict(), "task": "lift"})
    loaded = load_policy(str(path))
    assert type(loaded) is type(policy) and not loaded.training
    for k, v in policy.state_dict().items():
        assert torch.equal(v, loaded.state_dict()[k]), k
    image = torch.randint(0, 255, (2, 3, 64, 64), dtype=torch.uint8)
    keypoints = torch.rand(2, 5, 2) * 64
    a = policy.eval().sample(image, keypoints, torch.Generator().manual_seed(0))
    b = loaded.sample(image, keypoints, torch.Generator().manual_seed(0))
    for x, y in zip(a, b, strict=True):
        assert torch.equal(x, y)


def test_bad_files_are_one_line_errors_and_leave_the_file_alone(tmp_path):
    marker = tmp_path / "MARKER"
    cases = {
        "no checkpoint at": lambda p: None,
        "cannot read checkpoint": lambda p: p.write_bytes(b"not a checkpoint at all"),
        "is a pickled torch file": lambda p: evil_pickle(p, marker),
        "not an mtpi checkpoint (no mtpi header)": lambda p: save_file({"w": torch.ones(2)}, p),
        "missing policy_config": lambda p: save_checkpoint(p, {"state_dict": {}, "task": "x"}),
        "newer than this mtpi reads": lambda p: save_file(
            {}, p, metadata={"format": "mtpi-checkpoint", "version": "99", "payload": "{}"}
        ),
    }
    for words, make in cases.items():
        path = tmp_path / f"{len(words)}.safetensors"
        make(path)
        before = path.read_bytes() if path.exists() else None
        with pytest.raises(UserError, match=re.escape(words)) as e:
            load_policy(str(path))
        assert "\n" not in str(e.value), words
        assert (path.read_bytes() if path.exists() else None) == before
    # a real checkpoint cut short, anywhere: its header, or its tensor data
    _, policy = smoke_policy()
    whole = tmp_path / "whole.safetensors"
    save_checkpoint(whole, {"policy_config": {}, "state_dict": policy.state_dict(), "task": "x"})
    data = whole.read_bytes()
    for cut in (4, 100, len(data) // 2, len(data) - 1):
        short = tmp_path / f"cut{cut}.safetensors"
        short.write_bytes(data[:cut])
        with pytest.raises(UserError, match="cannot read checkpoint|damaged") as e:
            read_checkpoint(short)
        assert "\n" not in str(e.value)
    assert not marker.exists()


def test_only_registered_policies_are_built(tmp_path):
    marker = tmp_path / "MARKER"
    for where in ("top", "nested"):
        path = unregistered(tmp_path / f"{where}.safetensors", marker, where)
        with pytest.raises(UserError, match="'builtins.open'.*not a registered policy"):
            load_policy(str(path))
    interpolated = {"_target_": "mtpi.policies.oracle.OraclePolicy", "seed": "${oc.env:HOME}"}
    with pytest.raises(UserError, match="interpolation at policy.seed"):
        registry.check_policy_config(interpolated, "test")
    assert not marker.exists()
    # every policy mtpi ships is registered, and so is a class registered from Python
    shipped = {"act.ACTPolicy", "diffusion_policy.DiffusionPolicy", "mtpi.MTPiPolicy"}
    assert {f"mtpi.policies.{t}" for t in shipped} | {
        "mtpi.policies.oracle.OraclePolicy"
    } == registry.policy_targets()
    mine = {"_target_": "collections.OrderedDict"}
    with pytest.raises(UserError, match="not a registered policy"):
        registry.build_policy(mine, "test")
    registry.register_policy("collections.OrderedDict")
    try:
        assert registry.build_policy(mine, "test") == {}
    finally:
        registry._registered["policy"].discard("collections.OrderedDict")


def test_the_declared_spec_is_read_only_from_registered_classes():
    """A sweep decides what a policy learns from and a table names it from the class's declared
    spec, read through the registry; a record naming an unregistered class imports nothing."""
    from mtpi.analysis.sweep import method_label

    act = registry.declared_spec("mtpi.policies.act.ACTPolicy")
    assert (act.label, act.learns_from, act.predicts) == ("ACT", ("robot",), "actions")
    assert registry.declared_spec("mtpi.policies.mtpi.MTPiPolicy").learns_from == (
        "robot",
        "human",
    )
    assert registry.declared_spec("mtpi.policies.oracle.OraclePolicy").learns_from == ()
    with pytest.raises(UserError, match="'os.system' is not a registered policy"):
        registry.declared_spec("os.system")
    assert method_label("mtpi.policies.diffusion_policy.DiffusionPolicy") == "DP"
    assert method_label("a_module_that_is_not_installed.Policy") == "Policy"
    registry.register_policy("collections.OrderedDict")
    try:  # registered, but no folder with a config.py declaring it
        with pytest.raises(UserError, match="declares no spec: a policy's folder holds config.py"):
            registry.declared_spec("collections.OrderedDict")
    finally:
        registry._registered["policy"].discard("collections.OrderedDict")


def test_the_declared_spec_is_the_class_spec_and_is_read_without_torch():
    """Each policy's folder declares its spec in a torch-free config.py; the class carries it."""
    from hydra.utils import get_class

    for target in sorted(registry.policy_targets()):
        assert get_class(target).spec is registry.declared_spec(target), target
    code = (
        "import sys; from mtpi.policies.registry import declared_spec, policy_targets; "
        "labels = [declared_spec(t).label for t in sorted(policy_targets())]; "
        "print(labels, [m for m in ('torch', 'robosuite', 'mujoco') if m in sys.modules])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['ACT', 'DP', 'MT-π', 'oracle'] []", out.stdout


def test_a_checkpoint_of_a_policy_without_weights_is_refused(tmp_path):
    """The oracle is registered but has nothing to load: a checkpoint naming it is one line."""
    path = tmp_path / "oracle.safetensors"
    oracle = {"_target_": "mtpi.policies.oracle.OraclePolicy"}
    save_checkpoint(path, {"policy_config": oracle, "state_dict": {}, "task": "lift"})
    with pytest.raises(UserError, match="names OraclePolicy, which has no weights"):
        load_policy(str(path))


def test_an_old_checkpoint_converts_without_running_code(tmp_path, capsys):
    """mtpi 0.1 wrote torch pickles (numpy RNG state included); ``upgrade`` reads those with
    the restricted unpickler and refuses one that names any other Python object."""
    cfg, policy = smoke_policy()
    old = tmp_path / "run" / "checkpoints" / "last.pt"
    old.parent.mkdir(parents=True)
    payload = {
        "policy_config": cfg,
        "state_dict": policy.state_dict(),
        "task": "lift",
        "metrics": {"val/robot/track_px": np.float64(1.5)},
        "train_state": {"step": 12, "rng": rng_state()},
    }
    torch.save(payload, old)
    with pytest.raises(UserError, match="mtpi.checkpoint upgrade"):
        load_policy(str(old))
    new = upgrade(old)
    assert new == checkpoint_path(tmp_path / "run") and old.exists()
    assert_same(payload, read_checkpoint(new))
    assert "step: 12" in describe(new)
    with pytest.raises(UserError, match="exists already"):
        upgrade(old)
    marker = tmp_path / "MARKER"
    with pytest.raises(SystemExit) as e:
        main(["upgrade", str(evil_pickle(tmp_path / "evil.pt", marker))])
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and "system" in err[0], err
    assert not marker.exists() and not (tmp_path / "evil.safetensors").exists()
    plain = tmp_path / "plain.pt"
    plain.write_bytes(pickle.dumps(Payload(marker)))  # a bare pickle, not torch's zip
    with pytest.raises(UserError, match="cannot read"):
        upgrade(plain)
    assert not marker.exists()


def test_the_commands_refuse_malicious_checkpoints_without_running_them(tmp_path):
    """mtpi.eval and mtpi.train resume=true: exit 2, one line, and the payload never ran."""
    marker = tmp_path / "MARKER"
    run = [f"hydra.run.dir={tmp_path / 'hydra'}"]
    for ckpt, words in [
        (evil_pickle(tmp_path / "evil.pt", marker), "pickled torch file"),
        (unregistered(tmp_path / "named.safetensors", marker), "not a registered policy"),
    ]:
        args = [f"checkpoint={ckpt}", "task=lift", "num_episodes=1", *run]
        proc = run_cli("mtpi.eval", *args)
        code, err = proc.returncode, proc.stderr.strip().splitlines()
        assert code == 2 and len(err) == 1 and words in err[0], err
    for name, words in [("last.safetensors", "pickled torch file"), ("last.pt", "mtpi 0.1")]:
        out = tmp_path / name.replace(".", "_")
        checkpoint_path(out).parent.mkdir(parents=True)
        evil_pickle(checkpoint_path(out).with_name(name), marker)
        args = ["experiment=smoke", "data.robot_path=unused", f"out={out}", "resume=true", *run]
        proc = run_cli("mtpi.train", *args)
        code, err = proc.returncode, proc.stderr.strip().splitlines()
        assert code == 2 and len(err) == 1 and words in err[0], err
    assert not marker.exists()


def test_eval_refuses_a_policy_override_the_checkpoint_would_ignore(tmp_path):
    """mtpi.eval checkpoint=... with a policy override (which the checkpoint's policy would
    silently replace): exit 2, one line naming the override, nothing evaluated or written."""
    from mtpi.sim.tasks import task_spec

    cfg, policy = smoke_policy()
    ckpt = tmp_path / "smoke.safetensors"
    payload = {"policy_config": cfg, "state_dict": policy.state_dict(), "task": "lift"}
    save_checkpoint(ckpt, {**payload, "revision": task_spec("lift").revision})
    before = ckpt.read_bytes()
    run = tmp_path / "eval"
    for override in ["+policy.encoder.weights_pth=/x", "policy=oracle", "+encoder=small_cnn"]:
        args = [f"checkpoint={ckpt}", "task=lift", "num_episodes=1", f"hydra.run.dir={run}"]
        proc = run_cli("mtpi.eval", *args, override)
        err = proc.stderr.strip().splitlines()
        assert proc.returncode == 2 and len(err) == 1, proc.stderr
        assert err[0].startswith(f"error: {override} has no effect with checkpoint={ckpt}")
        assert "come from the checkpoint" in err[0]
    assert ckpt.read_bytes() == before and not (run / "results.json").exists()


def test_a_checkpoint_whose_part_takes_no_such_argument_is_one_line(tmp_path):
    """A checkpoint giving its small_cnn encoder a ``weights_path``: mtpi.eval refuses it with
    one line naming the part, the key and the arguments it takes, exit 2, before evaluating."""
    from mtpi.sim.tasks import task_spec

    cfg, policy = smoke_policy()
    cfg["encoder"] = {**cfg["encoder"], "weights_path": "/x"}
    ckpt = tmp_path / "bad_part.safetensors"
    payload = {"policy_config": cfg, "state_dict": policy.state_dict(), "task": "lift"}
    save_checkpoint(ckpt, {**payload, "revision": task_spec("lift").revision})
    before, run = ckpt.read_bytes(), tmp_path / "eval"
    why = (
        f"checkpoint {ckpt}: policy.encoder.weights_path is not an argument of small_cnn "
        "(its arguments: channels, out_dim, pool)"
    )
    with pytest.raises(UserError, match=re.escape(why)):
        load_policy(str(ckpt))
    args = [f"checkpoint={ckpt}", "task=lift", "num_episodes=1", f"hydra.run.dir={run}"]
    proc = run_cli("mtpi.eval", *args)
    assert proc.returncode == 2 and proc.stderr.strip().splitlines() == [f"error: {why}"]
    assert ckpt.read_bytes() == before and not (run / "results.json").exists()


def test_a_checkpoint_trained_on_other_views_is_refused_before_evaluating(tmp_path):
    """The drawer's views changed: a model trained with the old (default) ones is refused with
    one line, and so is a drawer checkpoint without views (from before they were kept, when
    every task had the default views); one trained with the drawer's views now passes."""
    from mtpi.config import EvalConfig
    from mtpi.core.errors import UserError
    from mtpi.evaluation.job import prepare
    from mtpi.geometry import intrinsics_from_fovy, look_at
    from mtpi.sim.config import TaskConfig
    from mtpi.sim.tasks import task_spec
    from mtpi.sim.tasks.spec import DEFAULT_CAMERAS

    def views(specs) -> dict:
        return {
            c.name: {
                "K": intrinsics_from_fovy(c.fovy, 128, 128).tolist(),
                "cam_to_world": look_at(np.array(c.eye), np.array(c.target)).tolist(),
                "width": 128,
                "height": 128,
            }
            for c in specs
        }

    cfg, policy = smoke_policy()
    drawer = EvalConfig(task=TaskConfig(name="drawer"))
    revision = {"revision": task_spec("drawer").revision}  # the scene these views belong to
    for name, cams in (("old", views(DEFAULT_CAMERAS)), ("now", views(task_spec("drawer").cameras)),
                       ("unkept", None)):  # fmt: skip
        path = tmp_path / f"{name}.safetensors"
        payload = {"policy_config": cfg, "state_dict": policy.state_dict(), "task": "drawer"}
        save_checkpoint(path, {**payload, **revision, **({"cameras": cams} if cams else {})})
        drawer.checkpoint = str(path)
        if name == "old":
            with pytest.raises(UserError, match="trained with other drawer views.*cam_left is"):
                prepare(drawer)
        elif name == "unkept":
            with pytest.raises(UserError, match="other drawer views \\(the default views\\)"):
                prepare(drawer)
        else:
            assert prepare(drawer)[0].checkpoint == str(path)

    # one predicted step is one stored frame: 10 fps frames at 20 Hz control are 2 control
    # steps each, and a control that plays them at another rate is refused
    path = tmp_path / "rate.safetensors"
    payload = {"policy_config": cfg, "state_dict": policy.state_dict(), "task": "drawer"}
    payload.update(revision, cameras=views(task_spec("drawer").cameras), fps=10.0)
    save_checkpoint(path, payload)
    drawer.checkpoint = str(path)
    assert prepare(drawer)[0].checkpoint == str(path)
    drawer.control.steps_per_track_step = 3
    with pytest.raises(UserError, match="10 fps frames.*steps_per_track_step=2, not 3"):
        prepare(drawer)
