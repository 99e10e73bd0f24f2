# A human demonstrator that executes plans as the robot's does (the schema's defaults, as
# conf/style/robot.yaml): from where the gripper rests, at the robot's speed, following its
# targets with the arm's lag (follow_tau): the execution gap closed; what the hand's geometry
# forces on the plan stays (docs/demonstrators.md). Its anchor keypoint is the palm point that
# sits where the robot's anchor does (the keypoints correspond; decided on dev scenes by
# sweeps/drawer_dev.yaml, docs/results/drawer_dev.md).
name: matched
hand_anchor: palm
