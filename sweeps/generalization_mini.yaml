# generalization on 2 CPU cores: the CPU presets (quickstart = MT-π, quickstart_dp = DP,
# quickstart_act = ACT), human demos {0, 100}, one training seed, 100 test scenes of both
# directions per job (DP / ACT at human 100: skipped).
#   python -m mtpi.run --config-dir sweeps --config-name generalization_mini
#   python -m mtpi.analysis.report multirun/generalization_mini
defaults:
  - generalization
  - _self_

collect:
  robot:
    seed: 0  # one collection for every training seed, as its records (and demo_style_mini's) ran

hydra:
  sweeper:
    params:
      experiment: quickstart,quickstart_dp,quickstart_act
      data.human_demos: 0,100
      seed: 0
