# conf/policy/mean_motion.yaml in a project of one's own (policy=mean_motion)
_target_: tests.mean_motion.MeanMotionPolicy
horizon: ${data.horizon}
image_size: ${data.image_size}
