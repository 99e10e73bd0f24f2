# ablations on 2 CPU cores: the quickstart MT-π (CPU-sized, 8000 steps), loss {diffusion alone,
# kl_da} x retargeting x embodiment mask, one training seed; 25 robot demos pushing right, 100
# human demos both ways, 100 test scenes of both directions per job. 8 jobs, ~11 minutes each.
#   python -m mtpi.run --config-dir sweeps --config-name ablations_mini
#   python -m mtpi.analysis.report multirun/ablations_mini
defaults:
  - ablations
  - _self_

hydra:
  sweeper:
    params:
      experiment: quickstart
      loss: diffusion,kl_da
      data.mask_embodiment: true,false  # masked first: its no-mask twin is generalization_mini's H+R
      seed: 0
