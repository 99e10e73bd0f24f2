"""Closed-loop evaluation: the oracle through the real control stack, the CLI and its errors."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

import mtpi
from mtpi.config import EvalConfig
from mtpi.control.config import ControlConfig
from mtpi.core.seeds import episode_seed, perturb_seed, scene_seed
from mtpi.evaluation.evaluator import Evaluator
from mtpi.policies.base import EpisodeContext, Observation
from mtpi.policies.oracle import OraclePolicy
from mtpi.sim.config import TaskConfig
from tests.cli import run_cli
from tests.factories import make_recorder


@pytest.fixture(scope="module")
def lift_evaluator():
    ev = Evaluator(EvalConfig(task=TaskConfig(name="lift"), max_steps=300), OraclePolicy())
    yield ev
    ev.close()


def test_oracle_succeeds_on_lift(lift_evaluator):
    results = [lift_evaluator.run_episode(i, episode_seed(0, "eval", i)) for i in range(3)]
    assert all(r["success"] for r in results), results
    assert all(r["cycles"] >= 2 for r in results)  # really closed loop: several plans
    assert all(r["plans_all_held"] == 0 for r in results)  # its two views always agree


def test_tracks_whose_views_disagree_are_held_and_counted():
    """The oracle's tracks with cam_left's moved 40 px down (across the epipolar lines): the views no
    longer triangulate (reprojection > control.max_reproj_px), every predicted step is held,
    the arm never moves, and the episode counts each such plan."""

    class Disagree(OraclePolicy):
        def predict(self, obs):
            pred = super().predict(obs)
            pred.tracks[0, :, :, 1] += 40.0
            return pred

    ev = Evaluator(EvalConfig(task=TaskConfig(name="lift"), max_steps=60), Disagree())
    try:
        r = ev.run_episode(0, episode_seed(0, "eval", 0))
    finally:
        ev.close()
    assert not r["success"] and r["cycles"] >= 2
    assert r["plans_all_held"] == r["cycles"]
    from mtpi.evaluation.summary import summary

    metrics = {"num_episodes": 1, "episodes": [r], "outcomes": {"never_touched": 1},
               "stuck_at_end": 1, "timing_ms_per_cycle": {"render": 1, "policy": 1, "geometry": 1}}  # fmt: skip
    assert "1 never moved: the track gates held every plan" in summary("lift", metrics)


def test_oracle_without_its_tracks_fails(lift_evaluator):
    """Frozen tracks (the current keypoints repeated) never lift the cube: success is earned."""

    class Still(OraclePolicy):
        def predict(self, obs):
            pred = super().predict(obs)
            pred.tracks[:] = obs.keypoints[:, None]
            return pred

    still = Evaluator(EvalConfig(task=TaskConfig(name="lift"), max_steps=120), Still())
    try:
        r = still.run_episode(0, episode_seed(0, "eval", 0))
        assert not r["success"] and r["length_steps"] == 120 and not r["stopped_stuck"]
        # an arm still from the start is waiting, not stuck: stop_still_s does not end it
        still.cfg = dataclasses.replace(still.cfg, stop_still_s=3.0)
        waiting = still.run_episode(0, episode_seed(0, "eval", 0))
        assert waiting["length_steps"] == 120 and not waiting["stopped_stuck"]
    finally:
        still.close()


def test_stop_still_s_ends_an_arm_that_moved_then_stood_still():
    """The oracle's first plan moves the arm; frozen tracks after it: with stop_still_s the
    episode ends the window after the arm stopped, where the record says it first stood still."""

    class MoveThenFreeze(OraclePolicy):
        def reset(self, context):
            super().reset(context)
            self.plans = 0

        def predict(self, obs):
            pred = super().predict(obs)
            self.plans += 1
            if self.plans > 1:
                pred.tracks[:] = obs.keypoints[:, None]
            return pred

    cfg = EvalConfig(task=TaskConfig(name="lift"), max_steps=240, stop_still_s=3.0)
    ev = Evaluator(cfg, MoveThenFreeze())
    try:
        r = ev.run_episode(0, episode_seed(0, "eval", 0))
        assert r["stopped_stuck"] and not r["success"]
        assert r["length_steps"] == r["first_still_step"]["3"] < 240
        ev.cfg = dataclasses.replace(cfg, stop_still_s=0.0)  # off: it runs to max_steps
        full = ev.run_episode(0, episode_seed(0, "eval", 0))
        assert full["length_steps"] == 240 and full["first_still_step"]["3"] == r["length_steps"]
    finally:
        ev.close()


def test_a_trace_records_what_each_plan_meant_to_do(lift_evaluator):
    """trace=true: one point per plan; the oracle's first plan heads for the cube, and the arm
    gets where each plan's executed part ends (OSC lag aside)."""
    ev = lift_evaluator
    ev.cfg = dataclasses.replace(ev.cfg, trace=True)
    try:
        r = ev.run_episode(0, episode_seed(0, "eval", 0))
    finally:
        ev.cfg = dataclasses.replace(ev.cfg, trace=False)
    trace = [{k: np.asarray(v) for k, v in p.items()} for p in r["trace"]]
    assert len(trace) == r["cycles"] and trace[0]["step"] == 0
    first = trace[0]
    to_cube = [np.linalg.norm(first[k] - first["object_pos"]) for k in ("grip_pos", "executed_to")]
    assert to_cube[1] < to_cube[0] - 0.02
    gaps = [
        np.linalg.norm(b["grip_pos"] - a["executed_to"])
        for a, b in zip(trace[:-1], trace[1:], strict=True)
    ]
    assert np.median(gaps) < 0.01
    assert sum(p["held_steps"] for p in trace) == 0  # exact tracks: no step is rejected
    assert "trace" not in ev.run_episode(1, episode_seed(0, "eval", 1))  # off: not recorded


