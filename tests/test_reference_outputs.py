"""Every network and policy loss gives its stored outputs on fixed inputs
(``tests/reference_outputs.py``; after a deliberate change: ``python -m tests.reference_outputs
--write`` and commit ``tests/reference/outputs.safetensors``)."""

from __future__ import annotations

import pytest
import torch
from safetensors.torch import load_file

from tests import reference_outputs

# float32 networks: other CPUs' kernels (AVX-512 vs AVX2) differ in the last bits, a changed
# layer or initialisation by far more
RTOL, ATOL = 1e-4, 1e-5


@pytest.fixture(scope="module")
def outputs():
    return reference_outputs.compute(), load_file(str(reference_outputs.FILE))


def test_every_case_has_its_stored_outputs(outputs):
    computed, stored = outputs
    assert set(computed) == set(stored), (
        "cases changed: python -m tests.reference_outputs --write, then commit the file"
    )


@pytest.mark.parametrize("case", sorted(load_file(str(reference_outputs.FILE))))
def test_outputs_are_the_stored_ones(outputs, case):
    computed, stored = outputs
    torch.testing.assert_close(computed[case], stored[case], rtol=RTOL, atol=ATOL)
