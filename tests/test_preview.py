"""The store preview: layout, keypoint drawing, and the CLI's exit codes."""

from __future__ import annotations

import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest

from mtpi.core import schema
from mtpi.data import preview
from mtpi.data.store import EpisodeStore, StoreError
from tests.cli import run_cli

REPO = Path(__file__).resolve().parents[1]
H, W = 48, 64
VIEWS = ("cam_left", "cam_right")


def make_episode(seed: int, T: int = 8, embodiment: str = "robot") -> schema.Episode:
    """Dark noisy images, keypoints on a fixed well-separated layout (one NaN), alternating grasp."""
    rng = np.random.default_rng(seed)
    K = len(schema.KEYPOINT_NAMES)
    base = np.array([[32, 24], [12, 30], [8, 40], [50, 30], [56, 40]], np.float32)
    arrays: dict[str, np.ndarray] = {}
    for v in VIEWS:
        kp = np.repeat(base[None], T, axis=0).copy()
        kp[:, :, 0] += np.linspace(-2, 2, T, dtype=np.float32)[:, None]
        kp[1, 4] = np.nan
        arrays[f"views/{v}/rgb"] = rng.integers(0, 40, size=(T, H, W, 3), dtype=np.uint8)
        arrays[f"views/{v}/keypoints"] = kp
        arrays[f"views/{v}/grasp"] = (np.arange(T) % 2).astype(np.uint8)
        arrays[f"views/{v}/visible"] = np.ones((T, K), np.uint8)
    attrs = schema.EpisodeAttrs(
        task="lift",
        embodiment=embodiment,
        seed=seed,
        success=True,
        length=T,
        fps=20.0,
        views=list(VIEWS),
    )
    return schema.Episode(attrs=attrs, arrays=arrays)


@pytest.fixture
def store_path(tmp_path) -> Path:
    st = EpisodeStore.create_or_open(tmp_path / "store", "lift", "robot")
    for i in range(5):
        st.write_episode(i, make_episode(i, T=6 + i))
    return tmp_path / "store"


def expected_shape(n_episodes: int, n_frames: int, n_views: int = 2) -> tuple[int, int, int]:
    s = preview.upscale_factor(H, W)
    pad = preview.PAD
    cell_w = n_views * W * s + (n_views - 1) * pad
    width = n_frames * cell_w + (n_frames - 1) * preview.FRAME_GAP + 2 * pad
    height = n_episodes * H * s + (n_episodes - 1) * pad + 2 * pad
    return height, width, 3


def test_render_shape_and_selection(store_path):
    st = EpisodeStore.open(store_path)
    img = preview.render_preview(st, episodes=3, frames=4)
    assert img.dtype == np.uint8 and img.shape == expected_shape(3, 4)
    assert preview.upscale_factor(H, W) == 6  # 48 px -> 288 px
    assert preview.upscale_factor(512, 512) == 1
    # Asking for more than there is shows what there is.
    assert preview.render_preview(st, episodes=10, frames=1).shape == expected_shape(5, 1)


def test_keypoint_pixels_have_their_colour(store_path):
    st = EpisodeStore.open(store_path)
    ep, t = 2, 0
    img = preview.render_preview(st, episodes=[ep], frames=[t])
    s = preview.upscale_factor(H, W)
    kp = st.read_episode(ep, keys=["views/*/keypoints"]).arrays
    for v, view in enumerate(VIEWS):
        x0 = preview.PAD + v * (W * s + preview.PAD)
        y0 = preview.PAD
        for i, (u, vv) in enumerate(kp[f"views/{view}/keypoints"][t]):
            x, y = preview.to_tile_coords(np.array([u, vv]), s)
            px = img[y0 + int(round(y)), x0 + int(round(x))]
            assert tuple(px) == preview.keypoint_color(i), (view, i, tuple(px))
    colours = {preview.keypoint_color(i) for i in range(5)}
    assert len(colours) == 5


def test_nan_keypoint_skipped_and_grasp_border():
    s = preview.upscale_factor(H, W)
    rgb = np.zeros((H, W, 3), np.uint8)
    kp = np.array([[32, 24], [12, 30], [np.nan, 40], [50, 30], [56, 40]], np.float32)
    tile = preview.render_tile(rgb, kp, grasp=True, label=["x"])
    assert tile.shape == (H * s, W * s, 3)
    assert tuple(tile[tile.shape[0] // 2, 0]) == preview.GRASP_COLOR
    assert tuple(tile[tile.shape[0] // 2, -1]) == preview.GRASP_COLOR
    nan_colour = preview.keypoint_color(2)
    assert not np.all(tile == np.array(nan_colour, np.uint8), axis=-1).any()
    assert tuple(preview.render_tile(rgb, kp, grasp=False)[H * s // 2, 0]) == preview.OPEN_COLOR
    # Without keypoints or grasp the image is just upscaled (nearest).
    plain = preview.render_tile(np.arange(H * W * 3, dtype=np.uint8).reshape(H, W, 3), None, None)
    np.testing.assert_array_equal(
        plain[::s, ::s], np.arange(H * W * 3, dtype=np.uint8).reshape(H, W, 3)
    )


def test_empty_store_raises(tmp_path):
    st = EpisodeStore.create_or_open(tmp_path / "empty", "lift", "robot")
    with pytest.raises(StoreError, match="has no episodes"):
        preview.render_preview(st, 2, 2)


def _run(*args: str) -> subprocess.CompletedProcess:
    return run_cli("mtpi.data.preview", *args, cwd=REPO)


def test_cli_writes_png(store_path, tmp_path):
    out = tmp_path / "sub" / "preview.png"
    res = _run(str(store_path), "--out", str(out), "--episodes", "2", "--frames", "3")
    assert res.returncode == 0, res.stderr
    img = cv2.imread(str(out), cv2.IMREAD_COLOR)
    assert img is not None and img.shape == expected_shape(2, 3)
    # The PNG is the rendered RGB image (stored as BGR by OpenCV).
    st = EpisodeStore.open(store_path)
    np.testing.assert_array_equal(img[..., ::-1], preview.render_preview(st, 2, 3))


def test_cli_missing_store(tmp_path):
    out = tmp_path / "p.png"
    res = _run(str(tmp_path / "missing"), "--out", str(out))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: no episode store at"), res.stderr
    assert not out.exists()


def test_cli_empty_store(tmp_path):
    EpisodeStore.create_or_open(tmp_path / "empty", "lift", "robot")
    res = _run(str(tmp_path / "empty"), "--out", str(tmp_path / "p.png"))
    assert res.returncode == 2 and res.stderr.startswith("error: ") and "no episodes" in res.stderr
