# oracle_noise for the drawer, each push direction on its own.
#   python -m mtpi.eval --config-dir sweeps --config-name oracle_noise_drawer
defaults:
  - oracle_noise
  - _self_

hydra:
  sweep:
    dir: multirun/oracle_noise_drawer/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      task: drawer
      task.direction: left,right
      policy.noise_px: 0,1,2,4
