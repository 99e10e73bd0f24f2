"""serve: put an item on a plate whose position varies, the paper's Serve Egg / Fork on Plate
(the declaration; the scene, plan and outcome are env.py)."""

from mtpi.sim.tasks.spec import TaskSpec

SPEC = TaskSpec(name="serve", env="ServeEnv", grasps="item")
