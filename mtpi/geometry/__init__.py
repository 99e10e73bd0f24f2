"""mtpi.geometry: cameras, projection, triangulation, rigid fitting, SE(3) and rotations.

numpy float64 throughout, batched over leading dimensions; see the module docstrings for
shapes, units, the pixel/camera conventions and the two quaternion conventions (``rotations``).
"""

from mtpi.geometry.camera import intrinsics_from_fovy, look_at, project, projection_matrix
from mtpi.geometry.rigid import apply_rigid, fit_rigid
from mtpi.geometry.rotations import axis_angle_to_matrix, matrix_to_axis_angle
from mtpi.geometry.se3 import compose, invert_transform, make_transform, transform_points
from mtpi.geometry.triangulation import (
    DegenerateViewsError,
    camera_center,
    reprojection_errors,
    triangulate,
)

__all__ = [
    "DegenerateViewsError",
    "apply_rigid",
    "axis_angle_to_matrix",
    "camera_center",
    "compose",
    "fit_rigid",
    "intrinsics_from_fovy",
    "invert_transform",
    "look_at",
    "make_transform",
    "matrix_to_axis_angle",
    "project",
    "projection_matrix",
    "reprojection_errors",
    "transform_points",
    "triangulate",
]
