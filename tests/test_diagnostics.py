"""Training diagnostics: per-term gradient norms are the terms' own, the alarm fires on collapse
and inflation (once each), and the domain probe tells separable features from blind ones."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from mtpi.policies.learned import LearnedPolicy
from mtpi.training.diagnostics import FeatureAlarm, term_grad_norms
from mtpi.training.domain_probe import domain_probe, keypoint_probe


class TwoTermPolicy(nn.Module):
    """total = a * |enc(x)|^2 + b * head(enc(x)); the probe looks at ``enc`` only."""

    def __init__(self):
        super().__init__()
        torch.manual_seed(0)
        self.enc, self.head = nn.Linear(4, 3), nn.Linear(3, 1)

    def loss_terms(self, losses, progress):
        return {"diffusion": losses["diffusion"], "kl": 2.0 * losses["kl"]}

    def probe_parameters(self):
        return list(self.enc.parameters())


def test_term_gradient_norms_are_each_terms_own_gradient_on_the_probed_parameters():
    p = TwoTermPolicy()
    x = torch.randn(8, 4)
    f = p.enc(x)
    losses = {"diffusion": p.head(f).mean(), "kl": (f**2).mean()}
    got = term_grad_norms(p, losses, 0.0)
    for name, term in p.loss_terms(losses, 0.0).items():
        g = torch.autograd.grad(term, p.probe_parameters(), retain_graph=True)
        want = float(torch.cat([t.flatten() for t in g]).norm())
        assert abs(got[f"grad/{name}"] - want) < 1e-6 * max(want, 1.0)
    assert abs(got["grad/kl_over_diffusion"] - got["grad/kl"] / got["grad/diffusion"]) < 1e-9
    # the graph is kept: the training backward still works, and .grad was left untouched
    assert p.enc.weight.grad is None
    sum(p.loss_terms(losses, 0.0).values()).backward()
    assert p.enc.weight.grad is not None
    assert term_grad_norms(LearnedPolicy(), losses, 0.0) == {}  # no per-term losses: nothing


def test_feature_alarm_fires_once_on_collapse_and_on_inflation():
    alarm = FeatureAlarm(low=0.05, high=20.0, start_step=10)
    # a fresh encoder's features grow ~30x while they become informative: no alarm for that
    # (the smoke preset's steady growth from 0.0034 tripped a fixed early reference)
    growth = np.geomspace(0.0034, 0.1, 12)
    for step, std in enumerate([0.001, *growth, 0.12, 0.1, 0.09], start=10):
        alarm.check(step, {"train/feature_std": float(std)})
    assert alarm.messages == []
    alarm.check(100, {"train/feature_std": 0.0002})  # collapse: far below the running median
    alarm.check(101, {"train/feature_std": 0.0001})
    assert len(alarm.messages) == 1 and "collapsed at step 100" in alarm.messages[0]
    alarm.check(102, {"train/feature_std": 26.0})
    assert len(alarm.messages) == 2 and "inflated at step 102" in alarm.messages[1]
    again = FeatureAlarm()
    again.load_state_dict(alarm.state_dict())
    again.check(103, {"train/feature_std": 0.0001})
    assert again.messages == alarm.messages  # no repeat after a resume


class Windows:
    """The slice of ``WindowDataset`` the probe reads: images, episode of each window."""

    def __init__(self, images: np.ndarray, episodes: np.ndarray, keypoints=None):
        self.keypoints = keypoints
        self.images, self.index = images, np.c_[np.arange(len(images)), np.zeros(len(images))]
        self.index = self.index.astype(np.int64)
        self.seq_episode = episodes

    def __len__(self):
        return len(self.images)

    def __getitems__(self, idx):
        out = {"image": torch.from_numpy(self.images[idx])}
        if self.keypoints is not None:
            out["keypoints"] = torch.from_numpy(self.keypoints[idx])
        return out


class Embed(nn.Module):
    def __init__(self, blind: bool):
        super().__init__()
        self.blind, self.w = blind, nn.Parameter(torch.zeros(1))

    def embed(self, images):
        x = images.float().flatten(1)
        return x[:, 1:] if self.blind else x  # feature 0 carries the domain


def test_domain_probe_separates_domains_only_when_the_features_do():
    rng = np.random.default_rng(0)
    n = 60
    robot = rng.normal(size=(n, 6)).astype(np.float32)
    human = rng.normal(size=(n, 6)).astype(np.float32)
    robot[:, 0] += 6.0  # Bayes accuracy Phi(3) = 99.9%
    eps = np.repeat(np.arange(6), 10)
    r, h = Windows(robot, eps), Windows(human, eps)
    sep = domain_probe(Embed(blind=False), r, h, max_samples=n)
    blind = domain_probe(Embed(blind=True), r, h, max_samples=n)
    assert sep["balanced_acc"] > 0.95 and sep["folds"] == 5
    assert 0.3 < blind["balanced_acc"] < 0.7
    assert "skipped" in domain_probe(Embed(False), r, None)


def test_keypoint_probe_sees_an_embodiment_in_the_keypoint_spacing():
    """Robot keypoints 25% closer to the anchor than human ones (a smaller "hand") are told
    apart; the same spacing is not. The anchor position itself carries nothing."""
    rng = np.random.default_rng(0)
    n = 60
    eps = np.repeat(np.arange(6), 10)
    shape = np.array([[0, 0], [10, -8], [18, -14], [22, 2], [34, 4]], np.float32)

    def hands(scale):
        kp = shape[None] * scale + rng.normal(0, 1.0, (n, 5, 2)) + rng.uniform(20, 70, (n, 1, 2))
        return kp.astype(np.float32)

    images = np.zeros((n, 1), np.float32)
    human = Windows(images, eps, hands(1.0))
    small = Windows(images, eps, hands(0.75))
    same = Windows(images, eps, hands(1.0))
    policy = Embed(blind=False)
    assert keypoint_probe(policy, small, human, max_samples=n)["balanced_acc"] > 0.95
    assert 0.3 < keypoint_probe(policy, same, human, max_samples=n)["balanced_acc"] < 0.7
