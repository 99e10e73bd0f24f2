"""EMA of weights: a copy at the first update, then the warm-up decay, buffers included."""

import pytest
import torch
from torch import nn

from mtpi.training.ema import EMA, ema_decay

# decay(n) = 1 - (1 + n) ** -0.75 for n = 1..5, worked out by hand (Diffusion Policy's warm-up)
DECAYS = [0.4053964425, 0.5613086623, 0.6464466094, 0.7009302438, 0.7391525700]


def test_ema_follows_the_decay_schedule():
    """Weights 2, then 3 .. 7 and a buffer 1, then 1 .. 5, averaged with DECAYS: the average is
    the recursion worked out here, the buffer's too; the state round-trips."""
    model = nn.Linear(3, 2)
    model.register_buffer("scale", torch.ones(2))
    ema = EMA(model, power=0.75, max_decay=0.9999)
    with torch.no_grad():
        model.weight.fill_(2.0)
    ema.update()  # decay 0: a copy
    torch.testing.assert_close(ema.module.weight, model.weight)
    weight, scale = 2.0, 1.0
    for n, d in enumerate(DECAYS, start=1):
        with torch.no_grad():
            model.weight.fill_(2.0 + n)
            model.scale.fill_(float(n))
        weight, scale = d * weight + (1 - d) * (2.0 + n), d * scale + (1 - d) * n
        ema.update()
    assert weight == pytest.approx(5.1436269984) and scale == pytest.approx(3.2198389759)
    torch.testing.assert_close(ema.module.weight, torch.full((2, 3), weight))
    torch.testing.assert_close(ema.module.scale, torch.full((2,), scale))  # buffers averaged too
    assert [ema_decay(n) for n in range(1, 6)] == pytest.approx(DECAYS)
    assert ema_decay(10**9) == 0.9999 and ema_decay(0) == 0.0
    other = EMA(model)  # a fresh average, then the saved state
    other.load_state_dict(ema.state_dict())
    assert other.num_updates == 6
    torch.testing.assert_close(other.module.weight, ema.module.weight)
