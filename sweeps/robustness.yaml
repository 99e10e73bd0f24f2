# Robustness (beyond the paper): trained checkpoints evaluated under seeded test-time changes of
# the scene (conf/perturb): both cameras moved and re-calibrated (the paper argues motion tracks
# are viewpoint-agnostic: measured here), lighting, object appearance. Every checkpoint sees the
# same 50 perturbed test scenes. Here: heatmap's MT-π (25 robot + 100 human demos) and DP (25
# robot demos), 3 training seeds each; run `heatmap` first, or list other checkpoints:
#   python -m mtpi.eval --config-dir sweeps --config-name robustness
#   python -m mtpi.eval --config-dir sweeps --config-name robustness "checkpoint='a/last.safetensors','b/last.safetensors'"
#   python -m mtpi.analysis.report multirun/robustness
# Relaunching finishes the missing jobs only (resume=true). A path with commas is quoted.
defaults:
  - eval
  - override /task: serve
  - _self_

num_episodes: 50
split: test  # reported: the held-out scenes, never used to choose a setting
workers: 2
resume: true
progress: false

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/${hydra.job.config_name}
    subdir: ${mtpi.job_dir:${hydra.sweeper.params},${hydra.overrides.task}}  # mtpi/resolvers.py
  sweeper:
    params:
      checkpoint: >-
        'multirun/heatmap/data.human_demos=100,data.robot_demos=25,experiment=paper,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=100,data.robot_demos=25,experiment=paper,seed=1/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=100,data.robot_demos=25,experiment=paper,seed=2/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=0,data.robot_demos=25,experiment=paper_dp,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=0,data.robot_demos=25,experiment=paper_dp,seed=1/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=0,data.robot_demos=25,experiment=paper_dp,seed=2/train/checkpoints/last.safetensors'
      perturb: none,cameras,lighting,appearance
