# The drawer's dev study (exploratory; dev scenes only, never the protocol's): why some seeds of
# MT-π (H+R, matched hand) close the door from the left in every scene and others never reach it,
# and whether `style=matched` should carry the palm anchor. 2 CPU cores, the CPU preset.
# - Each training seed draws its own demonstrations (collect.robot.seed: ${seed}; the human
#   store's seed follows the robot's, conf/run.yaml), so the seeds vary the data too.
# - A checkpoint every 2000 steps (trainer.keep_every) for where along training the left push
#   appears, in closed loop: python -m mtpi.studies.along_training multirun/drawer_dev \
#     --by direction -- task.direction=left num_episodes=20 workers=2
#   and open loop, on held-out robot demos pushing left (mtpi.studies.open_loop's docstring):
#   python -m mtpi.studies.open_loop multirun/drawer_dev --kept --store data/probe/drawer_robot_left
# - 40 dev scenes per job, exactly 20 pushing each way (task.direction=alternate), traced.
#   python -m mtpi.run --config-dir sweeps --config-name drawer_dev hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python -m mtpi.analysis.report multirun/drawer_dev
# - The data held apart from the training seed: one collection, five training seeds
#   ... 'hydra.sweeper.params.seed=0,1,2,3,4' collect.robot.seed=0
defaults:
  - demo_style_mini
  - _self_

collect:
  robot:
    seed: ${seed}
trainer:
  keep_every: 2000
evaluate:
  num_episodes: 40
  split: dev
  trace: true  # each plan's targets and gates, for python -m mtpi.studies.push_trace
  task:
    direction: alternate

hydra:
  sweeper:
    params:
      experiment: quickstart
      style@collect.human.embodiment.style: matched
      collect.human.embodiment.hand_anchor: wrist,palm
      data.human_demos: 100
      seed: 0,1,2,3,4