def test_oracle_tracks_match_projection_and_noise(lift_evaluator):
    ev = lift_evaluator
    ev.env.reset(seed=11)
    exact, noisy = OraclePolicy(), OraclePolicy(noise_px=2.0)
    for p in (exact, noisy):
        p.reset(EpisodeContext("lift", 11))
    obs = Observation(None, ev.current_keypoints(), ev.cameras, step=0)
    a, b = exact.predict(obs), noisy.predict(obs)
    assert a.tracks.shape == (2, 16, 5, 2) and a.grasp.shape == (2, 16)
    # the oracle's demonstrator starts where the robot is: step 0 of its keypoints is "now"
    np.testing.assert_allclose(exact.kp3d[0], ev.env.keypoints_3d(), atol=1e-9)
    assert 1.7 < np.std(b.tracks - a.tracks) < 2.3


def test_the_oracle_replays_the_demonstrator_in_the_style_it_is_given():
    """``style=natural``: the hand's execution (0.40 m/s against the robot's 0.16, min-jerk,
    noisy via-points) by the robot's demonstrator; ``robot`` is the demonstrator's own."""
    plans = {}
    for style in ("robot", "natural"):
        oracle = OraclePolicy(style=style)
        oracle.reset(EpisodeContext("lift", 11))
        plans[style] = oracle.kp3d
        oracle.close()
    default = OraclePolicy()
    default.reset(EpisodeContext("lift", 11))
    np.testing.assert_array_equal(default.kp3d, plans["robot"])  # the default is unchanged
    default.close()
    assert len(plans["natural"]) < 0.8 * len(plans["robot"])  # faster, as the hand moves
    np.testing.assert_allclose(plans["natural"][0], plans["robot"][0])  # from the same start
    with pytest.raises(ValueError, match="unknown demonstrator style 'fancy'"):
        OraclePolicy(style="fancy")


