"""Alignment losses: the KL is scale-free and has no collapsed optimum, the domain classifier sees
bounded features, the reversal flips gradients, the DANN schedule really moves."""

import torch

from mtpi.models.alignment import (
    DomainAdversarial,
    KLAlignment,
    dann_lambda,
    grad_reverse,
    standardise,
)

IS_HUMAN = torch.tensor([True] * 32 + [False] * 32)


def separated(seed: int = 0, shift: float = 1.5) -> torch.Tensor:
    """(64, 16) features whose first 32 rows (human) are shifted and squeezed vs the robot rows."""
    g = torch.Generator().manual_seed(seed)
    f = torch.randn(64, 16, generator=g)
    f[:32] = f[:32] * 0.5 + shift
    return f


def test_kl_zero_for_identical_sets_and_large_for_separated_ones():
    f = separated()
    same = torch.cat([f[32:], f[32:]])
    kl = KLAlignment()
    assert abs(float(kl(same, IS_HUMAN))) < 1e-6
    assert float(kl(f, IS_HUMAN)) > 0.5
    assert float(kl(f, torch.zeros(64, dtype=torch.bool))) == 0.0  # one domain only


def test_kl_is_invariant_to_a_common_scaling_and_shift_of_the_features():
    f, kl = separated(), KLAlignment()
    ref = float(kl(f, IS_HUMAN))
    for scale, shift in ((1e-3, 0.0), (1e3, 0.0), (1e-6, 1e-6), (7.0, -3.0)):
        torch.testing.assert_close(float(kl(f * scale + shift, IS_HUMAN)), ref, rtol=1e-4, atol=0)


def test_shrinking_features_towards_a_constant_is_not_a_way_down():
    """The old KL (absolute eps on raw features) went from 0.91 to 0.0002 when the features were
    scaled by 1e-3: collapse was its easiest minimum. Now nearly constant features that keep their
    domain structure score as the original ones, well above domain-matched informative features,
    and the gradient has no component along the collapse direction."""
    kl = KLAlignment()
    f = separated()
    mu = f.mean(0)
    collapsed = mu + 1e-4 * (f - mu)
    g = torch.Generator().manual_seed(3)
    matched = torch.randn(64, 16, generator=g)  # both domains drawn from one distribution
    assert float(kl(collapsed, IS_HUMAN)) > 10 * float(kl(matched, IS_HUMAN))
    x = f.clone().requires_grad_(True)
    kl(x, IS_HUMAN).backward()
    along = float((x.grad * (f - mu)).sum()) / float(x.grad.norm() * (f - mu).norm())
    assert abs(along) < 1e-4


def test_kl_and_its_gradient_stay_bounded_when_one_domain_is_constant():
    f = separated()
    f[:32, :8] = 0.25  # the human features of half the dimensions carry nothing
    x = f.clone().requires_grad_(True)
    loss = KLAlignment()(x, IS_HUMAN)
    loss.backward()
    assert torch.isfinite(loss) and loss.item() < 5.0
    assert float(x.grad.abs().max()) < 1.0


def test_per_sample_statistic_is_zero_for_paired_identical_samples():
    f = separated()
    kl = KLAlignment("per_sample")
    same = torch.cat([f[32:], f[32:]])
    assert abs(float(kl(same, IS_HUMAN))) < 1e-6
    assert float(kl(f, IS_HUMAN)) > 0.1
    torch.testing.assert_close(
        float(kl(f * 1e-3, IS_HUMAN)), float(kl(f, IS_HUMAN)), rtol=1e-4, atol=0
    )


