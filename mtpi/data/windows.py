"""Training samples for motion-track policies: one view, one anchor frame, the next H frames.

A sample is ``(episode, view, t)``: the image at t, the keypoints at t and the keypoints and
grasps at t+1..t+H (the last frame repeated past the end of the episode, as Diffusion Policy
pads). Each view is its own sample (the model is viewpoint-agnostic). Short gaps in a track are
filled first when ``fill_gaps`` > 0 (``data/gaps.py``); then frames whose current keypoints
contain NaN are never anchors and NaN future points are masked out of the loss. Only
``views/*/{rgb,keypoints,grasp}`` are read (images resized by ``data/images.py``, the resize
``predict`` uses too): camera calibration is never used (human video has none).

Shapes of one sample: ``image (3, S, S) uint8``, ``keypoints (K, 2)`` px, ``future (H, K, 2)`` px
(NaN replaced by 0), ``future_mask (H, K) bool``, ``grasp (H,) float``, ``embodiment ()`` 0 robot /
1 human.
"""

from __future__ import annotations

import numpy as np
import torch
from torch.utils.data import Dataset, Sampler

from mtpi.core import schema
from mtpi.data.config import episodes_needed
from mtpi.data.embodiment_mask import masked_frames
from mtpi.data.gaps import fill_short_gaps
from mtpi.data.images import keypoint_scale, resize_frames
from mtpi.data.store import EpisodeStore


def split_demos(
    indices: list[int], n: int | None, val_demos: int, seed: int
) -> tuple[list[int], list[int]]:
    """(train, val) episodes of a store: the validation pool is the store's first ``val_demos``
    episodes (the same for every seed and demo count, so validation figures compare across a
    sweep, and unchanged when the store grows); the ``n`` counted demos (all the rest when None)
    are the first ``n`` of a ``seed`` permutation of the rest, so the subsets are nested: for
    every seed the 5 demos are among the 10. Both sorted. Raises ValueError when the store is too
    small."""
    indices = sorted(indices)
    if val_demos < 0 or (n is not None and n < 0):
        raise ValueError(f"cannot keep {n} demos and {val_demos} validation episodes")
    need = episodes_needed(n, val_demos)
    if len(indices) < need:
        raise ValueError(f"{need} episodes needed ({n} demos + {val_demos} for validation)")
    val, rest = indices[:val_demos], indices[val_demos:]
    order = np.random.default_rng(seed).permutation(len(rest))
    train = [rest[i] for i in order[: len(rest) if n is None else n]]
    return sorted(train), val


class BatchedDataset(Dataset):
    """A dataset whose natural access is a whole batch (``__getitems__``); one sample is a
    batch of one."""

    def __getitems__(self, indices: list[int]) -> dict[str, torch.Tensor]:
        raise NotImplementedError

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        return {k: v[0] for k, v in self.__getitems__([i]).items()}


