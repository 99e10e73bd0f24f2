# The oracle replaying the *hand's* demonstration of each test scene on the robot (policy.source=
# human): the hand demonstrator performs the scene (its plan, with what the hand's geometry forces,
# docs/demonstrators.md) in the matched or the natural style, and the robot's keypoints ride on
# its tool point (mtpi/policies/oracle/policy.py). The tracks a perfectly retargeted human demo
# would give: can the robot do what the hand did? 50 test scenes per job; the robot's own
# demonstrator in each style: oracle_style.
#   python -m mtpi.eval --config-dir sweeps --config-name oracle_human
#   python -m mtpi.eval --config-dir sweeps --config-name oracle_human "hydra.sweeper.params={task:drawer,policy.source:human_at_contact,policy.style:'matched,natural'}"
#     (the drawer's hand demos moved to the gripper's contact: the only task where it moves them)
#   python -m mtpi.analysis.report multirun/oracle_human
defaults:
  - oracle_style
  - _self_

hydra:
  sweeper:
    params:
      task: lift,serve,drawer
      policy.source: human  # swept, so each job's overrides and the tables name it
      policy.style: matched,natural