def test_standardise_gives_unit_variance_and_spares_quiet_dimensions():
    f = separated()
    f[:, 0] = 3.0  # a constant dimension stays 0, not noise blown up to unit variance
    z = standardise(f)
    torch.testing.assert_close(z[:, 1:].var(0, unbiased=False), torch.ones(15), rtol=3e-3, atol=0)
    assert float(z[:, 0].abs().max()) == 0.0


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
    # the features' gradient is the classifier's gradient times -lambda (and each sample's
    # scale, which the LayerNorm divided out)
    g_rev = feats.grad.clone()
    feats.grad = None
    logits = da.classifier(feats).squeeze(-1)
    torch.nn.functional.binary_cross_entropy_with_logits(logits, is_human.float()).backward()
    scale = feats.detach().std(1, keepdim=True)
    torch.testing.assert_close(g_rev, -da.last_lambda * scale * feats.grad)


def test_da_cannot_be_played_by_inflating_the_features():
    """The old classifier saw raw features: the encoder maximised its cross-entropy by blowing
    them up (std 0.12 -> 26). On LayerNorm'ed features the loss ignores each sample's scale and
    the encoder's gradient has no component that grows (or shrinks) it."""
    torch.manual_seed(0)
    da = DomainAdversarial(16, hidden=32)
    f = separated()
    torch.testing.assert_close(float(da(f * 100.0, IS_HUMAN, 1.0)), float(da(f, IS_HUMAN, 1.0)))
    x = f.clone().requires_grad_(True)
    da(x, IS_HUMAN, progress=1.0).backward()
    centred = f - f.mean(1, keepdim=True)
    radial = (x.grad * centred).sum(1) / (x.grad.norm(dim=1) * centred.norm(dim=1))
    assert float(radial.abs().max()) < 1e-4


def test_da_accuracy_is_chance_on_domain_blind_features_and_high_on_separable_ones():
    torch.manual_seed(0)
    da = DomainAdversarial(16, hidden=32)
    f = separated(shift=3.0)
    opt = torch.optim.Adam(da.classifier.parameters(), lr=1e-2)
    for _ in range(100):  # the classifier alone (lambda 0: no gradient reaches the features)
        opt.zero_grad()
        da(f, IS_HUMAN, progress=0.0).backward()
        opt.step()
    da(f, IS_HUMAN, progress=0.0)
    assert da.last_accuracy == 1.0
    blind = torch.cat([f[32:], f[32:]])  # every human sample equals a robot sample
    da(blind, IS_HUMAN, progress=0.0)
    assert da.last_accuracy == 0.5


def test_noise_floor_leaves_domain_matched_batches_alone():
    """Two domains drawn from one distribution: the plain sample KL is positive and pushes the
    features (the push that blinded them at weight 1), the floored KL is 0 with no gradient on
    most batches, and it still sees a real domain gap."""
    plain, floored = KLAlignment(noise_floor=False), KLAlignment()
    zero = 0
    for seed in range(20):
        g = torch.Generator().manual_seed(seed)
        x = torch.randn(32, 16, generator=g).requires_grad_(True)
        is_human = torch.tensor([True, False] * 16)
        assert float(plain(x, is_human)) > 0.02
        loss = floored(x, is_human)
        zero += float(loss) == 0.0
        if float(loss) == 0.0:
            loss.backward()
            assert x.grad is None or float(x.grad.abs().max()) == 0.0
    assert zero >= 6  # chance and domain KL are alike here: about half the batches are 0
    assert float(floored(separated(), IS_HUMAN)) > 0.5


def test_gradient_size_does_not_depend_on_the_feature_scale():
    """A scale-free loss has gradients ~ 1/scale: at an initialised encoder's feature std
    (~0.003) the KL's gradient was 100-1000x the diffusion gradient. Both alignment losses give
    the features a gradient whose size is the same at any common scale."""
    torch.manual_seed(0)
    da = DomainAdversarial(16, hidden=32)
    for loss in (KLAlignment(noise_floor=False), lambda f, h: da(f, h, 1.0)):
        norms = []
        for scale in (1.0, 1e-3):
            x = (separated() * scale).requires_grad_(True)
            loss(x, IS_HUMAN).backward()
            norms.append(float(x.grad.norm()))
        assert abs(norms[1] / norms[0] - 1) < 1e-3, norms
