# heatmap on 2 CPU cores: the CPU presets (quickstart = MT-π, quickstart_dp = DP, quickstart_act =
# ACT; the same 8000 steps of batch 32), robot {5, 10} x human {0, 50}, one training seed, 50 test
# scenes per job (DP / ACT at human 50: skipped). Two jobs at a time, a core each, cost fewer
# core-seconds than one job on both cores (analysis/results/bench_cell).
#   python -m mtpi.run --config-dir sweeps --config-name heatmap_mini [hydra/launcher=joblib hydra.launcher.n_jobs=2]
#   python -m mtpi.analysis.report multirun/heatmap_mini
defaults:
  - heatmap
  - _self_

collect:
  robot:
    num_episodes: ${mtpi.with_val:10}  # 10 counted + the data.val_demos validation pool
  human:
    num_episodes: ${mtpi.with_val:50}

hydra:
  sweeper:
    params:
      data.robot_demos: 5,10
      experiment: quickstart,quickstart_dp,quickstart_act
      data.human_demos: 0,50
      seed: 0
