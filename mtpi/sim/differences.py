"""Every difference between the robot's and the hand's demonstrations, read from the code that
makes them and measured on the simulated bodies, as a page that cannot drift from the code.

    python -m mtpi.sim.differences [--page docs/demonstrators.md]

Three kinds: how a plan is executed (the style, ``conf/style/``: a knob), what the hand's
geometry forces on the plan (``experts.DRAWER_CONTACT``), and what each embodiment's sensing
gives (keypoints, tracking, grasp labels). ``tests/test_demo_style.py`` regenerates the page.
"""

from __future__ import annotations

import argparse
from dataclasses import fields
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf
from scipy.spatial.transform import Rotation

from mtpi.core.paths import CONF
from mtpi.sim import hand as hand_model
from mtpi.sim.config import DemoStyleConfig
from mtpi.sim.experts import DRAWER_CONTACT, style_preset
from mtpi.sim.tasks import DrawerEnv

STYLES = ("robot", "matched", "natural")  # the columns: the robot, the hand in either style
STYLE_MEANING = {  # one row per DemoStyleConfig field (a test checks none is missing)
    "speed": "speed along the path, m/s",
    "speed_jitter": "relative speed change drawn per segment",
    "via_noise": "via-point noise, m (uniform, half in z; none on precise waypoints)",
    "yaw_noise": "the hand's yaw offset drawn per demo, rad (the gripper: none)",
    "min_jerk": "segment profile: min-jerk, else constant speed",
    "push_speed_scale": "drawer push speed and its cap, times the robot's",
    "push_height": "drawer push: tool point above the table, m (-: the robot's, the door's half "
    "height, {door_half_height:g} m)",
}


def hand_extent(curl: float) -> dict[str, float]:
    """How far the hand's colliding geoms reach from its tool point (``GRASP_POINT``), m, palm
    down at yaw 0 with the fingers curled ``curl``: ``forward`` (+x, along the fingers),
    ``thumb_side`` (+y), ``pinky_side`` (-y), ``below`` (-z)."""
    import mujoco

    xml = f"<mujoco><worldbody>{hand_model.hand_xml(pos=(0, 0, 0))}</worldbody></mujoco>"
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    hand_model.HandController(model).set_curl(curl)
    mujoco.mj_forward(model, data)
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for g in np.flatnonzero(model.geom_conaffinity == hand_model.HAND_CONTACT_BIT):
        R, size = data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            reach = np.abs(R) @ size
        else:  # a capsule along its local z: half length, then its radius all round
            reach = np.abs(R[:, 2]) * size[1] + size[0]
        lo, hi = (
            np.minimum(lo, data.geom_xpos[g] - reach),
            np.maximum(hi, data.geom_xpos[g] + reach),
        )
    lo, hi = lo - hand_model.GRASP_POINT, hi - hand_model.GRASP_POINT
    return {"forward": hi[0], "thumb_side": hi[1], "pinky_side": -lo[1], "below": -lo[2]}


def gripper_extent(yaw: float) -> dict[str, float | str]:
    """How far the gripper's colliding meshes reach from its grip site, m, turned ``yaw`` about
    the vertical from its rest orientation (pointing down), fingers open: ``left`` (+y) and
    ``right`` (-y), each with the part that reaches farthest (``left_part``, ``right_part``:
    ``flange`` or ``finger``)."""
    from mtpi.sim.tasks import make_env

    env = make_env("drawer", "robot")
    try:
        env.reset(seed=0)
        for _ in range(15):  # open fully
            env.step(np.r_[np.zeros(6), -1.0])
        model, data = env.sim.model._model, env.mj_data
        grip = env.eef_pose()[0]
        turn = Rotation.from_euler("z", yaw).as_matrix()
        reach = {"flange": np.zeros(2), "finger": np.zeros(2)}  # (+y, -y) per part
        out: dict[str, float | str] = {}
        for g in env.robot_geoms:
            name = env.sim.model.geom_id2name(g) or ""
            gripper_mesh = name.startswith("gripper0_") and name.endswith("collision")
            if not gripper_mesh or model.geom_dataid[g] < 0:  # the arm's links, the pads
                continue
            mesh = model.geom_dataid[g]
            first, n = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            verts = model.mesh_vert[first : first + n] @ data.geom_xmat[g].reshape(3, 3).T
            rel = (data.geom_xpos[g] + verts - grip) @ turn.T
            part = "finger" if "finger" in name else "flange"
            reach[part] = np.maximum(reach[part], [rel[:, 1].max(), -rel[:, 1].min()])
        for i, side in enumerate(("left", "right")):
            part = max(reach, key=lambda k: reach[k][i])
            out[side], out[f"{side}_part"] = float(reach[part][i]), part
        return out
    finally:
        env.close()


