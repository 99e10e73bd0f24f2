"""The keypoint-probe table (``mtpi.studies.keypoint_probe``) on its committed record."""

from __future__ import annotations

from pathlib import Path

from mtpi.core.schema import DEFAULT_HAND_SUBSET, NUM_HAND_JOINTS
from mtpi.studies.keypoint_probe import anchor_name, probe_table


def test_the_keypoint_probe_table_reads_the_anchor_of_each_job():
    """The committed probe record: the wrist and the palm anchor, each with the retargeter on
    and off; a store's hand_subset names its anchor (NUM_HAND_JOINTS: the palm point)."""
    assert anchor_name(list(DEFAULT_HAND_SUBSET)) == "wrist"
    assert anchor_name([NUM_HAND_JOINTS, 2, 4, 5, 8]) == "palm"
    repo = Path(__file__).resolve().parents[2]
    table = probe_table(repo / "analysis" / "results" / "keypoint_probe_drawer")
    assert sorted(zip(table["anchor"], table["retarget"], strict=True)) == [
        ("palm", "off"), ("palm", "on"), ("wrist", "off"), ("wrist", "on"),
    ]  # fmt: skip
    on = table[table["retarget"] == "on"].set_index("anchor")
    assert (on["retargeted_gap_px"] < on["spacing_gap_px"]).all()  # the retargeter narrows it
