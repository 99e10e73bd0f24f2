"""What DiffusionPolicy declares to the framework (``mtpi.policies.base.PolicySpec``)."""

from mtpi.policies.base import PolicySpec

# robot actions, no human demos; an instance adds the wrist view when it has cam_wrist
SPEC = PolicySpec(
    label="DP", observes=("views", "proprio"), predicts="actions", learns_from=("robot",)
)
