"""lift: grasp a cube and lift it 10 cm (the declaration; the scene, plan and outcome are env.py)."""

from mtpi.sim.tasks.spec import TaskSpec

SPEC = TaskSpec(name="lift", env="LiftEnv", grasps="cube")
