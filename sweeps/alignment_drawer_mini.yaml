# The image-alignment loss on the drawer's generalization, on 2 CPU cores, chosen on the dev
# scenes: the quickstart MT-π (H+R, 25 robot demos pushing right + 100 natural human demos both
# ways) with the diffusion loss alone (the CPU presets' default), + KL at the paper's weight
# (loss=kl, lambda_KL = 1) and + KL + domain-adversarial (kl_da); one training seed, 100 dev scenes
# of both directions per job. Run side by side: 3 jobs, ~55 minutes in all.
#   python -m mtpi.run --config-dir sweeps --config-name alignment_drawer_mini hydra/launcher=joblib hydra.launcher.n_jobs=3
#   python -m mtpi.analysis.report multirun/alignment_drawer_mini
defaults:
  - generalization_mini
  - _self_

evaluate:
  split: dev  # a setting is chosen here; the test split reports it

hydra:
  sweeper:
    params:
      experiment: quickstart
      data.human_demos: 100
      loss: diffusion,kl,kl_da
      seed: 0