class EpisodeWindows(BatchedDataset):
    """Samples of some episodes of one store, held in memory (``WindowDataset``,
    ``action_windows.ActionWindowDataset``): the frames of all sequences (an episode, or one view
    of it) back to back, ``seq_start`` / ``seq_len`` (n_seq,) where each lies, ``seq_episode``
    (n_seq,) its store episode, ``index`` (n, 2) the ``(sequence, t)`` anchors."""

    def _open(
        self, path: str | EpisodeStore, episodes: list[int] | None, horizon: int, image_size: int
    ) -> tuple[EpisodeStore, list[int]]:
        """The store (opened unless given) and the episodes to read (None: all of them)."""
        store = path if isinstance(path, EpisodeStore) else EpisodeStore.open(path)
        self.embodiment = store.embodiment
        self.embodiment_id = schema.EMBODIMENT_ID[self.embodiment]
        self.horizon, self.image_size = horizon, image_size
        return store, store.episode_indices() if episodes is None else episodes

    def _index(self, lengths: list[int], seq_episode: list[int], anchors: list) -> None:
        """The sequences in the order read: their lengths (frames), store episodes and anchor
        frames t."""
        self.seq_len = np.asarray(lengths, dtype=np.int64)
        self.seq_start = np.concatenate([[0], np.cumsum(self.seq_len)[:-1]]).astype(np.int64)
        self.seq_episode = np.asarray(seq_episode, dtype=np.int64)
        pairs = [(i, int(t)) for i, ts in enumerate(anchors) for t in ts]
        self.index = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)

    def __len__(self) -> int:
        return len(self.index)

    def _anchors(self, indices) -> tuple[np.ndarray, np.ndarray]:
        """The sequences (B,) and anchor frames t (B,) of samples ``indices``."""
        return self.index[np.asarray(indices, dtype=np.int64)].T

    def _clipped(self, seq: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """Frames ``steps`` (B, n) of sequences ``seq`` (B,) as (B, n) rows of the back-to-back
        arrays, clipped into each sequence (its first or last frame repeated)."""
        return self.seq_start[seq, None] + np.clip(steps, 0, self.seq_len[seq, None] - 1)


class WindowDataset(EpisodeWindows):
    """All ``(episode, view, t)`` windows of some episodes of one store, held in memory.

    A sequence per episode and view, so a batch is gathered with a few fancy-indexing
    operations; ``keypoints`` / ``grasp`` are per-sequence views into the back-to-back arrays.
    """

    def __init__(
        self,
        path: str | EpisodeStore,
        episodes: list[int] | None = None,
        horizon: int = 16,
        image_size: int = 128,
        mask_embodiment: bool = False,
        fill_gaps: int = 0,
    ):
        store, episodes = self._open(path, episodes, horizon, image_size)
        rgbs, kps, grasps, anchors, seq_episode = [], [], [], [], []
        self.filled_keypoints = 0  # keypoint-frames filled in by fill_short_gaps
        for ep in episodes:
            for v in store.read_attrs(ep).views:
                rgb = np.asarray(store.read_array(ep, f"views/{v}/rgb"))
                if mask_embodiment:  # the arm / hand painted over (data/embodiment_mask.py)
                    rgb = masked_frames(store, ep, v, rgb)
                kp = np.asarray(store.read_array(ep, f"views/{v}/keypoints"), dtype=np.float32)
                kp, filled = fill_short_gaps(kp, fill_gaps)  # data.fill_gaps (data/gaps.py)
                self.filled_keypoints += int(filled.sum())
                kp = kp * keypoint_scale(*rgb.shape[1:3], image_size)
                rgb = resize_frames(rgb, image_size)
                anchors.append(np.flatnonzero(np.isfinite(kp).all(axis=(1, 2))))
                seq_episode.append(ep)
                rgbs.append(rgb.transpose(0, 3, 1, 2))  # channels first, as the models take it
                kps.append(kp)
                grasps.append(np.asarray(store.read_array(ep, f"views/{v}/grasp"), np.float32))
        self._index([len(k) for k in kps], seq_episode, anchors)
        s = image_size
        self._rgb = np.concatenate(rgbs) if rgbs else np.zeros((0, 3, s, s), np.uint8)
        self._kp = np.concatenate(kps) if kps else np.zeros((0, 5, 2), np.float32)
        self._grasp = np.concatenate(grasps) if grasps else np.zeros(0, np.float32)
        cuts = self.seq_start[1:]
        self.keypoints = np.split(self._kp, cuts) if kps else []
        self.grasp = np.split(self._grasp, cuts) if kps else []

    def _frames(self, indices) -> tuple[np.ndarray, np.ndarray]:
        """Global frame numbers of the anchors (B,) and of their futures (B, H), end-padded."""
        seq, t = self._anchors(indices)
        future = self._clipped(seq, t[:, None] + np.arange(1, self.horizon + 1))
        return self.seq_start[seq] + t, future

    def __getitems__(self, indices: list[int]) -> dict[str, torch.Tensor]:
        """A whole batch at once (``DataLoader`` calls this), shapes as in the module doc + B."""
        now, fut = self._frames(indices)
        future = self._kp[fut]
        return {
            "image": torch.from_numpy(self._rgb[now]),
            "keypoints": torch.from_numpy(self._kp[now]),
            "future": torch.from_numpy(np.nan_to_num(future, nan=0.0)),
            "future_mask": torch.from_numpy(np.isfinite(future).all(-1)),
            "grasp": torch.from_numpy(self._grasp[fut]),
            "embodiment": torch.full((len(now),), self.embodiment_id, dtype=torch.int64),
        }

    def normaliser_data(self) -> dict[str, np.ndarray]:
        """What the policy's normaliser is fitted on: the offsets of every window."""
        return {"offsets": self.offsets()}

    def offsets(self) -> np.ndarray:
        """(N, H, K, 2) pixels: future minus current keypoints of every window (NaN where masked)."""
        now, fut = self._frames(np.arange(len(self)))
        return self._kp[fut] - self._kp[now][:, None]


def keep_batch(batch):
    """``collate_fn`` for datasets whose ``__getitems__`` already returns a stacked batch."""
    return batch


class MixedWindows(BatchedDataset):
    """Robot windows then human windows under one index, as ``MixedBatchSampler`` expects."""

    def __init__(self, robot: WindowDataset | None, human: WindowDataset | None):
        self.parts = [p for p in (robot, human) if p is not None and len(p)]
        self.n_robot = len(robot) if robot is not None else 0
        self.n_human = len(human) if human is not None else 0

    def __len__(self) -> int:
        return self.n_robot + self.n_human

    def __getitems__(self, indices: list[int]) -> dict[str, torch.Tensor]:
        """Robot part then human part of the batch, each gathered at once."""
        idx = np.asarray(indices, dtype=np.int64)
        first = self.parts[0]
        split = [(first, idx[idx < len(first)])]
        if len(self.parts) > 1:
            split.append((self.parts[1], idx[idx >= len(first)] - len(first)))
        got = [part.__getitems__(i) for part, i in split if len(i)]
        return {k: torch.cat([g[k] for g in got]) for k in got[0]}


class MixedBatchSampler(Sampler[list[int]]):
    """Batches of a ``ConcatDataset([robot, human])`` with a fixed human fraction.

    Each batch holds ``round(human_fraction * batch_size)`` human samples and the rest robot
    samples; each side is reshuffled whenever it is used up (so the smaller set is cycled).
    ``len`` is the number of batches that covers the larger side once. Seeded per epoch.
    """

    def __init__(
        self, n_robot: int, n_human: int, batch_size: int, human_fraction: float, seed: int = 0
    ):
        if not 0.0 <= human_fraction <= 1.0:
            raise ValueError(f"human_fraction must be in [0, 1], got {human_fraction}")
        self.n_robot, self.n_human, self.batch_size = n_robot, n_human, batch_size
        self.n_h = round(human_fraction * batch_size) if n_human else 0
        self.n_r = batch_size - self.n_h if n_robot else 0
        if self.n_r == 0 and self.n_h == 0:
            raise ValueError(
                "no samples to draw: both datasets are empty or the fraction excludes them"
            )
        self.seed, self.epoch = seed, 0

    def __len__(self) -> int:
        per = [n / k for n, k in ((self.n_robot, self.n_r), (self.n_human, self.n_h)) if k]
        return max(1, int(np.ceil(max(per))))

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __iter__(self):
        rng = np.random.default_rng([self.seed, self.epoch])
        streams = [_Cycle(self.n_robot, 0, rng), _Cycle(self.n_human, self.n_robot, rng)]
        for _ in range(len(self)):
            yield streams[0].take(self.n_r) + streams[1].take(self.n_h)


class _Cycle:
    def __init__(self, n: int, offset: int, rng: np.random.Generator):
        self.n, self.offset, self.rng, self.order = n, offset, rng, np.zeros(0, dtype=np.int64)

    def take(self, k: int) -> list[int]:
        out = []
        while len(out) < k:
            if not len(self.order):
                self.order = self.rng.permutation(self.n)
            m = min(k - len(out), len(self.order))
            out += (self.order[:m] + self.offset).tolist()
            self.order = self.order[m:]
        return out
