"""What OraclePolicy declares to the framework (``mtpi.policies.base.PolicySpec``)."""

from mtpi.policies.base import PolicySpec

SPEC = PolicySpec(label="oracle", observes=("keypoints",), predicts="tracks", learns_from=())
