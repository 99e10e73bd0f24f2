"""drawer: close a sliding door by pushing it left or right; the robot's demos push one way, the
human's both, for the paper's motions seen only in human video (the declaration; the scene,
plan and outcome are env.py)."""

from mtpi.sim.tasks.spec import CameraSpec, TaskSpec

SPEC = TaskSpec(
    name="drawer",
    env="DrawerEnv",
    # 2: the gripper pushes with its leading finger, as high as the hand, between posts moved out
    # of reach, on a door that hangs clear of its rail (docs/demonstrators.md)
    revision=2,
    grasps=None,  # a push: no grasp labels in human video
    # wider and higher than the default views: both embodiments start their push up to ~0.33 m
    # to the side of the door (the gripper's trailing finger 4 cm farther), where the default
    # views lost a keypoint in a third of the hand's frames (test_sim checks >= 98%)
    cameras=(
        CameraSpec("cam_left", eye=(0.55, 0.42, 1.40), target=(-0.04, 0.0, 0.90), fovy=48.0),
        CameraSpec("cam_right", eye=(0.55, -0.42, 1.40), target=(-0.04, 0.0, 0.90), fovy=48.0),
    ),
    options=("direction",),  # task.direction: left | right | both (drawn) | alternate (by index)
)
