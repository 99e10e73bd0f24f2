# A human demonstrator that executes plans as the robot's does (the schema's defaults, as
# conf/style/robot.yaml): from where the gripper rests, at the robot's speed, following its
# targets with the arm's lag (follow_tau): the execution gap closed; what the hand's geometry
# forces on the plan stays (docs/demonstrators.md).
name: matched
