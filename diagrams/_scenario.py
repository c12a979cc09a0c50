"""Shared scenario plumbing: YAML loading and the checks every diagram makes."""

import math

import numpy as np
from pydrake.common.yaml import yaml_load_typed


def load_scenario_file(schema, *, filename=None, data=None):
    """Loads ``schema`` (a dataclass) from YAML with ``yaml_load_typed``."""
    if (filename is None) == (data is None):
        raise ValueError("give exactly one of filename= or data=")
    try:
        if filename is not None:
            return yaml_load_typed(schema=schema, filename=str(filename))
        return yaml_load_typed(schema=schema, data=data)
    except RuntimeError as e:
        raise ValueError(f"scenario: {e}") from None


def check_positive_number(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: must be positive and finite, got {value!r}")


def check_finite_pose(name, transform):
    """Returns the RigidTransform of a schema Transform, or raises naming ``name``."""
    try:
        X = transform.GetDeterministicValue()
    except Exception as e:  # A stochastic or malformed transform.
        raise ValueError(f"{name}: {e}") from None
    if not np.all(np.isfinite(X.GetAsMatrix4())):
        raise ValueError(f"{name}: pose must be finite")
    return X


def check_points_visible(name, X_CO, p_OP, camera):
    """Raises unless every target point is in front of the camera and in the image."""
    from drake_vs.features.points import project_points

    s, Z = project_points(X_CO, p_OP)
    for i, z in enumerate(Z):
        if not z > 0.0:
            raise ValueError(
                f"{name}: target point {i} is behind the camera (Z = {z:.4g} m)")
    inside = camera.contains_normalized(s.reshape(-1, 2))
    for i, ok in enumerate(inside):
        if not ok:
            raise ValueError(
                f"{name}: target point {i} falls outside the "
                f"{camera.width}×{camera.height} image")