def test_the_oracle_carries_the_hands_demonstration_on_the_robots_keypoints():
    """``source=human``: the hand demonstrator performs the scene and the robot's keypoint
    template rides on the hand's tool point, turned as the hand turns. Frame 0 is the robot's
    keypoints moved from the robot's grip site to the hand's tool point where it enters (a
    natural hand; a matched one starts at the grip site itself), both at rest orientation;
    every open-gripper frame is a rigid copy of them; and the robot following the matched
    hand's tracks lifts the cube (a wrong rotation mapping would miss the cube's yaw)."""
    from mtpi.sim import hand as hand_model
    from mtpi.sim.tasks import make_env

    seed = episode_seed(0, "eval", 0)
    matched = OraclePolicy(source="human", style="matched")
    matched.reset(EpisodeContext("lift", seed))
    oracle = OraclePolicy(source="human", style="natural")
    oracle.reset(EpisodeContext("lift", seed))
    robot, hand = make_env("lift", "robot"), make_env("lift", "human")
    robot.reset(seed=seed)
    hand.reset(seed=seed)
    start, (grip_site, _) = robot.keypoints_3d(), robot.eef_pose()
    R = hand.mj_data.xmat[hand.hand.root_body].reshape(3, 3)
    tool = hand.mj_data.xpos[hand.hand.root_body] + R @ hand_model.GRASP_POINT
    robot.close()
    hand.close()
    np.testing.assert_allclose(oracle.kp3d[0], start - grip_site + tool, atol=1e-6)
    np.testing.assert_allclose(matched.kp3d[0], start, atol=1e-5)  # ROBOT_REST_GRIP, to 10 um
    matched.close()

    def distances(kp):
        return np.linalg.norm(kp[:, None] - kp[None], axis=-1)

    for frame in oracle.kp3d[oracle.grip == 0]:
        np.testing.assert_allclose(distances(frame), distances(start), atol=1e-6)
    assert oracle.grip.max() == 1  # the hand closes on the cube
    oracle.close()

    # as conf/control/topdown.yaml; without the replan before the close (ControlConfig's
    # defaults) the first of these scenes is never grasped
    control = ControlConfig(rotation="yaw", replan_at_grip_change=True)
    policy = OraclePolicy(source="human", style="matched")
    cfg = EvalConfig(task=TaskConfig(name="lift"), max_steps=300, control=control)
    ev = Evaluator(cfg, policy)
    results = [ev.run_episode(i, episode_seed(0, "eval", i)) for i in range(2)]
    ev.close()
    assert all(r["success"] for r in results), results
    with pytest.raises(ValueError, match="unknown oracle source 'video'"):
        OraclePolicy(source="video")


def test_the_oracles_closed_gripper_holds_the_object_as_the_robots_demonstrator_does():
    """The carried closed gripper is the robot's closed on the task's object, where its fingers
    stop at the object's width; closed on nothing (the drawer, which grasps nothing) its finger
    keypoints sit 2 cm farther in each, at the controller's 2 cm fit gate, which then drops a
    finger's points and shifts the grip site sideways: serve's test scene 3, replayed from the
    matched hand, was grasped at the item's edge and never lifted."""
    from mtpi.policies.oracle.policy import (
        _CLOSE_STEPS,
        robot_demonstration,
        robot_keypoint_templates,
    )
    from mtpi.sim.experts import style_preset
    from mtpi.sim.tasks import make_env

    def spread(kp):  # (K, 3) -> the keypoints' pairwise distances, frame-free
        return np.linalg.norm(kp[:, None] - kp[None], axis=-1)

    for task in ("serve", "drawer"):
        env = make_env(task, "robot")
        env.reset(seed=5)
        templates = robot_keypoint_templates(env)
        env.reset(seed=5)
        kp, grip = robot_demonstration(env, np.random.default_rng(0), style_preset("robot"))
        env.close()
        travel = np.abs(spread(templates[True]) - spread(templates[False])).max()
        if task == "serve":  # as the demonstrator holds the item, to a millimetre
            held = kp[np.flatnonzero(grip)[0] + _CLOSE_STEPS]
            np.testing.assert_allclose(spread(templates[True]), spread(held), atol=1e-3)
            assert travel < 0.01
        else:
            assert grip.max() == 0 and travel > 0.035  # each finger 2 cm in

    control = ControlConfig(rotation="yaw", replan_at_grip_change=True)  # as control=topdown
    policy = OraclePolicy(source="human", style="matched")
    ev = Evaluator(EvalConfig(task=TaskConfig(name="serve"), control=control), policy)
    result = ev.run_episode(3, scene_seed(0, "test", 3))
    ev.close()
    assert result["success"], result


