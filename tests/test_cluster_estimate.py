"""The paper-sized heatmap's cluster estimate (``mtpi.bench.cluster``): the jobs it counts are the
protocol's, its inference FLOPs are one evaluator cycle's (every tracked view, every denoising
step), and its committed page is generated from its committed record."""

from __future__ import annotations

import json
from pathlib import Path

import torch
from torch.utils.flop_counter import FlopCounterMode

from mtpi.bench import cluster
from mtpi.core.schema import TRACK_VIEWS
from mtpi.training.pipeline import build_policy

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / "analysis/results/cluster_estimate/estimate.json"
PAGE = ROOT / "docs/results/cluster_estimate.md"


def test_the_heatmap_grid_trains_the_protocols_72_jobs():
    """docs/results/protocols/heatmap.md: 48 MT-π, 12 DP and 12 ACT trainings of 144 jobs (DP and
    ACT skip the human > 0 columns)."""
    grid = cluster.sweep_grid("heatmap_cpu")
    assert cluster.trainings("heatmap_cpu", grid) == {
        "quickstart": 48, "quickstart_dp": 12, "quickstart_act": 12,
    }  # fmt: skip


def test_inference_flops_are_every_view_embedded_once_and_every_denoising_step():
    cfg = cluster.compose_job("heatmap_cpu", ["experiment=quickstart"])
    _, policy = build_policy(cfg)
    flops = {}
    for n in (2, 4, 6):
        policy.num_inference_steps = n
        flops[n] = cluster.inference_flops(policy, cfg)
    per_step = (flops[4] - flops[2]) / 2
    assert per_step > 0 and abs((flops[6] - flops[4]) / 2 - per_step) < 1e-6 * per_step
    images = torch.zeros(len(TRACK_VIEWS), 3, cfg.data.image_size, cfg.data.image_size)
    with torch.no_grad(), FlopCounterMode(display=False) as embed:
        policy.embed(images)
    once = flops[2] - 2 * per_step  # what a cycle spends outside the denoising loop
    assert abs(once - embed.get_total_flops()) < 0.02 * once  # the two views' images, once each


def test_the_committed_page_is_generated_from_the_committed_estimate():
    est = json.loads(RECORD.read_text())
    body = PAGE.read_text().split("\n", 2)[2]  # below the generated-by header and its blank line
    assert body.strip() == cluster.markdown(est).strip()
    assert est["code"]["dirty"] is False  # made from committed code
