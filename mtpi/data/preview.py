"""Contact sheet of an episode store: frames, keypoints and grasp labels, for a person to check.

    python -m mtpi.data.preview data/lift_robot --out preview.png [--episodes 4] [--frames 6]

One row per episode (evenly spread over the store), one cell per frame (evenly spaced over the
episode), each cell the keypoint views (``attrs.views``) side by side. Keypoints: one colour per
index (anchor larger), chains anchor->a1->a2 and anchor->b1->b2; a hollow circle where
``visible`` is 0, nothing where the keypoint is NaN. Border and label colour: grasp (orange) or
open (green).
"""

from __future__ import annotations

import argparse
import colorsys
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from mtpi.core.schema import KEYPOINT_NAMES
from mtpi.data.store import EpisodeStore, StoreError

PAD = 4  # pixels between the views of one frame, between rows, and around the sheet
FRAME_GAP = 12  # pixels between frames (wider, so the views of one frame read as a group)
BACKGROUND = (32, 32, 32)
MIN_TILE_SIDE = 256  # small images are upscaled (nearest, integer factor) to at least this
BORDER = 3
SHIFT = 4  # sub-pixel bits for cv2 drawing
# RGB, by keypoint index: anchor yellow, a-chain reds, b-chain blues.
KEYPOINT_COLORS: tuple[tuple[int, int, int], ...] = (
    (255, 220, 0),
    (255, 40, 40),
    (255, 150, 200),
    (40, 110, 255),
    (120, 230, 255),
)
CHAIN_COLORS = {"a": (255, 90, 90), "b": (90, 150, 255)}
GRASP_COLOR = (255, 140, 0)
OPEN_COLOR = (40, 200, 80)
_CHAINS = (("a", ("anchor", "a1", "a2")), ("b", ("anchor", "b1", "b2")))


def upscale_factor(height: int, width: int) -> int:
    """Integer nearest-neighbour factor that brings the shorter side to ``MIN_TILE_SIDE``."""
    return max(1, math.ceil(MIN_TILE_SIDE / max(1, min(height, width))))


def keypoint_color(i: int) -> tuple[int, int, int]:
    if i < len(KEYPOINT_COLORS):
        return KEYPOINT_COLORS[i]
    r, g, b = colorsys.hsv_to_rgb((i * 0.618034) % 1.0, 0.8, 1.0)
    return int(r * 255), int(g * 255), int(b * 255)


def to_tile_coords(uv: np.ndarray, scale: int) -> np.ndarray:
    """Image (u, v) pixels (integer = pixel centre) -> coordinates in the upscaled tile."""
    return (np.asarray(uv, dtype=np.float64) + 0.5) * scale - 0.5


def _fixed(pt: np.ndarray) -> tuple[int, int]:
    return int(round(pt[0] * (1 << SHIFT))), int(round(pt[1] * (1 << SHIFT)))


def _spread(n_available: int, n_wanted: int) -> list[int]:
    """Up to ``n_wanted`` distinct positions evenly spread over ``range(n_available)``."""
    if n_available <= 0 or n_wanted <= 0:
        return []
    if n_wanted == 1:
        return [0]
    return sorted({int(round(x)) for x in np.linspace(0, n_available - 1, n_wanted)})


