"""mtpi.geometry: cameras, projection, triangulation, rigid fitting and SE(3) (numpy + torch).

Every function takes numpy arrays or torch tensors (batched over leading dimensions) and returns
the same kind; see the module docstrings for shapes, units and the pixel/camera conventions.
"""

from mtpi.geometry.camera import intrinsics_from_fovy, look_at, project, projection_matrix
from mtpi.geometry.rigid import apply_rigid, fit_rigid
from mtpi.geometry.se3 import (
    axis_angle_to_matrix,
    compose,
    invert_transform,
    make_transform,
    matrix_to_axis_angle,
    transform_points,
)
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
