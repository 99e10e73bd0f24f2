"""Pictures of what a policy planned: both views with the current keypoints and the predicted
tracks drawn, as a video per episode or as one picture of successive plans."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def tracks_frame(images: np.ndarray, keypoints: np.ndarray, tracks: np.ndarray) -> np.ndarray:
    """Views side by side (upscaled RGB) with current keypoints and predicted tracks drawn.

    images (V, H, W, 3) uint8, keypoints (V, K, 2) px, tracks (V, H, K, 2) px or None."""
    from mtpi.data.preview import draw_keypoints, draw_tracks, upscale_factor

    scale = upscale_factor(*images.shape[1:3])
    tiles = []
    for v, (img, kp) in enumerate(zip(images, keypoints, strict=True)):
        tile = np.ascontiguousarray(np.repeat(np.repeat(img, scale, 0), scale, 1))
        if tracks is not None:  # an action policy predicts none
            draw_tracks(tile, tracks[v], scale)
        draw_keypoints(tile, kp, scale)
        tiles.append(tile)
    return np.concatenate(tiles, axis=1)


class VideoWriter:
    """An mp4 of both views side by side, a frame per track step (10 fps), with the current
    keypoints and the tracks of the plan being executed (rendering it is not in the timings)."""

    def __init__(self, directory: str, index: int, fps: float = 10.0):
        self.path = Path(directory) / f"episode_{index:03d}.mp4"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fps, self._w = fps, None

    def add(self, images, keypoints, tracks) -> None:
        import cv2

        frame = cv2.cvtColor(tracks_frame(images, keypoints, tracks), cv2.COLOR_RGB2BGR)
        if self._w is None:
            h, w = frame.shape[:2]
            self._w = cv2.VideoWriter(
                str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), self.fps, (w, h)
            )
        self._w.write(frame)

    def close(self) -> None:
        if self._w is not None:
            self._w.release()


def plans_picture(frames: list[np.ndarray], path: str, cycles: int = 4) -> None:
    """Write ``cycles`` of the ``tracks_frame`` pictures (evenly spaced over the episode) one
    above the other as a PNG."""
    import cv2

    picked = [
        frames[i] for i in np.linspace(0, len(frames) - 1, min(cycles, len(frames))).astype(int)
    ]
    cv2.imwrite(str(path), cv2.cvtColor(np.concatenate(picked, axis=0), cv2.COLOR_RGB2BGR))