def keypoint_anchors() -> dict[str, np.ndarray]:
    """The anchor keypoint minus the tool point, world metres, in the lift task's first frame
    (both embodiments at yaw 0: the gripper pointing down, the hand palm down): ``robot``,
    ``human`` (the wrist) and ``palm`` (the hand's ``hand_anchor=palm``)."""
    from mtpi.sim.tasks import make_env

    out = {}
    for embodiment in ("robot", "human"):
        env = make_env("lift", embodiment)
        try:
            env.reset(seed=0)
            anchor = env.keypoints_3d()[0]
            if embodiment == "human":
                pos, (w, x, y, z) = env.hand_home()
                tool = pos + Rotation.from_quat([x, y, z, w]).apply(hand_model.GRASP_POINT)
                out["palm"] = env.hand.palm_anchor_3d(env.mj_data) - tool
            else:
                tool = env.eef_pose()[0]
            out[embodiment] = anchor - tool
        finally:
            env.close()
    return out


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value:g}" if isinstance(value, float) else str(value)


def style_table() -> list[str]:
    presets = {name: style_preset(name) for name in STYLES}
    rows = ["| | robot | hand, `matched` | hand, `natural` (default) |", "|---|---|---|---|"]
    for f in fields(DemoStyleConfig):
        if f.name == "name":
            continue
        values = " | ".join(_cell(getattr(presets[s], f.name)) for s in STYLES)
        meaning = STYLE_MEANING[f.name].format(door_half_height=DrawerEnv.door_half[2])
        rows.append(f"| {meaning} (`{f.name}`) | {values} |")
    return rows


def drawer_table(hand: dict[str, float], gripper: dict[str, float | str]) -> list[str]:
    robot, human = DRAWER_CONTACT["robot"], DRAWER_CONTACT["human"]
    parts = {"flange": "the Panda hand's flange", "finger": "a finger"}
    side = min(  # the least a side push can lead by, at any curl
        min(e["thumb_side"], e["pinky_side"])
        for e in (hand_extent(c) for c in np.linspace(0.0, 1.0, 5))
    )
    return [
        "| | robot | hand | why the hand differs |",
        "|---|---|---|---|",
        f"| yaw at the door, rad | {robot.yaw:.3g} | {human.yaw:.3g} | turned as the gripper is, "
        f"the hand would lead the push with its fingertips (they reach {hand['forward']:.3f} m "
        "past the tool point) or its forearm; palm down, it pushes with its side |",
        f"| grip command | {robot.grip:g} | {human.grip:g} | half curled: the fingers' side is the "
        "pushing face (either way a non-prehensile push, grasp label 0) |",
        f"| what meets the door, and how far ahead of the tool point, m | pushing left (+y) "
        f"{parts[gripper['left_part']]}, {gripper['left']:.3f}; right "
        f"{parts[gripper['right_part']]}, {gripper['right']:.3f} (the open fingers straddle the "
        f"door) | left the thumb, {hand['thumb_side']:.3f}; right the pinky side, "
        f"{hand['pinky_side']:.3f} | the palm's width: a side push leads by at least {side:.3f} m "
        "at any curl. The hand's tracks carried on the robot stop short of the door by the "
        "difference (`policy.source=human`, [evaluation.md](evaluation.md)) |",
        f"| tool point to the door's edge before the push, m | {robot.clearance:g} | "
        f"{human.clearance:g} | a start closer than the part that leads puts it in the door |",
    ]


