# The track gate's reprojection threshold (control.max_reproj_px), chosen on the dev scenes of the
# drawer: demo_style_mini's MT-π (H+R) checkpoints (natural human demos, 3 training seeds) under
# thresholds 10 (the default), 20 and 40 px, 100 dev scenes of both directions per job. A model
# whose two views disagree on a push (left pushes reproject at 14-15 px on seed 0) holds every
# plan at 10 px; a looser gate lets it move, and lets wrong points in.
#   python -m mtpi.run --config-dir sweeps --config-name demo_style_mini   (first: the checkpoints)
#   python -m mtpi.eval --config-dir sweeps --config-name reproj_gate_drawer_mini
#   python -m mtpi.analysis.report multirun/reproj_gate_drawer_mini
defaults:
  - control_drawer
  - _self_

split: dev  # a choice: made on the dev scenes, never on the reported ones

hydra:
  sweeper:
    params:
      control: topdown  # the default control
      control.max_reproj_px: 10,20,40
      checkpoint: >-
        'multirun/demo_style_mini/data.human_demos=100,experiment=quickstart,seed=0,style@collect.human.embodiment.style=natural/train/checkpoints/last.safetensors',
        'multirun/demo_style_mini/data.human_demos=100,experiment=quickstart,seed=1,style@collect.human.embodiment.style=natural/train/checkpoints/last.safetensors',
        'multirun/demo_style_mini/data.human_demos=100,experiment=quickstart,seed=2,style@collect.human.embodiment.style=natural/train/checkpoints/last.safetensors'
