"""The open-loop table (mtpi.analysis.open_loop) on real lift episodes: its errors against
predictors whose answers are known (the truth itself, no motion), a trained checkpoint end to
end through the command line, and the stores it refuses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mtpi.analysis import open_loop
from mtpi.core.checkpoint import read_checkpoint_info
from mtpi.core.errors import UserError
from mtpi.core.records import read_record
from mtpi.data.windows import WindowDataset
from mtpi.policies.base import Prediction
from mtpi.training import pipeline
from tests.test_train import config

STORE_EPISODES = (3, 4)  # robot, human lift episodes of the `stores` fixture (conftest)


class Replay:
    """Predicts what each window's demo did next (the windows come in the dataset's order), or,
    with ``still``, no motion and a closed gripper."""

    def __init__(self, dataset: WindowDataset, still: bool = False):
        self.batch = dataset.__getitems__(list(range(len(dataset))))
        self.still, self.cursor = still, 0

    def predict(self, obs) -> Prediction:
        kp, n = obs.keypoints, len(obs.keypoints)
        window = slice(self.cursor, self.cursor + n)
        self.cursor += n
        assert np.array_equal(kp, self.batch["keypoints"].numpy()[window])
        if self.still:
            tracks = np.repeat(kp[:, None], 16, axis=1)
            return Prediction(tracks=tracks, grasp=np.ones(tracks.shape[:2]))
        return Prediction(
            tracks=self.batch["future"].numpy()[window], grasp=self.batch["grasp"].numpy()[window]
        )


@pytest.fixture(scope="module")
def robot_windows(stores):
    return WindowDataset(stores / "robot", horizon=16, image_size=32)


def test_the_truth_scores_zero_and_agrees_in_heading(robot_windows):
    w = open_loop.window_errors(Replay(robot_windows), robot_windows)
    assert len(w) == len(robot_windows)
    assert np.allclose(w["err_px"], 0.0) and (w["still_px"] > 0).any()
    moving = w["heading_ok"].notna()
    assert moving.sum() > 0.3 * len(w)  # a lift moves most of the time
    assert (w.loc[moving, "heading_ok"] == 1.0).all() and (w["grasp_ok"] == 1.0).all()
    row = open_loop.summarise(w)
    assert row["track_px"] == pytest.approx(0.0, abs=1e-6) and row["heading"] == 1.0
    assert row["episodes"] == STORE_EPISODES[0]
    assert np.isclose(w["progress"].min(), 0.0) and np.isclose(w["progress"].max(), 1.0)


def test_no_motion_scores_the_no_motion_error_and_no_heading(robot_windows):
    w = open_loop.window_errors(Replay(robot_windows, still=True), robot_windows)
    assert np.allclose(w["err_px"], w["still_px"])
    moving = w["heading_ok"].notna()
    assert (w.loc[moving, "heading_ok"] == 0.0).all()  # a zero displacement agrees with none
    # a gripper always closed is right exactly where the demo grasps
    closed = (Replay(robot_windows).batch["grasp"].numpy() > 0.5).mean()
    assert 0 < closed < 1
    assert open_loop.summarise(w)["grasp_acc"] == pytest.approx(closed)


def test_a_checkpoint_through_the_command_line_and_the_stores_it_refuses(stores, tmp_path, capsys):
    job = tmp_path / "sweep" / "seed_0"
    result = pipeline.train(config(stores, job / "train", "trainer.steps=30"))
    robot, human = str(stores / "robot"), str(stores / "human")
    argv = [str(tmp_path / "sweep"), "--store", robot, "--store", human]
    open_loop.main([*argv, "--out", str(tmp_path / "record")])
    record = read_record(tmp_path / "record" / "results.json")
    assert record["kind"] == "open_loop" and record["status"] == "ok"
    rows = record["metrics"]["rows"]
    assert [(r["job"], r["store"]) for r in rows] == [("seed_0", "robot"), ("seed_0", "human")]
    assert [s["embodiment"] for s in record["stores"]] == ["robot", "human"]
    assert [s["episodes"] for s in record["stores"]] == list(STORE_EPISODES)
    assert all(r["windows"] > 0 and r["no_motion_px"] > 0 for r in rows)
    # seeded: the same command measures the same
    again = open_loop.open_loop_table([str(tmp_path / "sweep")], [robot, human])
    assert again["track_px"].tolist() == [r["track_px"] for r in rows]
    assert "| seed_0 | robot |" in capsys.readouterr().out

    info = read_checkpoint_info(result["checkpoint"])
    with pytest.raises(UserError, match="revision 1 of the lift scene.*collect it again"):
        open_loop.store_windows(robot, {**info, "revision": 2}, Path(result["checkpoint"]))
    with pytest.raises(UserError, match="holds task 'lift'.*trained on 'drawer'"):
        open_loop.store_windows(robot, {**info, "task": "drawer"}, Path(result["checkpoint"]))
    with pytest.raises(SystemExit) as exit_info:
        open_loop.main([str(tmp_path / "record"), "--store", robot])
    assert exit_info.value.code != 0
    assert "no checkpoint" in capsys.readouterr().err
