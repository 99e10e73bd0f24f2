"""Alignment losses: KL is 0 for identical feature sets, the reversal flips gradients, the DANN
schedule really moves."""

import torch

from mtpi.models.alignment import DomainAdversarial, KLAlignment, dann_lambda, grad_reverse


def test_kl_zero_for_identical_sets_and_positive_otherwise():
    torch.manual_seed(0)
    f = torch.randn(16, 8)
    is_human = torch.tensor([True] * 8 + [False] * 8)
    same = torch.cat([f[:8], f[:8]])
    kl = KLAlignment()
    assert abs(float(kl(same, is_human))) < 1e-6
    assert float(kl(f, is_human)) > 0
    shifted = torch.cat([f[:8] + 3.0, f[:8]])
    assert float(kl(shifted, is_human)) > 1.0
    assert float(kl(f, torch.zeros(16, dtype=torch.bool))) == 0.0  # one domain only


def test_gradient_reversal_flips_the_sign():
    x = torch.randn(5, 3, requires_grad=True)
    (x * 2).sum().backward()
    plain = x.grad.clone()
    x.grad = None
    (grad_reverse(x, 0.5) * 2).sum().backward()
    torch.testing.assert_close(x.grad, -0.5 * plain)
    assert torch.equal(grad_reverse(x, 0.5), x)


def test_dann_schedule_moves_and_da_gradient_opposes_the_classifier():
    assert dann_lambda(0.0) == 0.0 and dann_lambda(0.01) > 0.04 and abs(dann_lambda(1.0) - 1) < 1e-4
    assert all(dann_lambda(a) < dann_lambda(b) for a, b in ((0.0, 0.1), (0.1, 0.5), (0.5, 0.9)))
    torch.manual_seed(0)
    da = DomainAdversarial(4, hidden=8)
    feats = torch.randn(8, 4, requires_grad=True)
    is_human = torch.tensor([True, False] * 4)
    da(feats, is_human, progress=0.02).backward()
    assert da.last_lambda > 0 and feats.grad.abs().sum() > 0
    # the features' gradient is the classifier's gradient times -lambda
    g_rev = feats.grad.clone()
    feats.grad = None
    logits = da.classifier(feats).squeeze(-1)
    torch.nn.functional.binary_cross_entropy_with_logits(logits, is_human.float()).backward()
    torch.testing.assert_close(g_rev, -da.last_lambda * feats.grad)
