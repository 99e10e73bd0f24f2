"""Training samples for action policies (Diffusion Policy, ACT): robot episodes only.

A sample is ``(episode, t)``: the images of the policy's cameras and the proprioception at the
``obs_horizon`` frames ending at t (frame 0 repeated before an episode's start, as Diffusion
Policy pads), and the actions at t .. t+H-1 (``mtpi.data.actions``; past the episode's end,
zero motion with the last gripper command, marked in ``action_pad``).

Shapes of one sample: ``images (T_obs, N, 3, S, S) uint8`` (N cameras), ``proprio (T_obs, 11)``,
``actions (H, 7)``, ``action_pad (H,) bool``, ``embodiment ()`` 0.
"""

from __future__ import annotations

import numpy as np
import torch

from mtpi.core.schema import IMAGE_VIEWS
from mtpi.data.actions import eef_delta_actions, episode_proprio
from mtpi.data.embodiment_mask import masked_frames
from mtpi.data.images import resize_frames
from mtpi.data.store import EpisodeStore
from mtpi.data.windows import EpisodeWindows

DEFAULT_CAMERAS = IMAGE_VIEWS


class ActionWindowDataset(EpisodeWindows):
    """All ``(episode, t)`` samples of some robot episodes of one store, held in memory."""

    def __init__(
        self,
        path: str | EpisodeStore,
        episodes: list[int] | None = None,
        horizon: int = 16,
        image_size: int = 128,
        cameras: tuple[str, ...] = DEFAULT_CAMERAS,
        obs_horizon: int = 2,
        mask_embodiment: bool = False,
    ):
        store, episodes = self._open(path, episodes, horizon, image_size)
        if store.embodiment != "robot":
            raise ValueError(
                f"{path} holds {store.embodiment} episodes: they have no robot actions"
            )
        self.cameras, self.obs_horizon = tuple(cameras), obs_horizon
        frames, proprio, actions, lengths = [], [], [], []
        for ep in episodes:
            views, stored = [], store.read_attrs(ep).views if mask_embodiment else ()
            for cam in self.cameras:  # a missing camera (record.camera.wrist=false): StoreError
                rgb = np.asarray(store.read_array(ep, f"views/{cam}/rgb"))
                if cam in stored:  # masked (not the wrist's view)
                    rgb = masked_frames(store, ep, cam, rgb)
                rgb = resize_frames(rgb, image_size)
                views.append(rgb.transpose(0, 3, 1, 2))  # (T, 3, S, S)
            frames.append(np.stack(views, axis=1))  # (T, N, 3, S, S)
            robot = {
                k: np.asarray(store.read_array(ep, f"robot/{k}"))
                for k in ("eef_pos", "eef_quat", "gripper_qpos", "actions")
            }
            pos, quat = robot["eef_pos"], robot["eef_quat"]
            proprio.append(episode_proprio(pos, quat, robot["gripper_qpos"]))
            actions.append(eef_delta_actions(pos, quat, robot["actions"][:, 6]))
            lengths.append(len(views[0]))
        self._index(lengths, episodes, [range(n) for n in lengths])
        s, n = image_size, len(self.cameras)
        self._frames = np.concatenate(frames) if frames else np.zeros((0, n, 3, s, s), np.uint8)
        self._proprio = np.concatenate(proprio) if proprio else np.zeros((0, 11), np.float32)
        self._actions = np.concatenate(actions) if actions else np.zeros((0, 7), np.float32)

    def __getitems__(self, indices: list[int]) -> dict[str, torch.Tensor]:
        """A whole batch at once, shapes as in the module doc + B."""
        seq, t = self._anchors(indices)
        obs = self._clipped(seq, t[:, None] - np.arange(self.obs_horizon)[::-1])
        steps = t[:, None] + np.arange(self.horizon)
        pad = steps > self.seq_len[seq, None] - 1
        act = self._actions[self._clipped(seq, steps)].copy()
        act[..., :6][pad] = 0.0  # past the end: hold still (the last grip command stays)
        return {
            "images": torch.from_numpy(self._frames[obs]),
            "proprio": torch.from_numpy(self._proprio[obs]),
            "actions": torch.from_numpy(act),
            "action_pad": torch.from_numpy(pad),
            "embodiment": torch.full((len(t),), self.embodiment_id, dtype=torch.int64),
        }

    def normaliser_data(self) -> dict[str, np.ndarray]:
        """What the policy's normalisers are fitted on: every action and proprio vector."""
        return {"actions": self._actions, "proprio": self._proprio}
