"""Every difference between the robot's and the hand's demonstrations, read from the code that
makes them and measured on the simulated bodies, as a page that cannot drift from the code.

    python -m mtpi.studies.demonstrators [--page docs/demonstrators.md]

Four kinds: how a plan is executed (the style, ``conf/style/``: a knob), what the hand's
geometry forces on the plan (``DRAWER_CONTACT``), how each body follows the plan's
targets (the arm's controller, the hand's mocap), and what each embodiment's sensing gives
(keypoints, tracking, grasp labels). ``tests/test_demo_style.py`` regenerates the page.
"""

from __future__ import annotations

import functools
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from mtpi.core.commands import command_parser
from mtpi.core.paths import CONF
from mtpi.sim import hand as hand_model
from mtpi.sim.config import DemoStyleConfig, TaskConfig
from mtpi.sim.experts import style_preset
from mtpi.sim.tasks import task_names, task_spec
from mtpi.sim.tasks.base import HAND_ENTRY, ROBOT_REST_GRIP, TABLE_TOP
from mtpi.sim.tasks.drawer.env import (
    DRAWER_CONTACT,
    DRAWER_PUSH_HEIGHT,
    FLANGE_ABOVE_DOOR,
    DrawerEnv,
)

STYLES = ("robot", "matched", "natural")  # the columns: the robot, the hand in either style
STYLE_MEANING = {  # one row per DemoStyleConfig field (a test checks none is missing)
    "speed": "speed along the path, m/s",
    "speed_jitter": "relative speed change drawn per segment",
    "via_noise": "via-point noise, m (uniform, half in z; none on precise waypoints)",
    "yaw_noise": "the hand's yaw offset drawn per demo, rad (the gripper: none)",
    "min_jerk": "segment profile: min-jerk, else constant speed",
    "push_speed_scale": "drawer push speed and its cap, times the robot's",
    "push_height": "drawer push: tool point above the table, m (-: the plan's, {push_height:.3f} m)",
    "follow_tau": "the hand's tool point follows its targets as a critically damped "
    "second-order system of this time constant, s (0: at once; the robot: its arm's controller)",
    "start_at_robot_rest": "the tool point starts where the gripper's grip site rests, {rest}; "
    "else where the hand enters, {entry} ({away:.3f} m away)",
    "hand_anchor": "the hand's anchor keypoint, unless `embodiment.hand_anchor` sets one (the "
    "robot's: its finger base; below, where each sits)",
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


def gripper_extent() -> dict[str, float]:
    """How far the gripper's collision meshes reach from its grip site, m, at yaw 0 (fingers
    opening along world y) with the gripper open: ``finger_side`` (the outer face of either
    finger, along y) and ``flange_height`` (the hand's underside above the grip site)."""
    from mtpi.sim.tasks import make_env

    env = make_env("drawer", "robot")
    try:
        env.reset(seed=0)
        for _ in range(15):  # open fully
            env.step(np.r_[np.zeros(6), -1.0])
        model, data = env.sim.model._model, env.mj_data
        grip = env.eef_pose()[0]
        side, flange = 0.0, np.inf
        for g in env.robot_geoms:
            name = env.sim.model.geom_id2name(g) or ""
            if not name.endswith("collision") or model.geom_dataid[g] < 0:
                continue
            mesh = model.geom_dataid[g]
            first, n = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            verts = model.mesh_vert[first : first + n] @ data.geom_xmat[g].reshape(3, 3).T
            rel = data.geom_xpos[g] + verts - grip
            if "finger" in name:
                side = max(side, float(np.abs(rel[:, 1]).max()))
            elif name.endswith("hand_collision"):
                flange = float(rel[:, 2].min())
        return {"finger_side": side, "flange_height": flange}
    finally:
        env.close()


FOLLOW_TIMES = (0.1, 0.2, 0.3, 0.5)  # s after a demo starts
FOLLOW_SECONDS = 4.5  # the path compared: the drawer's approach and the push's start


@functools.cache  # simulated once per process (the page and its test read it)
def follow_paths() -> dict[str, np.ndarray]:
    """The tool point's path, (T, 3) m at every control step of the first ``FOLLOW_SECONDS`` of
    a drawer demo (scene 0, both bodies in the same scene), each body executing the robot's
    plan: ``robot`` (its grip site, moved by the arm's controller), ``matched`` (the hand under
    the matched style) and ``at_once`` (the same with ``follow_tau=0``)."""
    from mtpi.sim.experts import ScriptedExpert
    from mtpi.sim.tasks import make_env

    out = {}
    for name, (embodiment, style) in _bodies().items():
        env = make_env("drawer", embodiment)
        try:
            env.reset(seed=0)
            expert = ScriptedExpert(env, np.random.default_rng(0), style)
            path = [_tool_point(env)]
            for _ in range(int(round(FOLLOW_SECONDS / env.control_timestep))):
                _step(env, expert)
                path.append(_tool_point(env))
            out[name] = np.array(path)
        finally:
            env.close()
    return out


def _step(env, expert) -> None:
    """One control step of a scripted demonstrator (no action yet: hold still)."""
    action = expert.act(env)
    env.step(action if action is not None else np.zeros(env.action_dim))


def _bodies() -> dict[str, tuple[str, DemoStyleConfig]]:
    """The bodies compared on the robot's plan: name -> (embodiment, style)."""
    matched = style_preset("matched")
    return {
        "robot": ("robot", style_preset("robot")),
        "matched": ("human", matched),
        "at_once": ("human", replace(matched, follow_tau=0.0)),
    }


# the tasks that grasp, and what they grasp (their TaskSpec.grasps)
GRASP_TASKS = {t: task_spec(t).grasps for t in task_names() if task_spec(t).prehensile}
GRASP_SCENES = (0, 1, 2, 3)


@functools.cache  # simulated once per process (the page and its test read it)
def grasp_closes() -> dict[str, dict[str, np.ndarray]]:
    """Where each body (``_bodies``) is when its demonstrator first commands the grip closed,
    scenes ``GRASP_SCENES``: ``{task: {body: (S, 4)}}``, each row the control step and the tool
    point minus the grasped object's centre (m, world). A robot that replays the hand's tracks
    closes at the hand's command (``oracle.hand_motion_on_robot``)."""
    from mtpi.sim.experts import ScriptedExpert
    from mtpi.sim.tasks import make_env

    out: dict[str, dict[str, np.ndarray]] = {}
    for task, item in GRASP_TASKS.items():
        out[task] = {}
        for name, (embodiment, style) in _bodies().items():
            env = make_env(task, embodiment)
            rows = []
            try:
                for scene in GRASP_SCENES:
                    env.reset(seed=scene)
                    expert = ScriptedExpert(env, np.random.default_rng([scene, 1]), style)
                    centre = env.body_pos(item).copy()
                    step = 0
                    while not expert.grip_closed:
                        if step == TaskConfig().max_steps:
                            raise RuntimeError(
                                f"{task} scene {scene}: the {name} demonstrator never commanded "
                                f"the grip closed in {step} steps; check its plan (mtpi/sim/tasks/{task}/env.py)"
                            )
                        _step(env, expert)
                        step += 1
                    rows.append([step, *(_tool_point(env) - centre)])
            finally:
                env.close()
            out[task][name] = np.array(rows)
    return out


def follow_speeds(paths: dict[str, np.ndarray]) -> dict[str, list[float]]:
    """Each path's speed, m/s, ``FOLLOW_TIMES`` after the start."""
    from mtpi.sim.outcomes import CONTROL_HZ

    out = {}
    for name, path in paths.items():
        speed = np.linalg.norm(np.diff(path, axis=0), axis=1) * CONTROL_HZ
        out[name] = [float(speed[int(round(t * CONTROL_HZ)) - 1]) for t in FOLLOW_TIMES]
    return out


def _tool_point(env) -> np.ndarray:
    if env.embodiment == "robot":
        return env.eef_pose()[0].copy()
    return env.hand.tool_point_3d(env.mj_data)


def follow_table(paths: dict[str, np.ndarray]) -> list[str]:
    times = ", ".join(f"{t:g}" for t in FOLLOW_TIMES)
    speeds = {k: ", ".join(f"{v:.3f}" for v in vs) for k, vs in follow_speeds(paths).items()}
    apart = {
        k: 1000 * float(np.linalg.norm(paths[k] - paths["robot"], axis=1).mean())
        for k in ("matched", "at_once")
    }
    tau = style_preset("matched").follow_tau
    return [
        f"| | robot | hand, `matched` (`follow_tau={tau:g}`) | hand, `follow_tau=0` |",
        "|---|---|---|---|",
        f"| tool point speed {times} s after the demo starts, m/s (the plan: "
        f"{style_preset('robot').speed:g}) | {speeds['robot']} | {speeds['matched']} | "
        f"{speeds['at_once']} |",
        f"| mean distance from the robot's tool point at the same step, first "
        f"{FOLLOW_SECONDS:g} s, mm | 0 | {apart['matched']:.1f} | {apart['at_once']:.1f} |",
    ]


def grasp_table(closes: dict[str, dict[str, np.ndarray]]) -> list[str]:
    scenes = f"scenes {GRASP_SCENES[0]}-{GRASP_SCENES[-1]}"
    rows = [
        "| where the tool point is when the grip is first commanded closed, cm from the "
        f"object's centre (mean of {scenes}): above / beside; control step | robot | hand, "
        "`matched` | hand, `follow_tau=0` |",
        "|---|---|---|---|",
    ]
    for task, by_body in closes.items():
        cells = []
        for name in ("robot", "matched", "at_once"):
            c = by_body[name]
            beside = 100 * np.linalg.norm(c[:, 1:3], axis=1).mean()
            steps = ", ".join(str(int(s)) for s in c[:, 0])
            cells.append(f"{100 * c[:, 3].mean():+.1f} / {beside:.1f}; {steps}")
        rows.append(f"| {task} | " + " | ".join(cells) + " |")
    return rows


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
                tool = hand_model.tool_from_wrist(*env.hand_home())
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


def starts() -> dict[str, str | float]:
    """Where the tool point starts: the gripper's rest and the hand's entry (world m)."""
    entry = hand_model.tool_from_wrist(*HAND_ENTRY)
    away = float(np.linalg.norm(entry - ROBOT_REST_GRIP))
    return {"rest": _point(ROBOT_REST_GRIP), "entry": _point(entry), "away": away}


def _point(p) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in p) + ")"


