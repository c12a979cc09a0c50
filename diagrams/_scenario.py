"""Shared scenario plumbing: YAML loading and the checks every diagram makes."""

import math

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from drake_vs.features.points import project_points
from drake_vs.interaction.analytic import INTERACTION_MODES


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


def check_servo_fields(scenario, diagram_name):
    """The checks every servo scenario shares: ``diagram``, ``interaction``,
    ``gain``, ``period``, ``divergence_depth_ratio``, ``max_steps``, ``stop_error``."""
    if scenario.diagram != diagram_name:
        raise ValueError(f"diagram: expected {diagram_name!r}, got {scenario.diagram!r}")
    if scenario.interaction not in INTERACTION_MODES:
        raise ValueError(f"interaction: unknown {scenario.interaction!r};"
                         f" expected one of {INTERACTION_MODES}")
    for name in ("gain", "period", "divergence_depth_ratio"):
        check_positive_number(name, getattr(scenario, name))
    if not (isinstance(scenario.max_steps, int) and scenario.max_steps >= 1):
        raise ValueError(f"max_steps: must be an integer ≥ 1, got {scenario.max_steps!r}")
    if not (isinstance(scenario.stop_error, (int, float)) and scenario.stop_error >= 0):
        raise ValueError(f"stop_error: must be ≥ 0, got {scenario.stop_error!r}")
