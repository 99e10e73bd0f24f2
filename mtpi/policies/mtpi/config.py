"""What MTPiPolicy declares to the framework (``mtpi.policies.base.PolicySpec``)."""

from mtpi.policies.base import PolicySpec

SPEC = PolicySpec(label="MT-π", observes=("views", "keypoints"), predicts="tracks")
