"""Where a drawer push loses the door (mtpi.studies.push_trace): its figures against a
hand-made trace, and the committed table against the record it was generated from."""

from __future__ import annotations

from pathlib import Path

import pytest

from mtpi.studies.push_trace import push_rows, push_table

TOP = 0.924  # m, the door's top edge


def point(step, door_y, grip):
    """A trace point: the door body at (0.5, door_y, 0.87), the grip site at ``grip`` (m)."""
    return {"step": step, "object_pos": [0.5, door_y, 0.87], "grip_pos": list(grip)}


def episode(index, trace, outcome="pushed_short", door_open_cm=4.0):
    return {"index": index, "task_info": {"direction": "left"}, "outcome": outcome,
            "door_open_cm": door_open_cm, "trace": trace}  # fmt: skip


def test_a_push_that_slides_beside_the_door_and_rises_off_it_reads_so():
    """The door moves over two plans (12 -> 8 -> 4 cm) while the grip site runs 3 cm beside its
    mid-plane, then stops while the gripper is 2 cm over its top; a plan that never moved the
    door (0.2 cm) is no push."""
    slid = [
        point(0, -0.12, (0.47, -0.30, TOP + 0.08)),
        point(16, -0.12, (0.47, -0.20, TOP - 0.02)),
        point(32, -0.08, (0.47, -0.14, TOP - 0.02)),
        point(48, -0.04, (0.47, -0.09, TOP + 0.02)),  # the door's last move ends here
        point(64, -0.04, (0.47, -0.02, TOP + 0.09)),
    ]
    untouched = [point(0, -0.12, (0.5, 0.0, 1.0)), point(16, -0.118, (0.5, 0.0, 1.0))]
    rows = push_rows([episode(4, slid), episode(5, untouched, "never_touched")], TOP)
    assert len(rows) == 1
    row = rows[0]
    assert (row["episode"], row["door_start_cm"], row["door_end_cm"]) == (4, 12.0, 4.0)
    assert row["beside_cm"] == pytest.approx(-3.0)
    assert row["over_top_cm"] == pytest.approx(2.0)


def test_the_committed_push_table_is_what_its_record_generates():
    from mtpi.analysis.report import markdown_table

    record = Path(__file__).resolve().parents[2] / "analysis" / "results" / "drawer_push_trace"
    committed = (record / "table.md").read_text().split("Per episode:\n\n", 1)[1].strip()
    assert committed == markdown_table(push_table(record)).strip()
