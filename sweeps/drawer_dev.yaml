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
# - What the seeds that solve the left push share (their left demos, validation errors, probes):
#   python -m mtpi.studies.seed_factors multirun/drawer_dev --where direction=left \
#     --by collect.human.embodiment.hand_anchor --open-loop analysis/results/drawer_dev_open_loop \
#     --along-training
#   (the open-loop record: mtpi.studies.open_loop multirun/drawer_dev --store ... --out ...)
# - 40 dev scenes per job, exactly 20 pushing each way (task.direction=alternate), traced.
#   python -m mtpi.run --config-dir sweeps --config-name drawer_dev hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python -m mtpi.analysis.report multirun/drawer_dev
# - The data held apart from the training seed: one collection, five training seeds
#   ... 'hydra.sweeper.params.seed=0,1,2,3,4' collect.robot.seed=0
# - The training path alone (the same seed and data, other floating-point rounding: on serve,
#   robot 5, this alone moved a job from 3/50 to 8/50, docs/results/heatmap_cpu_avx512.md): on
#   an AVX-512 chip, the sweep with every kernel pinned to AVX2 (the campaigns' pins) and again
#   at AVX-512, compared job by job (python -m mtpi.analysis.rerun multirun/drawer_dev
#   multirun/drawer_dev_avx512):
#   ATEN_CPU_CAPABILITY=avx2 MKL_ENABLE_INSTRUCTIONS=AVX2 ONEDNN_MAX_CPU_ISA=AVX2 python -m mtpi.run ...
#   ATEN_CPU_CAPABILITY=avx512 MKL_ENABLE_INSTRUCTIONS=AVX512 ONEDNN_MAX_CPU_ISA=AVX512_CORE \
#     python -m mtpi.run ... hydra.sweep.dir=multirun/drawer_dev_avx512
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
