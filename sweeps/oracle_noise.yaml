# The oracle (ground-truth tracks) through the two-view control stack, against added pixel noise.
#   python -m mtpi.eval --config-dir sweeps --config-name oracle_noise
# Results: multirun/oracle_noise/<date>/<job>/results.json (each episode's outcome too); the
# drawer's two directions are swept apart in oracle_noise_drawer.yaml. Table:
#   python -m mtpi.analysis.sweep multirun/oracle_noise/DATE --rows task,control --cols policy.noise_px
defaults:
  - eval
  - override policy: oracle
  - _self_

num_episodes: 20
split: test  # the control stack's gates were chosen on dev scenes; reported on test
workers: 2
progress: false

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/oracle_noise/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      task: lift,serve
      policy.noise_px: 0,1,2,4
      control: sixdof,topdown
