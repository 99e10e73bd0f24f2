# MT-π's image encoder x denoising backbone on the drawer of `generalization` (robot demos push
# right, 100 human demos both ways; 100 test scenes of both directions), 3 training seeds, the
# paper's sizes (GPU jobs). A local pretrained ResNet: policy.encoder.weights_path=FILE.
#   python -m mtpi.run --config-dir sweeps --config-name ablations_arch
#   python -m mtpi.analysis.report multirun/ablations_arch
defaults:
  - generalization
  - _self_

hydra:
  sweeper:
    params:
      experiment: paper
      data.human_demos: 100
      encoder: resnet18,resnet34,small_cnn
      backbone: unet1d,transformer
      seed: 0,1,2