def style_table() -> list[str]:
    presets = {name: style_preset(name) for name in STYLES}
    rows = ["| | robot | hand, `matched` | hand, `natural` (default) |", "|---|---|---|---|"]
    for f in fields(DemoStyleConfig):
        if f.name == "name":
            continue
        values = " | ".join(
            "-" if (s, f.name) == ("robot", "hand_anchor") else _cell(getattr(presets[s], f.name))
            for s in STYLES
        )  # the gripper has no hand anchor
        meaning = STYLE_MEANING[f.name].format(push_height=DRAWER_PUSH_HEIGHT, **starts())
        rows.append(f"| {meaning} (`{f.name}`) | {values} |")
    return rows


def drawer_table(hand: dict[str, float], gripper: dict[str, float]) -> list[str]:
    robot, human = DRAWER_CONTACT["robot"], DRAWER_CONTACT["human"]
    height = DRAWER_PUSH_HEIGHT
    return [
        "| | robot | hand | why |",
        "|---|---|---|---|",
        f"| yaw at the door, rad | {robot.yaw:.3g} | {human.yaw:.3g} | both lead the push with "
        "their side: the gripper's fingers open along it; the hand palm down (turned a quarter, "
        f"it would lead with its fingertips, {hand['forward']:.3f} m past the tool point, or its "
        "forearm) |",
        f"| grip command | {robot.grip:g} | {human.grip:g} | the hand half curled: the fingers' "
        "side is the pushing face (either way a non-prehensile push, grasp label 0) |",
        f"| what meets the door, and how far ahead of the tool point, m | the leading finger's "
        f"outer face, {gripper['finger_side']:.3f} | the thumb, {hand['thumb_side']:.3f} "
        f"(pushing left, +y); the pinky side, {hand['pinky_side']:.3f} (right) | the bodies: "
        f"the hand's tracks carried on the robot push the door "
        f"{gripper['finger_side'] - hand['thumb_side']:+.3f} m (left) and "
        f"{gripper['finger_side'] - hand['pinky_side']:+.3f} m (right) farther than the hand did "
        "(the success band: the door within 0.015 m of closed, either side) |",
        f"| tool point to the door's edge before the push, m | {robot.clearance:g} | "
        f"{human.clearance:g} | clear of the part that leads: a start closer puts it in the "
        "door |",
        f"| push height: tool point above the table, m | {height:.3f} | {height:.3f} under "
        "`matched` (the style's `push_height` otherwise) | the gripper's flange, "
        f"{gripper['flange_height']:.3f} m above its grip site and 0.2 m wide, passes "
        f"{FLANGE_ABOVE_DOOR:g} m above the door's top ({DrawerEnv.door_top() - TABLE_TOP:.3f} m), "
        "so the finger alone pushes (`DRAWER_PUSH_HEIGHT`). A lower push (`natural`'s) "
        "the hand can make and the robot cannot follow: its flange would meet the door first |",
    ]


