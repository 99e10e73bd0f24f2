"""Action policies (Diffusion Policy, ACT) in the one trainer and evaluator, beside MT-π.

Real data throughout: robot lift episodes recorded in the simulator with the wrist camera."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from mtpi.config import register
from mtpi.control import ActionController
from mtpi.core.checkpoint import checkpoint_path, read_checkpoint
from mtpi.core.seeds import episode_seed
from mtpi.data.action_windows import ActionWindowDataset
from mtpi.data.actions import eef_delta_actions
from mtpi.data.recorder import EmbodimentConfig, RecordConfig, Recorder
from mtpi.policies.learned import load_policy
from mtpi.policies.registry import declared_spec
from mtpi.sim.config import TaskConfig
from mtpi.training import pipeline
from mtpi.training.validation import validate_actions
from tests.cli import run_cli
from tests.factories import TINY_POLICIES

ROOT = Path(__file__).resolve().parents[1]
CONF = str(ROOT / "conf")
register()


def test_every_learned_policy_of_the_registry_has_a_tiny_size_here():
    """A new policy yaml in conf/policy/ whose class is trained gets the tests below."""
    learned = set()
    for f in (Path(CONF) / "policy").glob("*.yaml"):
        target = yaml.safe_load(f.read_text())["_target_"]
        if declared_spec(target).learns_from:  # trained on demos (the oracle learns from none)
            learned.add(f.stem)
    assert learned == set(TINY_POLICIES), (
        "add the new policy's tiny sizes to tests/factories.py TINY_POLICIES"
    )


STORE_EPISODES = (4, 3)  # robot, human lift episodes of the `stores` fixture (conftest)


def train_config(policy: str, stores: Path, out: Path, *overrides: str):
    human = f"data.human_path={stores / 'human'}" if policy == "mtpi" else "data.human_demos=0"
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(
            "train",
            overrides=[
                *TINY_POLICIES[policy],
                f"data.robot_path={stores / 'robot'}",
                human,
                "data.image_size=64",
                "data.val_demos=1",
                "data.val_samples=32",
                "retarget.epochs=2",
                "trainer.batch_size=8",
                "trainer.warmup_steps=1",
                "trainer.val_every=0",
                "trainer.progress=false",
                f"out={out}",
                *overrides,
            ],
        )
    return OmegaConf.to_object(cfg)


def test_replaying_derived_actions_reproduces_the_episode():
    """Actions derived from the stored end-effector poses and gripper commands, executed open
    loop from the same initial state by the evaluator's controller, lift the cube again and put
    it where the demonstration did."""
    rec = Recorder(TaskConfig(name="lift"), EmbodimentConfig(name="robot"), RecordConfig())
    cube = []
    try:
        seed = episode_seed(0, "robot", 0)
        ep = rec.record(seed, on_frame=lambda env, r: cube.append(env.body_pos("cube")))
        assert ep is not None
        a = ep.arrays
        actions = eef_delta_actions(
            a["robot/eef_pos"], a["robot/eef_quat"], a["robot/actions"][:, 6]
        )
        env = rec.env
        env.reset(seed=seed)
        ctrl = ActionController()
        ctrl.plan(actions, *env.eef_pose())
        while not ctrl.done:
            env.step(ctrl.act(*env.eef_pose()))
        assert env._check_success()
        assert np.linalg.norm(env.body_pos("cube") - cube[-1]) < 0.005  # metres
    finally:
        rec.close()


def test_action_windows_match_the_store(stores):
    ds = ActionWindowDataset(str(stores / "robot"), [0], horizon=16, image_size=32, obs_horizon=2)
    b = ds.__getitems__([0, 5, len(ds) - 1])
    assert b["images"].shape == (3, 2, 3, 3, 32, 32)  # B, T_obs, cameras, C, S, S
    assert b["proprio"].shape == (3, 2, 11) and b["actions"].shape == (3, 16, 7)
    # frame 0's history is frame 0 repeated; past the last frame the actions are padding
    assert torch.equal(b["images"][0, 0], b["images"][0, 1])
    assert (
        b["action_pad"][2, 1:].all() and not b["action_pad"][2, 0] and not b["action_pad"][0].any()
    )
    assert torch.all(b["actions"][2, :, :6] == 0)


@pytest.mark.parametrize("policy", sorted(TINY_POLICIES))
def test_every_policy_trains_saves_and_reloads_to_identical_outputs(policy, stores, tmp_path):
    cfg = train_config(policy, stores, tmp_path, "trainer.steps=1", "trainer.ckpt_every=1")
    result = pipeline.train(cfg)
    assert result["status"] == "ok" and result["steps"] == 1
    assert np.isfinite(result["diagnostics"]["last_train_row"]["total"])
    # where it ran, for comparing runs across machines
    assert result["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert result["torch_version"] == torch.__version__
    trainer = pipeline.setup(cfg, read_checkpoint(result["checkpoint"])).trainer
    live, loaded = trainer.ema.module, load_policy(result["checkpoint"])  # EMA weights = saved
    val = pipeline.load_windows(cfg, "robot", loaded)[1]
    batch = val.__getitems__([0, 1])
    if loaded.spec.predicts == "actions":
        outs = [
            p.eval().sample_actions(
                batch["images"], batch["proprio"], torch.Generator().manual_seed(0)
            )
            for p in (live, loaded)
        ]
    else:
        outs = [
            p.eval().sample(batch["image"], batch["keypoints"], torch.Generator().manual_seed(0))[0]
            for p in (live, loaded)
        ]
    saved, kept = loaded.state_dict(), live.state_dict()
    assert saved.keys() == kept.keys()
    assert all(torch.equal(saved[k], kept[k]) for k in saved)  # the EMA weights, bit for bit
    # same weights, same noise: the same outputs up to float rounding (in the 2026-12-17 CI
    # run, on an AVX2 CPU, ACT's two copies differed in the last bits; torch.equal failed)
    torch.testing.assert_close(outs[0], outs[1], rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("policy", ["dp", "act"])
def test_baselines_learn_the_demonstrated_motion(policy, stores, tmp_path):
    """Trained a few hundred steps on 3 episodes, it fits them: the predicted end-effector path
    is far closer to the demonstrated one than standing still is. (Not on the held-out 4th
    episode: its scene is far from these three — 73 mm of path error vs 83 mm for standing
    still, while they give 9-14 mm — and 3 scenes are no basis to generalise from.)"""
    cfg = train_config(policy, stores, tmp_path, "trainer.steps=300", "trainer.lr=2e-3")
    pipeline.train(cfg)
    policy_ = load_policy(str(checkpoint_path(tmp_path)))
    train = pipeline.load_windows(cfg, "robot", policy_)[0]
    m = validate_actions(policy_, train, max_samples=64)
    assert m["action_pos_mm"] < 0.5 * m["no_motion_pos_mm"], m
    assert m["grip_acc"] > 0.8, m


@pytest.mark.parametrize(
    "policy, ensemble, cycles", [("dp", None, 3), ("act", None, 3), ("act", 0.01, 20)]
)
def test_baseline_closed_loop_episode(policy, ensemble, cycles, stores, tmp_path):
    """python -m mtpi.eval runs a trained action policy end to end: 40 control steps are 3 plans
    of 8 frames (16 steps) each, or 20 one-frame plans with ACT's temporal ensembling (under
    control=sixdof: topdown's replan at a gripper change would end an untrained policy's chunks
    wherever its grip flips)."""
    extra = [] if ensemble is None else [f"policy.temporal_ensemble_coeff={ensemble}"]
    cfg = train_config(policy, stores, tmp_path / "train", "trainer.steps=2", *extra)
    ckpt = pipeline.train(cfg)["checkpoint"]
    run = tmp_path / "eval"
    proc = run_cli(
        "mtpi.eval", f"checkpoint={ckpt}", "task=lift", "num_episodes=1", "max_steps=40",
        "camera.width=64", "camera.height=64", "progress=false", f"hydra.run.dir={run}",
        "control=sixdof",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    m = json.loads((run / "results.json").read_text())["metrics"]
    ep = m["episodes"][0]
    assert ep["length_steps"] == 40 and ep["cycles"] == cycles
    assert m["timing_ms_per_cycle"]["policy"] > 0


def test_an_action_policy_refuses_human_demos(stores, tmp_path):
    proc = run_cli(
        "mtpi.train", "experiment=quickstart_dp", f"data.robot_path={stores / 'robot'}",
        f"data.human_path={stores / 'human'}", "data.human_demos=null", f"out={tmp_path}",
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "error: DiffusionPolicy cannot learn from human demos (it learns from robot); set "
        "data.human_demos=0"
    ]
    assert not (tmp_path / "checkpoints").exists()


def test_action_chunks_keep_their_look_ahead_past_the_executed_frames():
    """A steady 1 cm per frame motion: at the last executed control step of 8 frames the command
    still aims ``lead_steps`` ahead when the policy returned its whole 16-frame chunk, and brakes
    (aims at the chunk's end) when it returned only the 8 frames it executes."""
    actions = np.zeros((16, 7))
    actions[:, 0] = 0.01
    commands = {}
    for n, execute in ((16, 8), (8, None)):
        ctrl = ActionController()
        plan = ctrl.plan(actions[:n], np.zeros(3), np.eye(3), execute=execute)
        while ctrl.step < ctrl.n_steps - 1:  # the robot exactly on its targets (ideal tracking)
            ctrl.act(plan.ctrl_pos[ctrl.step], plan.ctrl_R[ctrl.step])
        commands[n] = ctrl.act(plan.ctrl_pos[ctrl.step], plan.ctrl_R[ctrl.step])[0]
        assert ctrl.done and ctrl.n_steps == 16
    cfg = ActionController().config  # per control step 0.5 cm; lead 3 -> 4 steps ahead
    assert commands[16] == pytest.approx(4 * 0.005 / cfg.pos_scale)
    assert commands[8] == pytest.approx(1 * 0.005 / cfg.pos_scale)


@pytest.mark.parametrize("attention_dropout", [None, 0.0])
def test_act_attention_dropout_acts_on_the_attention_weights_only(attention_dropout):
    """attention_dropout=0: a training-mode attention block gives the same output twice (no
    dropout on its weights), while the layers' other dropouts stay; None: ``dropout`` there too."""
    from torch import nn

    from mtpi.models.encoders import small_cnn
    from mtpi.policies.act import ACTPolicy

    torch.manual_seed(0)
    act = ACTPolicy(
        encoder=lambda: small_cnn(channels=(8, 16), out_dim=16),
        d_model=16,
        n_heads=2,
        dim_feedforward=32,
        n_encoder_layers=1,
        n_vae_layers=1,
        dropout=0.5,
        attention_dropout=attention_dropout,
    ).train()
    attn = act.encoder.layers[0].self_attn
    x = torch.randn(4, 10, 16)
    a, b = (attn(x, x, x, need_weights=False)[0] for _ in range(2))
    assert torch.equal(a, b) == (attention_dropout == 0.0)
    drops = [m.p for m in act.modules() if isinstance(m, nn.Dropout)]
    assert drops and set(drops) == {0.5}


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_topdown_control_keeps_only_the_yaw_of_each_predicted_step():
    """Each step turns 0.1 rad about the vertical and tilts 0.2 rad about x: under
    ``rotation=yaw`` (conf/control/topdown.yaml) the chained targets are the start pose turned
    0.1 k about z, as a track's fitted motion is constrained; ``full`` keeps the tilt."""
    from mtpi.control import ControlConfig
    from mtpi.geometry import axis_angle_to_matrix, matrix_to_axis_angle

    step = matrix_to_axis_angle(_rz(0.1) @ axis_angle_to_matrix(np.array([0.2, 0.0, 0.0])))
    actions = np.zeros((6, 7))
    actions[:, 0], actions[:, 3:6] = 0.01, step
    start = _rz(0.3)
    plans = {
        mode: ActionController(ControlConfig(rotation=mode)).plan(actions, np.zeros(3), start)
        for mode in ("full", "yaw", "none")
    }
    for k in range(6):
        assert plans["yaw"].target_R[k] == pytest.approx(_rz(0.3 + 0.1 * (k + 1)), abs=1e-9)
        assert plans["none"].target_R[k] == pytest.approx(start, abs=1e-12)
    tilt = np.arccos(np.clip(plans["full"].target_R[5][2, 2], -1, 1))
    assert tilt > 0.5  # the tilt builds up under full
    for mode in plans:  # the positions are the chained deltas whatever the rotation
        assert plans[mode].target_pos[:, 0] == pytest.approx(0.01 * np.arange(1, 7))


def test_upright_control_undoes_a_tilt_the_arm_took_and_keeps_its_yaw():
    """The episode's first plan starts pointing down (turned 0.3 rad about z); before the second
    the arm has been tilted 0.4 rad about x (contact, say) and turned 0.2 more. ``yaw`` chains
    the predicted turns from that measured pose and keeps the tilt in every target; ``upright``
    aims each target's approach axis down again with the same turn about the vertical."""
    from mtpi.control import ControlConfig
    from mtpi.geometry import axis_angle_to_matrix

    down = np.diag([1.0, -1.0, -1.0])  # the gripper's approach axis (column 2) along -z
    actions = np.zeros((4, 7))
    actions[:, 5] = 0.05  # each step turns 0.05 rad about the vertical
    tilted = axis_angle_to_matrix(np.array([0.4, 0.0, 0.0])) @ _rz(0.5) @ down
    for mode in ("yaw", "upright"):
        ctrl = ActionController(ControlConfig(rotation=mode))
        first = ctrl.plan(actions, np.zeros(3), _rz(0.3) @ down)
        assert first.target_R[-1] == pytest.approx(_rz(0.5) @ down, abs=1e-9)  # no tilt yet
        second = ctrl.plan(actions, np.zeros(3), tilted).target_R
        approach = second[:, :, 2] @ np.array([0.0, 0.0, -1.0])
        if mode == "yaw":
            assert np.degrees(np.arccos(approach)) == pytest.approx(np.degrees(0.4), abs=1e-6)
        else:
            assert approach == pytest.approx(1.0, abs=1e-12)
            # the turn about the vertical: the tilted pose's (0.5 rad), plus the predicted steps
            turned = np.arctan2(second[:, 1, 0], second[:, 0, 0])
            assert turned == pytest.approx(0.5 + 0.05 * np.arange(1, 5), abs=1e-9)
        ctrl.reset()  # a new episode's first orientation is its reference: tilted, kept
        again = ctrl.plan(actions, np.zeros(3), tilted).target_R[:, :, 2] @ [0.0, 0.0, -1.0]
        assert again == pytest.approx(np.cos(0.4), abs=1e-9)


@pytest.mark.parametrize("replan", [False, True])
def test_action_chunks_end_before_a_gripper_change_when_asked(replan):
    """The gripper closes at frame 3 of an 8-frame chunk: with ``replan_at_grip_change`` the
    chunk executes frames 0-2 only, so the grasp is decided again from a new image."""
    from mtpi.control import ControlConfig

    actions = np.zeros((8, 7))
    actions[:, 6] = np.where(np.arange(8) >= 3, 1.0, -1.0)
    cfg = ControlConfig(replan_at_grip_change=replan)
    ctrl = ActionController(cfg)
    ctrl.plan(actions, np.zeros(3), np.eye(3))
    assert ctrl.n_steps == (3 if replan else 8) * cfg.steps_per_track_step
    actions[:, 6] = 1.0  # closing from the first frame is the decision itself: all executed
    ctrl.plan(actions, np.zeros(3), np.eye(3))
    assert ctrl.n_steps == 8 * cfg.steps_per_track_step