@pytest.mark.parametrize("direction", ["left", "right"])
def test_the_robot_closes_the_drawer_on_the_hands_matched_push(direction):
    """The drawer's revision 2: the gripper's leading finger meets the door where the hand's side
    does, so the hand's own push (``source=human``, matched), carried on the robot's keypoints at
    0 px, closes the door as the robot's demonstrator's does, in either direction."""
    control = ControlConfig(rotation="yaw", replan_at_grip_change=True)  # as control=topdown
    task = TaskConfig(name="drawer", direction=direction)
    ev = Evaluator(
        EvalConfig(task=task, control=control), OraclePolicy(source="human", style="matched")
    )
    result = ev.run_episode(0, episode_seed(0, "eval", 0))
    ev.close()
    assert result["success"], result


def test_alternate_gives_each_direction_to_every_other_scene_for_the_env_and_the_policy():
    """``task.direction=alternate``: scene i starts with the door open on the side that
    ``ALTERNATE[i % 2]`` closes (left: the door at -y), the policy is told that direction, and
    the record keeps the option; 4 scenes hold 2 of each."""
    from mtpi.evaluation.evaluator import evaluate

    seen = []

    class Told(OraclePolicy):
        def reset(self, context):
            seen.append(context.task_options["direction"])
            super().reset(context)

    cfg = EvalConfig(
        task=TaskConfig(name="drawer", direction="alternate"), num_episodes=4, max_steps=1
    )
    ev = Evaluator(cfg, Told())
    sides = []
    for i in range(4):
        ev._start(i, scene_seed(0, "dev", i))
        sides.append(np.sign(ev.env.door_y()))
    ev.close()
    assert seen == ["left", "right", "left", "right"] and sides == [-1, 1, -1, 1]
    run = evaluate(dataclasses.replace(cfg, progress=False), lambda: OraclePolicy())
    assert [e["task_info"]["direction"] for e in run["episodes"]] == seen
    assert run["task_options"] == {"direction": "alternate"}
    with pytest.raises(ValueError, match="left, right, both or alternate"):
        TaskConfig(name="drawer", direction="alternating")


def test_a_recorder_alternates_the_direction_by_episode_index():
    rec = make_recorder("drawer", "human", direction="alternate")
    pushes = []
    for i in range(3):
        rec._start(episode_seed(0, "human", i), i)
        pushes.append((rec.env.episode_info["direction"], np.sign(rec.env.door_y())))
    rec.close()
    assert pushes == [("left", -1), ("right", 1), ("left", -1)]


def test_eval_seeds_are_disjoint_from_training_seeds_and_between_splits():
    train = {
        episode_seed(0, s, i, a) for s in ("robot", "human") for i in range(500) for a in range(3)
    }
    dev = {scene_seed(0, "dev", i) for i in range(200)}
    test = {scene_seed(0, "test", i) for i in range(200)}
    assert len(dev) == len(test) == 200 and not (train & dev or train & test or dev & test)
    # dev is the stream every record before the split was evaluated on
    assert dev == {episode_seed(0, "eval", i) for i in range(200)}
    assert perturb_seed(0, "dev", 3) == episode_seed(0, "perturb", 3) != perturb_seed(0, "test", 3)
    with pytest.raises(ValueError, match="split must be one of dev, test"):
        scene_seed(0, "val", 0)


def test_evaluate_runs_the_split_it_is_given():
    """The same scene index is another scene on test; the record says which split ran."""
    from mtpi.evaluation.evaluator import evaluate

    base = dict(task=TaskConfig(name="lift"), num_episodes=1, max_steps=4, progress=False)
    runs = {
        split: evaluate(EvalConfig(split=split, **base), lambda: OraclePolicy())
        for split in ("dev", "test")
    }
    assert runs["dev"]["seeds"] == [scene_seed(0, "dev", 0)]
    assert runs["test"]["seeds"] == [scene_seed(0, "test", 0)]
    assert (runs["dev"]["split"], runs["test"]["split"]) == ("dev", "test")
    with pytest.raises(ValueError, match="split must be one of dev, test"):
        EvalConfig(split="tests")