def keypoint_table(anchors: dict[str, np.ndarray]) -> list[str]:
    def where(v: np.ndarray) -> str:
        return f"{v[2]:+.3f} m up, {np.linalg.norm(v[:2]):.3f} m across"

    return [
        "| | robot | hand |",
        "|---|---|---|",
        "| anchor keypoint | the finger base (`_PANDA_KEYPOINTS`) | the wrist (hand joint 0) "
        "under `natural`, the palm point under `matched` (the style's `hand_anchor`) |",
        f"| anchor minus the tool point (world, at rest; the hand: its wrist) | {where(anchors['robot'])} | "
        f"{where(anchors['human'])} |",
        f"| the same with the palm anchor (`matched`, or `hand_anchor=palm`) | - | "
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
    where = (
        "in the tasks that grasp (not the drawer's push: 0 there, as in the paper)"
        if g["prehensile_only"]
        else "in every task"
    )
    return f"within {g['radius_px']:g} px for {g['consecutive']} consecutive frames, {where}"


def page() -> str:
    extent = hand_extent(DRAWER_CONTACT["human"].grip)
    parts = [
        "<!-- generated by python -m mtpi.studies.demonstrators --page docs/demonstrators.md; "
        "do not edit -->",
        "# The two demonstrators: what differs between the robot's and the hand's demos",
        "",
        "Both embodiments follow one plan per task and scene (each task's `plan`, `mtpi/sim/tasks/<task>/env.py`): the same "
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
        "Lift and serve: no difference in the plan. The drawer (`DRAWER_CONTACT`, `mtpi/sim/tasks/drawer/env.py`; the "
        "hand measured at the push's curl, palm down):",
        "",
        *drawer_table(extent, gripper_extent()),
        "",
        "## How each body follows its demonstrator's targets",
        "",
        "The arm's operational-space controller accelerates the gripper toward its targets and "
        "lags them; the hand is a mocap body that reaches each target within its control step, "
        "unless the style makes it follow as the arm does (`follow_tau`, a critically damped "
        "second-order response; the drawer, scene 0, both bodies on the robot's plan):",
        "",
        *follow_table(follow_paths()),
        "",
        "Both bodies get the grip command at the same step of the plan; a body that lags its "
        "targets gets it above the object and keeps descending while its fingers close. In the "
        "tasks that grasp:",
        "",
        *grasp_table(grasp_closes()),
        "",
        "## What each embodiment's sensing gives",
        "",
        *keypoint_table(keypoint_anchors()),
        "",
    ]
    return "\n".join(parts)


def main(argv=None) -> None:
    p = command_parser(__doc__)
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
