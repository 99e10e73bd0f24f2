"""The demonstrator's style (``conf/style/``): ``matched`` executes a plan as the robot's
demonstrator does, ``natural`` (the hand's default) as a person would; the store key tells them
apart. Checked on the plans and the per-step targets themselves, in the drawer task."""

from __future__ import annotations

import numpy as np
import pytest

from mtpi.data.store_key import store_name
from mtpi.sim.config import DemoStyleConfig
from mtpi.sim.experts import ScriptedExpert, style_preset
from mtpi.sim.tasks import make_env
from mtpi.sim.tasks.base import TABLE_TOP, Waypoint
from mtpi.sim.tasks.drawer.env import DRAWER_CONTACT


@pytest.fixture(scope="module")
def drawers():
    envs = {
        e: make_env("drawer", e, task_options={"direction": "left"}) for e in ("robot", "human")
    }
    for env in envs.values():
        env.reset(seed=3)
    yield envs
    for env in envs.values():
        env.close()


def targets(env, style: DemoStyleConfig, start: np.ndarray) -> list[np.ndarray]:
    """The tool point's per-step targets of the approach (plan waypoints 0 and 1) from ``start``."""
    expert = ScriptedExpert(env, np.random.default_rng([3, 1]), style)
    expert.current = Waypoint(start, expert.plan[0].yaw, expert.plan[0].grip)
    out = []
    for wp in expert.plan[:2]:
        segment = expert._segment(wp)
        expert.current = segment[-1]
        out += [t.pos for t in segment]
    return out


