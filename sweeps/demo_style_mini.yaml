# The human demonstrator's style on 2 CPU cores (the human-robot gap as a knob): the drawer's
# generalization (robot demos push right, human demos both ways) with the hand executing as the
# robot does (matched) or as a person would (natural, the default). MT-π with 100 human demos,
# 3 training seeds, 100 test scenes of both directions per job. The methods without human demos
# do not depend on the style: their jobs are generalization_mini's (seed=0,1,2 for MT-π (R)).
#   python -m mtpi.run --config-dir sweeps --config-name demo_style_mini [hydra/launcher=joblib hydra.launcher.n_jobs=2]
#   one field of the hand beside the preset, e.g. its anchor keypoint at the palm (5 seeds, matched):
#   python -m mtpi.run --config-dir sweeps --config-name demo_style_mini hydra/launcher=joblib hydra.launcher.n_jobs=2 \
#     "hydra.sweeper.params={experiment:quickstart,style@collect.human.embodiment.style:matched,data.human_demos:100,seed:'0,1,2,3,4'}" \
#     collect.human.embodiment.hand_anchor=palm
#   python -m mtpi.analysis.report multirun/demo_style_mini
defaults:
  - generalization_mini
  - _self_

collect:
  human:
    embodiment:
      hand_anchor: wrist  # as its record ran (before style=matched carried the palm anchor)

hydra:
  sweeper:
    params:
      experiment: quickstart
      style@collect.human.embodiment.style: matched,natural
      data.human_demos: 100
      seed: 0,1,2
