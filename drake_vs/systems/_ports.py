"""Small helpers shared by the systems: period checks and RigidTransform values."""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform


def check_period(name, period):
    if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
        raise ValueError(f"{name} must be a positive number of seconds, got {period!r}")
    return float(period)


def check_positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return float(value)


def rigid_transform_value():
    return AbstractValue.Make(RigidTransform())


def to_matrix(X):
    """RigidTransform → 4×4 numpy array."""
    return X.GetAsMatrix4()


def to_rigid_transform(X):
    """4×4 numpy array → RigidTransform (projecting R onto SO(3) is not needed:
    the layer-2 maps keep it orthonormal to machine precision)."""
    return RigidTransform(np.asarray(X))