def test_matched_hand_follows_the_robots_targets_where_its_geometry_allows(drawers):
    robot, human = drawers["robot"], drawers["human"]
    start = np.array([0.0, -0.25, TABLE_TOP + 0.2])
    by_robot = targets(robot, style_preset("robot"), start)
    matched = targets(human, style_preset("matched"), start)
    natural = targets(human, style_preset("natural"), start)
    # same timing and the same path (the clearances agree: contact_shift is none)
    assert len(matched) == len(by_robot) and len(natural) < len(by_robot)  # natural: faster
    offset = DRAWER_CONTACT["human"].clearance - DRAWER_CONTACT["robot"].clearance
    np.testing.assert_allclose(matched[-1] - by_robot[-1], [0, -offset, 0], atol=1e-9)  # left: +y
    # contact_shift takes the hand's push start to the robot's (the oracle's human_at_contact)
    np.testing.assert_allclose(matched[-1] + human.contact_shift(), by_robot[-1], atol=1e-9)
    # the push height: the robot's under matched, low on the door under natural
    assert matched[-1][2] == pytest.approx(by_robot[-1][2])
    assert natural[-1][2] == pytest.approx(TABLE_TOP + style_preset("natural").push_height)
    # min-jerk (natural) starts slower than the constant speed (matched) over the same path
    steps = np.linalg.norm(np.diff(np.array(natural[: len(natural) // 4]), axis=0), axis=1)
    assert steps[0] < steps[-1]


def test_matched_hand_starts_where_the_gripper_rests_and_natural_where_the_hand_enters(drawers):
    """The start is part of the execution: ``ROBOT_REST_GRIP`` is where the simulated gripper
    rests after a reset, and the first stored frame of a matched hand has its tool point there
    (the hand's body as simulated, not the plan's numbers); a natural hand's is the entry pose's."""
    from scipy.spatial.transform import Rotation

    from mtpi.sim import hand as hand_model
    from mtpi.sim.tasks.base import HAND_ENTRY, ROBOT_REST_GRIP

    robot, human = drawers["robot"], drawers["human"]
    robot.reset(seed=4)
    np.testing.assert_allclose(robot.eef_pose()[0], ROBOT_REST_GRIP, atol=2e-5)

    def tool_point_at_start(style: str) -> np.ndarray:
        human.reset(seed=4)
        ScriptedExpert(human, np.random.default_rng([4, 1]), style_preset(style))
        body = human.hand.root_body
        R = human.mj_data.xmat[body].reshape(3, 3)
        return human.mj_data.xpos[body] + R @ hand_model.GRASP_POINT

    np.testing.assert_allclose(tool_point_at_start("matched"), ROBOT_REST_GRIP, atol=1e-6)
    wrist, quat_wxyz = HAND_ENTRY
    entry = wrist + Rotation.from_quat(quat_wxyz, scalar_first=True).apply(hand_model.GRASP_POINT)
    np.testing.assert_allclose(tool_point_at_start("natural"), entry, atol=1e-6)
    assert np.linalg.norm(entry - ROBOT_REST_GRIP) > 0.05


def test_the_store_key_tells_styles_apart():
    def key(style: str) -> str:
        emb = {"name": "human", "style": vars(style_preset(style))}
        collect = {"task": {"name": "drawer"}, "embodiment": emb, "record": {}}
        return store_name({**collect, "num_episodes": 10, "seed": 0})

    assert key("matched") != key("natural")
    assert key("matched").rsplit("_", 1)[0] == key("natural").rsplit("_", 1)[0]  # same name


def test_stores_and_checkpoints_of_another_scene_revision_are_not_used(monkeypatch):
    """A changed scene or plan (``TaskSpec.revision``) gets new stores, and a model trained on
    another revision is refused (a checkpoint without one is revision 1)."""
    from dataclasses import replace

    from mtpi.core.errors import UserError
    from mtpi.evaluation.job import check_revision
    from mtpi.sim import tasks

    def key(task: str) -> str:
        emb = {"name": "robot", "style": vars(style_preset("robot"))}
        collect = {"task": {"name": task}, "embodiment": emb, "record": {}}
        return store_name({**collect, "num_episodes": 10, "seed": 0})

    before = {task: key(task) for task in ("lift", "drawer")}
    drawer = tasks.task_spec("drawer")
    monkeypatch.setitem(tasks._specs(), "drawer", replace(drawer, revision=drawer.revision + 1))
    assert key("drawer") != before["drawer"] and key("lift") == before["lift"]
    check_revision(None, "lift", "ck")  # lift has only ever had revision 1
    check_revision(drawer.revision + 1, "drawer", "ck")
    with pytest.raises(UserError, match="trained on revision 1 of the drawer scene"):
        check_revision(None, "drawer", "ck")


def test_matched_is_the_robots_execution_and_a_bad_style_fails_loudly():
    robot, matched = vars(style_preset("robot")), vars(style_preset("matched"))
    not_execution = ("name", "hand_anchor")
    assert {k: v for k, v in matched.items() if k not in not_execution} == {
        k: v for k, v in robot.items() if k not in not_execution
    }
    assert (matched["hand_anchor"], style_preset("natural").hand_anchor) == ("palm", "wrist")
    with pytest.raises(ValueError, match="style.hand_anchor must be wrist or palm"):
        DemoStyleConfig(hand_anchor="thumb")
    with pytest.raises(ValueError, match="unknown demonstrator style 'fast'"):
        style_preset("fast")
    with pytest.raises(ValueError, match="speed_jitter"):
        DemoStyleConfig(speed_jitter=1.5)


def test_a_run_chooses_the_human_style_by_one_override_and_its_store_changes():
    from mtpi.config import typed
    from tests.test_configs import composed

    default = composed("run", ["task=drawer", "out=/tmp/x"])
    matched = composed(
        "run",
        ["task=drawer", "out=/tmp/x", "style@collect.human.embodiment.style=matched"],
    )
    assert typed(default).collect.human.embodiment.style == style_preset("natural")
    assert typed(matched).collect.human.embodiment.style == style_preset("matched")
    assert typed(matched).collect.robot.embodiment.style == style_preset("robot")
    assert matched.data.human_path != default.data.human_path
    assert matched.data.robot_path == default.data.robot_path


def test_the_style_carries_the_anchor_and_an_explicit_anchor_wins():
    """``matched`` brings the palm anchor, ``natural`` the wrist; ``hand_anchor=...`` overrides
    either. The store names are those the same demos had before styles named an anchor
    (matched + ``hand_anchor=palm`` was ``f703cb30``): the anchor is keyed once."""
    from mtpi.config import typed
    from tests.test_configs import composed

    def human(*overrides):
        cfg = composed("run", ["task=drawer", "out=/tmp/x", *overrides])
        return typed(cfg).collect.human.embodiment.hand_anchor, cfg.data.human_path[-8:]

    matched = "style@collect.human.embodiment.style=matched"
    assert human() == ("wrist", "a64d1f58")
    assert human(matched) == ("palm", "f703cb30")
    assert human(matched, "collect.human.embodiment.hand_anchor=wrist") == ("wrist", "9a2402b7")
    assert human("collect.human.embodiment.hand_anchor=palm") == ("palm", "2d20f96a")
