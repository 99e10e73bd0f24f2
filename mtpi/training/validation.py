"""Validation on held-out windows: track policies through their own ``predict``, action
policies through ``sample_actions``.

Metrics in pixels of the training images (``data.image_size``): mean point error over all H
steps (``track_px``) and at the last step (``final_px``) over unmasked future points, the same
errors of predicting no motion (``no_motion_px``, ``no_motion_final_px``) for reference, and
grasp accuracy (prediction thresholded at 0.5). The sample subset and the policy's sampling noise
are seeded and the global RNG is left untouched (training resumes identically).
"""

from __future__ import annotations

import numpy as np
import torch

from mtpi.policies.base import Observation


def predict_windows(policy, dataset, indices, batch_size: int = 64, seed: int = 0) -> dict:
    """A track policy's predictions on windows ``indices`` of a ``WindowDataset``, beside the
    truth: ``tracks`` (N, H, K, 2) px, ``grasp`` (N, H) probability, ``future`` (N, H, K, 2) px,
    ``future_mask`` (N, H, K), ``true_grasp`` (N, H), ``keypoints`` (N, K, 2) px now. The
    policy's sampling noise is seeded and the global RNG left untouched."""
    out = {k: [] for k in ("tracks", "grasp", "future", "future_mask", "true_grasp", "keypoints")}
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        for i in range(0, len(indices), batch_size):
            b = dataset.__getitems__(list(indices[i : i + batch_size]))
            obs = Observation(
                images=b["image"].permute(0, 2, 3, 1).numpy(),
                keypoints=b["keypoints"].numpy(),
                cameras=[],
                step=0,
            )
            pred = policy.predict(obs)
            out["tracks"].append(pred.tracks)
            out["grasp"].append(pred.grasp)
            out["future"].append(b["future"].numpy())
            out["future_mask"].append(b["future_mask"].numpy())
            out["true_grasp"].append(b["grasp"].numpy())
            out["keypoints"].append(b["keypoints"].numpy())
    return {k: np.concatenate(v) for k, v in out.items()}


def validate_tracks(
    policy, dataset, max_samples: int = 256, batch_size: int = 64, seed: int = 0
) -> dict[str, float]:
    if len(dataset) == 0:
        return {}
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(len(dataset), size=min(max_samples, len(dataset)), replace=False))
    p = predict_windows(policy, dataset, idx.tolist(), batch_size, seed)
    future, mask = p["future"], p["future_mask"]
    d = np.linalg.norm(p["tracks"] - future, axis=-1)  # (N, H, K)
    d0 = np.linalg.norm(p["keypoints"][:, None] - future, axis=-1)
    last = mask[:, -1]
    n_final = int(last.sum())
    return {
        "track_px": float(d[mask].mean()),
        "final_px": float(d[:, -1][last].mean()) if n_final else float("nan"),
        "no_motion_px": float(d0[mask].mean()),
        "no_motion_final_px": float(d0[:, -1][last].mean()) if n_final else float("nan"),
        "grasp_acc": float(((p["grasp"] > 0.5) == (p["true_grasp"] > 0.5)).mean()),
        "samples": len(idx),
    }


def validate_actions(
    policy, dataset, max_samples: int = 256, batch_size: int = 64, seed: int = 0
) -> dict[str, float]:
    """Held-out action chunks: ``action_pos_mm``, the mean distance between the predicted and
    the true end-effector path (deltas summed from the current pose) over the unpadded steps,
    beside ``no_motion_pos_mm`` (predicting no motion, i.e. the true path's own length);
    ``action_rot_deg`` / ``no_motion_rot_deg`` the same for the summed rotation deltas;
    ``grip_acc`` the gripper command's sign. Seeded; the global RNG is left untouched."""
    if len(dataset) == 0:
        return {}
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(len(dataset), size=min(max_samples, len(dataset)), replace=False))
    pos, still_pos, rot, still_rot, grip = [], [], [], [], []
    device = next(policy.parameters()).device
    with torch.random.fork_rng(devices=[]):
        gen = torch.Generator(device).manual_seed(seed)
        for i in range(0, len(idx), batch_size):
            b = dataset.__getitems__(idx[i : i + batch_size].tolist())
            pred = policy.sample_actions(b["images"].to(device), b["proprio"].to(device), gen)
            pred = pred.cpu().numpy()
            true, keep = b["actions"].numpy()[:, : pred.shape[1]], ~b["action_pad"].numpy()
            keep = keep[:, : pred.shape[1]]
            path_p, path_t = np.cumsum(pred[..., :3], 1), np.cumsum(true[..., :3], 1)
            turn_p, turn_t = np.cumsum(pred[..., 3:6], 1), np.cumsum(true[..., 3:6], 1)
            pos.append(np.linalg.norm(path_p - path_t, axis=-1)[keep])
            still_pos.append(np.linalg.norm(path_t, axis=-1)[keep])
            rot.append(np.linalg.norm(turn_p - turn_t, axis=-1)[keep])
            still_rot.append(np.linalg.norm(turn_t, axis=-1)[keep])
            grip.append(((pred[..., 6] > 0) == (true[..., 6] > 0))[keep])
    cat = np.concatenate
    return {
        "action_pos_mm": float(1e3 * cat(pos).mean()),
        "no_motion_pos_mm": float(1e3 * cat(still_pos).mean()),
        "action_rot_deg": float(np.degrees(cat(rot).mean())),
        "no_motion_rot_deg": float(np.degrees(cat(still_rot).mean())),
        "grip_acc": float(cat(grip).mean()),
        "samples": len(idx),
    }


def validation_by_embodiment(metrics: dict) -> dict[str, dict]:
    """``{"robot": {"track_px": ..., "final_px": ..., "no_motion_px": ..., "grasp_acc": ...},
    "human": ...}`` from a run's ``val/<embodiment>/<name>`` metrics (embodiments validated)."""
    out = {}
    for emb in ("robot", "human"):
        prefix = f"val/{emb}/"
        if any(k.startswith(prefix) for k in metrics):
            out[emb] = {k[len(prefix) :]: v for k, v in metrics.items() if k.startswith(prefix)}
    return out


def validation_line(metrics: dict) -> str:
    """``robot: track 1.78 px (no motion 10.60), final 1.44 px, grasp 99%; human: ...`` (for an
    action policy: end-effector path and rotation errors, gripper accuracy)."""
    parts = [f"{emb}: {_line(m)}" for emb, m in validation_by_embodiment(metrics).items()]
    return "; ".join(parts or ["none"])


def _line(m: dict) -> str:
    if "track_px" in m:
        return (
            f"track {m['track_px']:.2f} px (no motion {m['no_motion_px']:.2f}), "
            f"final {m['final_px']:.2f} px, grasp {100 * m['grasp_acc']:.0f}%"
        )
    return (
        f"end-effector path {m['action_pos_mm']:.1f} mm (no motion {m['no_motion_pos_mm']:.1f}), "
        f"rotation {m['action_rot_deg']:.1f} deg (no motion {m['no_motion_rot_deg']:.1f}), "
        f"gripper {100 * m['grip_acc']:.0f}%"
    )
