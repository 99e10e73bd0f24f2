"""Gaps in a keypoint track: frames where a keypoint is lost (the tracker dropped the hand, or it
left the picture), and filling the short ones.

A gap is a run of frames where one keypoint of one view is NaN, with a finite frame on each side
(a run at the start or the end of an episode has only one side: it is never filled). The
authors' pipeline interpolates short gaps in the hand track rather than dropping the frames;
``data.fill_gaps=N`` does the same for gaps of at most N frames (0: none, the default), linear
in time per keypoint and coordinate.
"""

from __future__ import annotations

import numpy as np

SHORT_GAP_FRAMES = 3  # what the collect summary counts as short: the tracker's drops last 1-3


def gap_lengths(lost: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``lost`` (T,) bool -> (starts, lengths, inner) of its runs of True; ``inner`` marks the
    runs with a finite frame on both sides."""
    padded = np.r_[False, lost, False].astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    starts, ends = edges[::2], edges[1::2]
    inner = (starts > 0) & (ends < len(lost))
    return starts, ends - starts, inner


def fill_short_gaps(kp: np.ndarray, max_gap: int) -> tuple[np.ndarray, np.ndarray]:
    """``kp`` (T, K, 2) pixels, NaN where lost -> (filled copy, ``filled`` (T, K) bool): every
    inner gap of at most ``max_gap`` frames linearly interpolated between its two sides."""
    out = np.array(kp, copy=True)
    filled = np.zeros(kp.shape[:2], dtype=bool)
    if max_gap < 1:
        return out, filled
    for k in range(kp.shape[1]):
        lost = ~np.isfinite(kp[:, k]).all(-1)
        for start, length, inner in zip(*gap_lengths(lost), strict=True):
            if not inner or length > max_gap:
                continue
            before, after = kp[start - 1, k], kp[start + length, k]
            a = (np.arange(1, length + 1) / (length + 1))[:, None]
            out[start : start + length, k] = (1 - a) * before + a * after
            filled[start : start + length, k] = True
    return out, filled


def gap_counts(kp: np.ndarray, short: int = SHORT_GAP_FRAMES) -> dict[str, int]:
    """Gaps of one view's track ``kp`` (T, K, 2), over its keypoints: ``short`` inner gaps of
    at most ``short`` frames (fillable), ``long`` inner gaps, ``edge`` gaps at either end."""
    counts = {"short": 0, "long": 0, "edge": 0}
    for k in range(kp.shape[1]):
        _, lengths, inner = gap_lengths(~np.isfinite(kp[:, k]).all(-1))
        counts["edge"] += int((~inner).sum())
        counts["short"] += int((inner & (lengths <= short)).sum())
        counts["long"] += int((inner & (lengths > short)).sum())
    return counts
