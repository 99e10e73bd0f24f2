from tests.mean_motion.policy import MeanMotionPolicy  # the class its _target_ names

__all__ = ["MeanMotionPolicy"]
