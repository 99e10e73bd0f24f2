"""The demonstrators page (``mtpi.studies.demonstrators``, docs/demonstrators.md): regenerated
from the code, and its measured reasons checked against the contacts and lags they justify."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mtpi.sim.config import DemoStyleConfig
from mtpi.sim.experts import style_preset
from mtpi.sim.tasks.drawer.env import DRAWER_CONTACT, GRIPPER_FLANGE_HEIGHT
from mtpi.studies import demonstrators


def test_the_demonstrators_page_is_what_the_code_generates():
    """docs/demonstrators.md lists every difference from the code and the bodies: regenerated
    here, so a changed constant, a new style field or a moved keypoint shows as a diff."""
    assert set(demonstrators.STYLE_MEANING) == {
        f for f in vars(DemoStyleConfig()) if f != "name"
    }, "every style field needs its row"
    page = Path(__file__).resolve().parents[2] / "docs" / "demonstrators.md"
    assert page.read_text() == demonstrators.page(), (
        "docs/demonstrators.md is stale: python -m mtpi.studies.demonstrators --page docs/demonstrators.md"
    )
    # the measured reasons agree with the contact they justify: each start clears the part that
    # leads; the gripper's leading finger meets the door within 2 cm of where the hand's side
    # does (thumb or pinky), and the flange's height is the one the push height is built on
    hand = demonstrators.hand_extent(DRAWER_CONTACT["human"].grip)
    gripper = demonstrators.gripper_extent()
    assert hand["thumb_side"] < DRAWER_CONTACT["human"].clearance
    assert gripper["finger_side"] < DRAWER_CONTACT["robot"].clearance
    for side in ("thumb_side", "pinky_side"):
        assert abs(gripper["finger_side"] - hand[side]) < 0.02, (side, gripper, hand)
    assert gripper["flange_height"] == pytest.approx(GRIPPER_FLANGE_HEIGHT, abs=1e-3)
    # the arm lags its targets; a hand with follow_tau=0 moves at the plan's speed from the first
    # step, and the matched hand (follow_tau) follows the gripper's own path within 5 mm
    paths = demonstrators.follow_paths()
    speeds = demonstrators.follow_speeds(paths)
    np.testing.assert_allclose(speeds["at_once"], style_preset("matched").speed, rtol=0.02)
    assert speeds["robot"][0] < 0.5 * speeds["at_once"][0] and np.all(np.diff(speeds["robot"]) > 0)
    np.testing.assert_allclose(speeds["matched"], speeds["robot"], rtol=0.2)
    apart = {k: np.linalg.norm(paths[k] - paths["robot"], axis=1) for k in ("matched", "at_once")}
    assert apart["matched"].mean() < 0.005 < 0.02 < apart["at_once"].mean()
    # hand_anchor=palm puts the hand's anchor where the robot's sits, within a centimetre
    anchors = demonstrators.keypoint_anchors()
    assert np.linalg.norm(anchors["palm"] - anchors["robot"]) < 0.01
    assert np.linalg.norm(anchors["human"] - anchors["robot"]) > 0.05  # the wrist does not


def test_the_matched_hand_is_told_to_grasp_where_the_lagging_gripper_is():
    """The grip command comes at the same step of the plan for every body; the arm and the
    matched hand lag their targets alike, so both get it ~2 cm above the object's centre (a
    robot replaying the hand's tracks closes there, as one replaying its own demos does), a hand
    that does not lag gets it at the centre. Lift and serve, 4 scenes each (the page's table)."""
    for task, by_body in demonstrators.grasp_closes().items():
        robot, matched, at_once = by_body["robot"], by_body["matched"], by_body["at_once"]
        np.testing.assert_array_equal(matched[:, 0], robot[:, 0], err_msg=task)
        np.testing.assert_array_equal(at_once[:, 0], robot[:, 0], err_msg=task)
        assert np.all(robot[:, 3] > 0.015), (task, robot)  # the arm is still descending
        assert np.abs(matched[:, 3] - robot[:, 3]).max() < 0.008, (task, matched, robot)
        assert np.abs(at_once[:, 3] - robot[:, 3]).min() > 0.015, (task, at_once, robot)
