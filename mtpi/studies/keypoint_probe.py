"""The keypoint-probe table of a sweep of training jobs: for each job, the human anchor, whether
the retargeter was on, how well a linear probe tells robot from human conditioning keypoints
(balanced accuracy, 0.5 = chance) and the keypoint-spacing gap before / after retargeting.

    python -m mtpi.studies.keypoint_probe analysis/results/keypoint_probe_drawer
"""

from __future__ import annotations

import pandas as pd

from mtpi.analysis.report import markdown_table
from mtpi.analysis.sweep import job_folders
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.records import read_record
from mtpi.core.schema import HAND_JOINT_NAMES, NUM_HAND_JOINTS


def anchor_name(hand_subset: list[int] | None) -> str | None:
    """The hand joint a human store's anchor keypoint is (``palm``: ``hand_anchor=palm``)."""
    if not hand_subset:
        return None
    first = hand_subset[0]
    return "palm" if first == NUM_HAND_JOINTS else HAND_JOINT_NAMES[first]


def probe_table(root) -> pd.DataFrame:
    """One row per finished training job below ``root`` that measured the keypoint probe."""
    rows = []
    for job in job_folders(root):
        res = read_record(job / "results.json")
        probe = (res or {}).get("keypoint_probe") or {}
        if "balanced_acc" not in probe:
            continue
        retargeter = res.get("retargeter") or {}
        rows.append(
            {
                "job": job.name,
                "anchor": anchor_name(res["data"]["human"].get("hand_subset")),
                "retarget": res["choices"].get("retarget"),
                "probe_acc": probe["balanced_acc"],
                "windows": f"{probe['robot_windows']} + {probe['human_windows']}",
                "folds": probe["folds"],
                "spacing_gap_px": retargeter.get("robot_spacing_gap_px"),
                "retargeted_gap_px": retargeter.get("retargeted_spacing_gap_px"),
            }
        )
    if not rows:
        raise FileNotFoundError(f"no training job with a keypoint probe below {root}")
    return pd.DataFrame(rows)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("sweep", help="a folder of training jobs (multirun/NAME or its record)")
    a = p.parse_args(argv)
    with bad_input_exits():
        table = probe_table(a.sweep)
    print(markdown_table(table.round(3)))


if __name__ == "__main__":
    main()
