# MT-π's embodiment-gap knobs where they matter: the drawer of `generalization` (robot demos push
# right, 100 human demos push both ways; every job tested on 100 scenes of both directions, the
# tables split by direction). Alignment loss x keypoint retargeting x the image option that hides
# the embodiment (data.mask_embodiment: arm and hand painted over, masks from FK + the robot model
# and from the tracked hand joints), 3 training seeds, the paper's sizes (GPU jobs). Encoders and
# backbones: ablations_arch. On 2 cores: ablations_mini.
#   python -m mtpi.run --config-dir sweeps --config-name ablations
#   python -m mtpi.analysis.report multirun/ablations
defaults:
  - generalization
  - _self_

hydra:
  sweeper:
    params:
      experiment: paper
      data.human_demos: 100
      loss: diffusion,kl,da,kl_da
      retarget: "on,off"
      data.mask_embodiment: false,true
      seed: 0,1,2
