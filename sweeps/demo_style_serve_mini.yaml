# Does the human demonstrator's style change what human video is worth? Serve on 2 CPU cores:
# MT-π at robot {5, 10} + 50 human demos, the hand executing as the robot does (matched) or as a
# person would (natural, the default), 3 training seeds, 50 test scenes per job. MT-π without
# human demos does not depend on the style: its jobs are heatmap_mini's (seed=0,1,2 there).
#   python -m mtpi.run --config-dir sweeps --config-name demo_style_serve_mini [hydra/launcher=joblib hydra.launcher.n_jobs=2]
#   python -m mtpi.analysis.report multirun/demo_style_serve_mini
defaults:
  - heatmap_mini
  - _self_

collect:
  human:
    embodiment:
      hand_anchor: wrist  # as its record ran (before style=matched carried the palm anchor)

hydra:
  sweeper:
    params:
      data.robot_demos: 5,10
      experiment: quickstart
      style@collect.human.embodiment.style: matched,natural
      data.human_demos: 50
      seed: 0,1,2
