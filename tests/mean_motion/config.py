from mtpi.policies.base import PolicySpec

SPEC = PolicySpec(label="mean motion", observes=("views", "keypoints"), predicts="tracks")