def _eval(tmp_path, *overrides):
    args = [f"hydra.run.dir={tmp_path}/run", "progress=false", *overrides]
    return run_cli("mtpi.eval", *args, cwd=tmp_path)


@pytest.mark.slow  # 15-70 s each; the fast suite must stay under 15 min on 2 cores
def test_eval_cli_writes_results_and_videos(tmp_path):
    r = _eval(tmp_path, "policy=oracle", "task=lift", "num_episodes=2", "video=true")
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads((tmp_path / "run" / "results.json").read_text())
    m = res["metrics"]
    assert res["status"] == "ok" and m["success_rate"] == 1.0
    assert [e["seed"] for e in m["episodes"]] == [episode_seed(0, "eval", i) for i in range(2)]
    assert m["outcomes"]["success"] == 2 and sum(m["outcomes"].values()) == 2
    assert [e["outcome"] for e in m["episodes"]] == ["success", "success"]
    assert "lift: success 100% (2/2, 95% CI 34-100%); failures: none" in r.stdout
    assert set(m["timing_ms_per_cycle"]) == {"render", "policy", "geometry"}
    assert 0 < m["timing_ms_per_cycle"]["geometry"] < 50
    for i in range(2):
        cap = cv2.VideoCapture(str(tmp_path / "run" / "videos" / f"episode_{i:03d}.mp4"))
        n = 0
        while cap.read()[0]:
            n += 1
        assert n >= m["episodes"][i]["length_steps"] // 2


def test_eval_listed_episodes_are_those_test_scenes_again(tmp_path):
    """episodes=[1] re-runs test scene 1 alone: its seed, and the oracle's very same episode."""
    r = _eval(tmp_path, "policy=oracle", "task=lift", "episodes=[1]")
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads((tmp_path / "run" / "results.json").read_text())
    m = res["metrics"]
    assert m["num_episodes"] == 1 and m["seeds"] == [episode_seed(0, "eval", 1)]
    assert res["code"]["path"] == str(Path(mtpi.__file__).resolve().parent)  # the code that ran
    assert m["episodes"][0]["index"] == 1 and m["episodes"][0]["outcome"] == "success"


def test_two_workers_run_the_very_episodes_one_worker_runs(tmp_path):
    """evaluate.workers=2 (run.yaml's default) splits the scenes over two processes: each
    episode, its outcome and every plan of its trace (``trace=true``) are the ones a single
    process runs, in the same order; only the timings differ."""
    common = ["policy=oracle", "task=lift", "num_episodes=2", "max_steps=40", "trace=true"]
    episodes = {}
    for workers in (1, 2):
        (tmp_path / str(workers)).mkdir()
        r = _eval(tmp_path / str(workers), *common, f"workers={workers}")
        assert r.returncode == 0, r.stderr[-2000:]
        res = json.loads((tmp_path / str(workers) / "run" / "results.json").read_text())
        episodes[workers] = [
            {k: v for k, v in e.items() if k != "seconds"} for e in res["metrics"]["episodes"]
        ]
    assert [e["index"] for e in episodes[2]] == [0, 1]
    assert all(e["trace"] for e in episodes[1])  # plans were made: the comparison has content
    assert episodes[2] == episodes[1]


def test_eval_without_policy_is_one_line_error(tmp_path):
    r = _eval(tmp_path, "task=lift")
    assert r.returncode == 2 and r.stderr.strip().splitlines()[-1].startswith("error:")


@pytest.mark.parametrize(
    "override, words",
    [
        ("num_episodes=0", "num_episodes must be >= 1"),
        ("workers=0", "workers must be >= 1"),
        ("episodes=[-1]", "indices >= 0"),
        ("seed=-5", "seed must be a non-negative integer"),
    ],
)
def test_eval_bad_counts_are_one_line_errors(tmp_path, override, words):
    r = _eval(tmp_path, "policy=oracle", "task=lift", override)
    assert r.returncode == 2
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("error:") and words in last and "Traceback" not in r.stderr
    assert not (tmp_path / "run" / "results.json").exists()