def draw_keypoints(
    img: np.ndarray,
    keypoints: np.ndarray,
    scale: int,
    visible: np.ndarray | None = None,
    names: Sequence[str] = KEYPOINT_NAMES,
) -> None:
    """Draw (K, 2) image-pixel keypoints onto the upscaled RGB ``img`` in place."""
    pts = to_tile_coords(keypoints, scale)
    limit = 4 * max(img.shape[:2])
    ok = np.all(np.isfinite(pts), axis=1) & np.all(np.abs(pts) < limit, axis=1)
    radius = max(3.0, 1.5 * scale)
    line_w = max(1, round(scale / 2))
    index = {n: i for i, n in enumerate(names)}
    for chain, chain_names in _CHAINS:
        ids = [index.get(n) for n in chain_names]
        for i, j in zip(ids[:-1], ids[1:], strict=True):
            if i is None or j is None or i >= len(pts) or j >= len(pts) or not (ok[i] and ok[j]):
                continue
            cv2.line(
                img,
                _fixed(pts[i]),
                _fixed(pts[j]),
                CHAIN_COLORS[chain],
                line_w,
                cv2.LINE_AA,
                SHIFT,
            )
    anchor = index.get("anchor", 0)
    for i in range(len(pts)):
        if not ok[i]:
            continue
        r = radius * (1.6 if i == anchor else 1.0)
        centre = _fixed(pts[i])
        shown = visible is None or bool(visible[i])
        cv2.circle(
            img, centre, int(round((r + 1.5) * (1 << SHIFT))), (0, 0, 0), -1, cv2.LINE_AA, SHIFT
        )
        cv2.circle(
            img,
            centre,
            int(round(r * (1 << SHIFT))),
            keypoint_color(i),
            -1 if shown else max(1, line_w),
            cv2.LINE_AA,
            SHIFT,
        )


