"""Episode outcomes decided from the simulator's state, on real robot episodes driven by the
scripted demonstrator (or stopped at a chosen point of it) without rendering."""

from __future__ import annotations

import numpy as np
import pytest

from mtpi.sim.experts import ScriptedExpert
from mtpi.sim.outcomes import (
    CONTROL_HZ,
    STILL_WINDOWS_S,
    STUCK_WINDOW_STEPS,
    outcome_counts,
    outcome_tracker,
)
from mtpi.sim.tasks import make_env
from mtpi.sim.tasks.base import TABLE_TOP


@pytest.fixture(scope="module")
def envs():
    made = {}

    def get(task: str, **options):
        key = (task, tuple(sorted(options.items())))
        if key not in made:
            made[key] = make_env(task, "robot", task_options=options)
        return made[key]

    yield get
    for env in made.values():
        env.close()


def drive(env, seed: int, until=None, then=None, then_steps: int = 0, max_steps: int = 600):
    """Run the demonstrator from ``reset(seed)`` until ``until(env)`` (or its end), then apply
    the fixed action ``then`` for ``then_steps`` steps; returns the tracker's result."""
    env.reset(seed=seed)
    expert = ScriptedExpert(env, np.random.default_rng([seed, 1]))
    tracker = outcome_tracker(env.task_name)
    for _ in range(max_steps):
        if expert.done or (until is not None and until(env)):
            break
        action = expert.act(env)
        env.step(action)
        tracker.update(env, action)
    for _ in range(then_steps):
        env.step(then)
        tracker.update(env, then)
    return tracker.result(env, env._check_success())


def still(gripper: float) -> np.ndarray:
    a = np.zeros(7)
    a[6] = gripper
    return a


def item_above(env, body: str, metres: float) -> bool:
    return env.body_pos(body)[2] > TABLE_TOP + env.half + metres


@pytest.mark.parametrize("task", ["lift", "serve", "drawer"])
def test_demonstrator_episode_is_a_success(envs, task):
    r = drive(envs(task, **({"direction": "left"} if task == "drawer" else {})), seed=3)
    assert r["outcome"] == "success"
    assert not r["stuck"] and r["first_stuck_step"] is None  # it never stands still for 3 s
    # the demonstrators keep the gripper vertical; pushing the door tips it ~11 degrees
    assert r["max_tilt_deg"] < (12.0 if task == "drawer" else 5.0)
    if task != "drawer":  # the demonstrator closes on the item's centre
        assert r["first_close_xy_cm"] < 1.5 and 0.0 < r["first_close_z_cm"] < 2.5  # OSC lag


@pytest.mark.parametrize("task", ["lift", "serve"])
def test_an_idle_arm_never_grasps_and_is_stuck(envs, task):
    r = drive(envs(task), seed=3, until=lambda env: True, then=still(-1), then_steps=80)
    assert r["outcome"] == "never_grasped"
    assert r["stuck"] and r["max_carried_cm"] == 0.0
    # still from the first step: stuck once the window is full, give or take OSC settling
    assert STUCK_WINDOW_STEPS <= r["first_stuck_step"] < STUCK_WINDOW_STEPS + 20
    # ... but it never moved: waiting, not stuck after moving (the early stop's criterion)
    assert set(r["first_still_step"].values()) == {None}


def test_an_arm_that_moves_then_stops_is_still_after_each_window(envs):
    """The demonstrator moves the arm (for at most 40 steps), then it holds still: every window
    sees the same stillness, which began once the arm had moved, so each window's first still
    step is that many seconds after one common step."""
    steps = []
    r = drive(
        envs("lift"),
        seed=3,
        until=lambda env: steps.append(1) or len(steps) > 40,
        then=still(-1),
        then_steps=CONTROL_HZ * max(STILL_WINDOWS_S) + 20,
    )
    first = {w: r["first_still_step"][f"{w:g}"] for w in STILL_WINDOWS_S}
    began = first[3] - 3 * CONTROL_HZ
    assert 0 < began <= 41, r  # the arm stood still from a step of the demonstrator's
    assert all(first[w] == began + w * CONTROL_HZ for w in STILL_WINDOWS_S), r
    assert r["first_stuck_step"] == first[3]  # it had moved: both rules see the same stillness


def test_an_idle_arm_never_touches_the_door(envs):
    r = drive(envs("drawer", direction="left"), 3, lambda e: True, still(-1), STUCK_WINDOW_STEPS)
    assert r["outcome"] == "never_touched"
    assert r["stuck"] and r["door_open_cm"] > 10.0


def test_serve_opening_the_gripper_mid_carry_is_a_drop(envs):
    env = envs("serve")
    r = drive(env, 5, lambda e: item_above(e, "item", 0.08), still(-1), then_steps=40)
    assert r["outcome"] == "dropped"
    assert r["max_carried_cm"] > 8.0
    assert r["item_to_plate_cm"] > 100 * env.plate_radius  # item and plate sides are opposite


def test_serve_holding_still_mid_carry_is_carried_not_placed(envs):
    r = drive(envs("serve"), 5, lambda e: item_above(e, "item", 0.08), still(1), then_steps=80)
    assert r["outcome"] == "carried_not_placed"
    assert r["stuck"]


def test_lift_opening_the_gripper_below_the_goal_is_a_drop(envs):
    r = drive(envs("lift"), 5, lambda e: item_above(e, "cube", 0.05), still(-1), then_steps=40)
    assert r["outcome"] == "dropped"
    assert 5.0 < r["max_carried_cm"] < 10.0


def test_drawer_pushed_partway_is_short(envs):
    env = envs("drawer", direction="left")
    start = {}

    def halfway(e):
        start.setdefault("y", e.door_y())
        return abs(e.door_y()) < 0.6 * abs(start["y"])

    r = drive(env, 3, halfway, still(-1), then_steps=5)
    assert r["outcome"] == "pushed_short"
    assert 1.5 < r["door_open_cm"] < 0.7 * 100 * abs(start["y"])


def test_outcome_counts_keep_every_outcome_in_order():
    counts = outcome_counts("serve", [{"outcome": "dropped"}, {"outcome": "success"}] * 2)
    assert list(counts)[0] == "never_grasped" and list(counts)[-1] == "success"
    assert counts["dropped"] == 2 and counts["success"] == 2 and sum(counts.values()) == 4
