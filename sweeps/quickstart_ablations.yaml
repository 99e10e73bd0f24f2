# MT-π ablations at the quickstart scale (lift, 25 robot + 100 human demos, CPU-sized model):
# alignment losses x retargeting. Each job collects nothing once data/quickstart exists.
#   python -m mtpi.run --config-dir sweeps --config-name quickstart_ablations
#   python -m mtpi.analysis.sweep multirun/quickstart_ablations/DATE --rows loss --cols retarget
# Slurm: add hydra/launcher=slurm hydra.launcher.partition=... (conf/hydra/launcher/slurm.yaml).
defaults:
  - run
  - _self_

progress: false
evaluate:
  split: dev  # a development sweep: settings are chosen from it, so it runs the dev scenes
trainer:
  progress: false

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/quickstart_ablations/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      experiment: quickstart
      loss: diffusion,kl,da,kl_da
      retarget: "on,off"