def draw_tracks(img: np.ndarray, tracks: np.ndarray, scale: int) -> None:
    """Draw (H, K, 2) image-pixel motion tracks (one polyline per keypoint) onto ``img`` in place."""
    pts = to_tile_coords(np.asarray(tracks, dtype=np.float64), scale)
    limit = 4 * max(img.shape[:2])
    for k in range(pts.shape[1]):
        line = pts[:, k]
        line = line[np.all(np.isfinite(line), axis=1) & np.all(np.abs(line) < limit, axis=1)]
        if len(line) < 2:
            continue
        poly = np.round(line * (1 << SHIFT)).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(img, [poly], False, keypoint_color(k), max(1, scale // 2), cv2.LINE_AA, SHIFT)


def _label(img: np.ndarray, lines: Sequence[tuple[str, tuple[int, int, int]]]) -> None:
    font, scale, thick = cv2.FONT_HERSHEY_SIMPLEX, max(0.35, img.shape[1] / 700), 1
    y = BORDER + 2
    for text, color in lines:
        (w, h), base = cv2.getTextSize(text, font, scale, thick)
        cv2.rectangle(img, (BORDER, y), (BORDER + w + 4, y + h + base + 2), (0, 0, 0), -1)
        cv2.putText(img, text, (BORDER + 2, y + h + 1), font, scale, color, thick, cv2.LINE_AA)
        y += h + base + 3


def _hstack(images: Sequence[np.ndarray], pad: int) -> np.ndarray:
    h = max(im.shape[0] for im in images)
    w = sum(im.shape[1] for im in images) + pad * (len(images) - 1)
    out = np.empty((h, w, 3), np.uint8)
    out[:] = BACKGROUND
    x = 0
    for im in images:
        out[: im.shape[0], x : x + im.shape[1]] = im
        x += im.shape[1] + pad
    return out


def _vstack(images: Sequence[np.ndarray], pad: int) -> np.ndarray:
    return np.ascontiguousarray(
        _hstack([im.transpose(1, 0, 2) for im in images], pad).transpose(1, 0, 2)
    )


def render_tile(
    rgb: np.ndarray,
    keypoints: np.ndarray | None,
    grasp: bool | None,
    label: Sequence[str] = (),
    visible: np.ndarray | None = None,
    names: Sequence[str] = KEYPOINT_NAMES,
) -> np.ndarray:
    """One view of one frame: upscaled image, keypoints, grasp border and a small label."""
    scale = upscale_factor(*rgb.shape[:2])
    img = np.ascontiguousarray(np.repeat(np.repeat(rgb, scale, axis=0), scale, axis=1))
    if keypoints is not None:
        draw_keypoints(img, keypoints, scale, visible, names)
    lines = [(text, (255, 255, 255)) for text in label]
    if grasp is not None:
        color = GRASP_COLOR if grasp else OPEN_COLOR
        h, w = img.shape[:2]
        cv2.rectangle(img, (0, 0), (w - 1, h - 1), color, BORDER)
        lines.append(("grasp" if grasp else "open", color))
    _label(img, lines)
    return img


def render_preview(
    store: EpisodeStore, episodes: int | Sequence[int] = 4, frames: int | Sequence[int] = 6
) -> np.ndarray:
    """The contact sheet as an RGB uint8 image.

    ``episodes``: how many (evenly spread over the store) or which indices; ``frames``: how many
    per episode (evenly spaced) or which frame numbers.
    """
    available = store.episode_indices()
    if not available:
        raise StoreError(f"store {store.path} has no episodes yet (collect some first)")
    if isinstance(episodes, int | np.integer):
        chosen = [available[i] for i in _spread(len(available), int(episodes))]
    else:
        chosen = [int(e) for e in episodes]
    if not chosen:
        raise StoreError("nothing to preview (ask for at least one episode)")

    rows = []
    for ep in chosen:
        attrs = store.read_attrs(ep)
        views = list(attrs.views) or sorted(
            k.split("/")[1]
            for k in store.array_keys(ep)
            if k.startswith("views/") and k.endswith("/rgb")
        )
        if not views:
            raise StoreError(f"episode {ep} in {store.path} has no views to show")
        keys = set(store.array_keys(ep))
        data = {}
        for view in views:
            get = {}
            for leaf in ("keypoints", "grasp", "visible"):
                key = f"views/{view}/{leaf}"
                get[leaf] = store.read_array(ep, key)[...] if key in keys else None
            data[view] = (store.read_array(ep, f"views/{view}/rgb"), get)
        if isinstance(frames, int | np.integer):
            ts = _spread(attrs.length, int(frames))
        else:
            ts = [int(t) for t in frames if 0 <= int(t) < attrs.length]
        if not ts:
            raise StoreError(f"no frames to show for episode {ep} (length {attrs.length})")
        cells = []
        for t in ts:
            tiles = []
            for v, view in enumerate(views):
                rgb_arr, get = data[view]
                label = [f"ep {ep} t={t} {attrs.embodiment}" if v == 0 else "", view]
                tiles.append(
                    render_tile(
                        rgb_arr[t],
                        None if get["keypoints"] is None else get["keypoints"][t],
                        None if get["grasp"] is None else bool(get["grasp"][t]),
                        [s for s in label if s],
                        None if get["visible"] is None else get["visible"][t],
                        attrs.keypoint_names,
                    )
                )
            cells.append(_hstack(tiles, PAD))
        rows.append(_hstack(cells, FRAME_GAP))
    sheet = _vstack(rows, PAD)
    out = np.empty((sheet.shape[0] + 2 * PAD, sheet.shape[1] + 2 * PAD, 3), np.uint8)
    out[:] = BACKGROUND
    out[PAD:-PAD, PAD:-PAD] = sheet
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mtpi.data.preview", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("path", help="episode store directory")
    parser.add_argument("--out", default="preview.png", help="PNG to write (default preview.png)")
    parser.add_argument("--episodes", type=int, default=4, help="episodes to show (evenly spread)")
    parser.add_argument("--frames", type=int, default=6, help="frames per episode (evenly spaced)")
    args = parser.parse_args(argv)
    if args.episodes < 1 or args.frames < 1:
        parser.error("--episodes and --frames must be at least 1")
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        parser.error(f"--out must be a .png file, got {out}")
    try:
        store = EpisodeStore.open(args.path)
        image = render_preview(store, args.episodes, args.frames)
        out.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(out), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
            raise StoreError(f"could not write {out} (check the directory and permissions)")
    except StoreError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: cannot write {out}: {e.strerror or e}", file=sys.stderr)
        return 2
    print(f"wrote {out} ({image.shape[1]}x{image.shape[0]}, {len(store)} episodes in store)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
