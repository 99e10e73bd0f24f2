# Exploratory, dev scenes only: does the baselines' gripper tilt cost them serve in heatmap_cpu?
# There DP and ACT grasp the pan about as often as MT-π (R) at 25 robot demos but complete far
# fewer grasps, and their failed grasps tilt the gripper a median 21 deg (DP) and 51 deg (ACT)
# from vertical, MT-π (R)'s 3 (analysis/results/heatmap_after_grasp). control=topdown chains each
# step's turn from the measured orientation, so a tilt once taken is kept; control.rotation=upright
# aims every target back to the first plan's orientation. The same checkpoints (heatmap_cpu at 25
# robot demos: DP, ACT, MT-π (R), seeds 0-2) under both, 50 dev scenes each: 18 evaluations,
# about 45 min of both cores.
#   ln -s CAMPAIGN_WORKTREE/multirun/heatmap_cpu multirun/heatmap_cpu   (where the checkpoints are:
#     the campaign's launch prints its worktree)
#   python -m mtpi.eval --config-dir sweeps --config-name upright_dev
#   python -m mtpi.analysis.report multirun/upright_dev
#   python -m mtpi.studies.after_grasp multirun/upright_dev --by policy,control.rotation
defaults:
  - control
  - _self_

split: dev  # a question about the record, asked on the dev scenes, never the protocol's
control:
  rotation: yaw

hydra:
  sweeper:
    params:
      control: topdown  # (the control sweep it extends also sweeps sixdof)
      control.rotation: yaw,upright
      checkpoint: >-
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart_dp,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart_dp,seed=1/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart_dp,seed=2/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart_act,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart_act,seed=1/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart_act,seed=2/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart,seed=1/train/checkpoints/last.safetensors',
        'multirun/heatmap_cpu/data.human_demos=0,data.robot_demos=25,experiment=quickstart,seed=2/train/checkpoints/last.safetensors'
