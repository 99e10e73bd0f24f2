"""EMA of weights: a copy at the first update, then the warm-up decay, buffers included."""

import torch
from torch import nn

from mtpi.training.ema import EMA, ema_decay


def test_ema_follows_the_decay_schedule():
    model = nn.Linear(3, 2)
    model.register_buffer("scale", torch.ones(2))
    ema = EMA(model, power=0.75, max_decay=0.9999)
    with torch.no_grad():
        model.weight.fill_(2.0)
    ema.update()  # decay 0: a copy
    torch.testing.assert_close(ema.module.weight, model.weight)
    expected = ema.module.weight.clone()
    for n in range(1, 6):
        with torch.no_grad():
            model.weight.add_(1.0)
            model.scale.fill_(float(n))
        d = ema_decay(n)
        expected = d * expected + (1 - d) * model.weight.detach()
        ema.update()
    torch.testing.assert_close(ema.module.weight, expected)
    assert 0 < ema.module.scale[0] < 5  # buffers are averaged too
    assert ema_decay(10**9) == 0.9999 and ema_decay(0) == 0.0
    state = ema.state_dict()
    other = EMA(model)  # a fresh average, then the saved state
    other.load_state_dict(state)
    assert other.num_updates == 6
    torch.testing.assert_close(other.module.weight, ema.module.weight)
