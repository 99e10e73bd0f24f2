# The drawer's dev study, its second question (exploratory; dev scenes only): is the human share
# of each batch (data.human_fraction, 0.5 by default) a cause of the seeds that never learn the
# left push? The palm-anchor arm of sweeps/drawer_dev.yaml again, at 0.75 instead of 0.5: the
# same five training seeds, each its own demos (the same collection seeds, so the same stores),
# the same 40 dev scenes per job (20 pushing each way); only the batch's mix differs (with 0.5,
# about a quarter of each batch pushes left; with 0.75, about three eighths). Compared per seed
# against drawer_dev's palm jobs (analysis/results/drawer_dev, pinned 32f4828; the training path
# has not changed since: git diff 32f4828 -- mtpi/training mtpi/policies mtpi/data/windows.py):
#   python -m mtpi.analysis.campaign sweeps/drawer_share_dev.yaml
# and read with the report's factor table (the change of data.human_fraction, paired by seed),
# both records' palm jobs linked into one folder:
#   mkdir -p /tmp/share && ln -s $PWD/analysis/results/drawer_dev/*hand_anchor=palm* \
#     $PWD/analysis/results/drawer_share_dev/*seed=* /tmp/share/
#   python -m mtpi.analysis.report /tmp/share
defaults:
  - drawer_dev
  - _self_

hydra:
  sweeper:
    params:
      experiment: quickstart
      style@collect.human.embodiment.style: matched
      collect.human.embodiment.hand_anchor: palm
      data.human_demos: 100
      data.human_fraction: 0.75
      seed: 0,1,2,3,4