def keypoint_table(anchors: dict[str, np.ndarray]) -> list[str]:
    def where(v: np.ndarray) -> str:
        return f"{v[2]:+.3f} m up, {np.linalg.norm(v[:2]):.3f} m across"

    return [
        "| | robot | hand |",
        "|---|---|---|",
        "| anchor keypoint | the finger base (`_PANDA_KEYPOINTS`) | the wrist (hand joint 0) |",
        f"| anchor minus the tool point (world, at rest) | {where(anchors['robot'])} | "
        f"{where(anchors['human'])} |",
        f"| the same with `collect.human.embodiment.hand_anchor=palm` | - | "
        f"{where(anchors['palm'])} (`hand.PALM_ANCHOR`) |",
        "| finger keypoints | two points per finger (a1, a2 / b1, b2) | thumb joints 2, 4 and "
        "index joints 5, 8 (`DEFAULT_HAND_SUBSET`) |",
        "| 2D keypoints | exact projections of forward kinematics | an emulated hand tracker: "
        f"{_tracker()} |",
        "| grasp label | the gripper command | from the hand mask near the object: "
        f"{_grasp_label()} |",
    ]


def _human_yaml() -> dict:
    return OmegaConf.to_container(OmegaConf.load(CONF / "embodiment" / "human.yaml"))


def _tracker() -> str:
    t = _human_yaml()["tracker"]
    return (
        f"{t['noise_px']:g} px noise, {t['jitter_px']:g} px correlated jitter "
        f"(correlation {t['jitter_corr']:g}), dropped with probability {t['drop_prob']:g} for "
        f"{t['drop_len']} frames (`conf/embodiment/human.yaml`)"
    )


def _grasp_label() -> str:
    g = _human_yaml()["grasp_label"]
    return f"within {g['radius_px']:g} px for {g['consecutive']} consecutive frames"


def page() -> str:
    extent = hand_extent(DRAWER_CONTACT["human"].grip)
    parts = [
        "<!-- generated by python -m mtpi.sim.differences --page docs/demonstrators.md; "
        "do not edit -->",
        "# The two demonstrators: what differs between the robot's and the hand's demos",
        "",
        "Both embodiments follow one plan per task and scene (`mtpi/sim/experts.py`): the same "
        "waypoints for the *tool point* (the gripper's grip site, the hand's `GRASP_POINT` "
        "between thumb and fingers), the same yaw and grip commands. Everything that differs "
        "is below, read from the code and measured on the simulated bodies.",
        "",
        "## How a plan is executed: the style, a knob",
        "",
        "`style@collect.human.embodiment.style=matched|natural` (`conf/style/`; any field can "
        "be set, `collect.human.embodiment.style.speed=0.25`). The store key includes it.",
        "",
        *style_table(),
        "",
        "## What the hand's geometry forces: the drawer's contact",
        "",
        "Lift and serve: no difference in the plan. The drawer (`experts.DRAWER_CONTACT`; the "
        "hand measured at the push's curl, palm down):",
        "",
        *drawer_table(extent, gripper_extent(DRAWER_CONTACT["robot"].yaw)),
        "",
        "## What each embodiment's sensing gives",
        "",
        *keypoint_table(keypoint_anchors()),
        "",
    ]
    return "\n".join(parts)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--page", default=None, help="write the page here (default: print it)")
    a = p.parse_args(argv)
    text = page()
    if a.page:
        Path(a.page).write_text(text)
        print(f"page: {a.page}")
    else:
        print(text)


if __name__ == "__main__":
    main()
