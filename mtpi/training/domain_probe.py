"""The domain-gap figure: how well a fresh linear probe tells human from robot image features.

On held-out windows of both embodiments, the policy's image features f (``policy.embed``) are
standardised and a logistic regression is cross-validated with episodes as groups (no episode
is in both the probe's train and test folds). The figure is the balanced accuracy (chance 0.5):
near 1 means the features separate the embodiments, near 0.5 that they do not. Measured before
training (the initialised policy) and at the end, so a run shows what its alignment loss did.
``keypoint_probe`` asks the same of the other input, the anchor-relative keypoints the policy is
conditioned on (after the retargeter): if they give the embodiment away, the policy can tell
robot from human whatever the image features do.
"""

from __future__ import annotations

import numpy as np
import torch
from sklearn.linear_model import LogisticRegression
from sklearn.model_selection import StratifiedGroupKFold, cross_val_predict
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler


def image_features(policy, batch: dict) -> torch.Tensor:
    """(B, F) image features f of a window batch."""
    return policy.embed(batch["image"].to(next(policy.parameters()).device))


def keypoint_features(policy, batch: dict) -> torch.Tensor:
    """(B, 2(K-1)) conditioning keypoints relative to the anchor, after the retargeter."""
    kp = batch["keypoints"].float()
    if getattr(policy, "retargeter", None) is not None:
        kp = policy.retargeter(kp.to(next(policy.parameters()).device))
    return (kp[:, 1:] - kp[:, :1]).flatten(1)


@torch.no_grad()
def window_features(
    policy, dataset, max_samples: int, seed: int, features=image_features
) -> tuple[np.ndarray, np.ndarray]:
    """(N, D) ``features`` of a seeded subset of the dataset's windows, and their episodes."""
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(len(dataset), size=min(max_samples, len(dataset)), replace=False))
    feats = []
    for i in range(0, len(idx), 128):
        b = dataset.__getitems__(idx[i : i + 128].tolist())
        feats.append(features(policy, b).cpu().numpy())
    episodes = dataset.seq_episode[dataset.index[idx, 0]]
    return np.concatenate(feats), episodes


def keypoint_probe(policy, robot, human, max_samples: int = 256, seed: int = 0) -> dict:
    """``domain_probe`` on the conditioning keypoints instead of the image features."""
    return domain_probe(policy, robot, human, max_samples, seed, features=keypoint_features)


def domain_probe(
    policy, robot, human, max_samples: int = 256, seed: int = 0, features=image_features
) -> dict:
    """{``balanced_acc``, ``folds``, ``robot_windows``, ``human_windows``} or {``skipped``: why}."""
    if robot is None or human is None or not len(robot) or not len(human):
        return {"skipped": "needs held-out windows of both embodiments"}
    was_training = policy.training
    policy.eval()
    fr, er = window_features(policy, robot, max_samples, seed, features)
    fh, eh = window_features(policy, human, max_samples, seed, features)
    policy.train(was_training)
    folds = min(5, len(np.unique(er)), len(np.unique(eh)))
    if folds < 2:
        return {"skipped": "needs >= 2 held-out episodes of each embodiment"}
    x = np.concatenate([fr, fh]).astype(np.float64)
    y = np.r_[np.zeros(len(fr)), np.ones(len(fh))]
    groups = np.r_[er, eh + 1 + er.max()]  # episode ids, disjoint across embodiments
    probe = make_pipeline(StandardScaler(), LogisticRegression(C=1.0, max_iter=2000))
    cv = StratifiedGroupKFold(n_splits=folds, shuffle=True, random_state=seed)
    pred = cross_val_predict(probe, x, y, groups=groups, cv=cv)
    recall = [float((pred[y == c] == c).mean()) for c in (0, 1)]
    return {
        "balanced_acc": float(np.mean(recall)),
        "folds": folds,
        "robot_windows": len(fr),
        "human_windows": len(fh),
    }
