"""Image encoders: output sizes, no BatchNorm left, local weights only."""

import pytest
import torch
from torch import nn

from mtpi.models.encoders import SpatialSoftmax, resnet18, small_cnn


@pytest.mark.parametrize(
    "make, dim",
    [(resnet18, 512), (small_cnn, 128), (lambda: resnet18(pool="spatial_softmax"), 64)],
)
def test_encoder_shapes_and_groupnorm(make, dim):
    torch.manual_seed(0)
    enc = make()
    x = torch.randint(0, 256, (2, 3, 64, 64), dtype=torch.uint8)
    f = enc(x)
    assert f.shape == (2, dim) and enc.out_dim == dim and torch.isfinite(f).all()
    assert not any(isinstance(m, nn.BatchNorm2d) for m in enc.modules())
    assert any(isinstance(m, nn.GroupNorm) for m in enc.modules())
    # per-sample features do not depend on the rest of the batch (no batch statistics)
    torch.testing.assert_close(enc(x[:1]), f[:1], rtol=1e-4, atol=1e-5)


def test_resnet_weights_come_from_a_local_file(tmp_path):
    import torchvision

    sd = torchvision.models.resnet18(weights=None).state_dict()
    sd["conv1.weight"].fill_(0.5)
    path = tmp_path / "resnet18.pt"
    torch.save(sd, path)
    enc = resnet18(str(path))
    assert torch.all(enc.net[0].weight == 0.5)  # conv1
    with pytest.raises(FileNotFoundError, match="no encoder weights"):
        resnet18(str(tmp_path / "missing.pt"))


def test_spatial_softmax_returns_the_position_of_a_peak():
    pool = SpatialSoftmax(in_channels=1, num_kp=1)
    with torch.no_grad():
        pool.proj.weight.fill_(1.0)
        pool.proj.bias.zero_()
    x = torch.zeros(1, 1, 5, 9)
    x[0, 0, 1, 6] = 60.0  # row 1 of 0..4 -> y = -0.5; column 6 of 0..8 -> x = 0.5
    torch.testing.assert_close(pool(x), torch.tensor([[0.5, -0.5]]), atol=1e-4, rtol=0)
