"""drake_vs.checks, the bounded checks: check_range, check_integer's maximum and
check_transform (a scenario pose: deterministic, no base_frame, finite, a
translation within MAX_TRANSLATION, a non-zero rotation axis, angles within one
turn). Each refusal is one line that starts with the name (or a field below it)."""

import math

import numpy as np
import pytest
from pydrake.common.schema import Rotation, Transform, UniformVector
from pydrake.math import RigidTransform, RollPitchYaw

from drake_vs.checks import (
    MAX_ANGLE_DEG,
    MAX_TRANSLATION,
    check_integer,
    check_range,
    check_transform,
)

NAME = "X_WO"


def _refused(check, *args, **kwargs):
    with pytest.raises(ValueError) as info:
        check(NAME, *args, **kwargs)
    message = str(info.value)
    assert message.startswith(NAME) and "\n" not in message, message
    return message


# ------------------------------------------------------------------ check_range


def test_range_accepts_inside_and_at_closed_bounds():
    assert check_range(NAME, 1, at_least=1.0, at_most=170.0) == 1.0
    assert type(check_range(NAME, np.float32(0.5), above=0.0, below=1.0)) is float
    assert check_range(NAME, 170.0, at_least=1.0, at_most=170.0) == 170.0
    assert check_range(NAME, -1e300) == -1e300  # No bound: finite only.


@pytest.mark.parametrize("value, bounds, text", [
    (1.0, dict(above=1.0), "must be > 1, got 1"),
    (0.5, dict(at_least=1.0), "must be ≥ 1, got 0.5"),
    (0.5, dict(below=0.5), "must be < 0.5, got 0.5"),
    (171.0, dict(at_least=1.0, at_most=170.0, unit="°"),
     "must be ≥ 1° and ≤ 170°, got 171°"),
    (0.05, dict(at_least=1e-4, at_most=0.04, unit=" s", why="≤ the period"),
     "must be ≥ 0.0001 s and ≤ 0.04 s (≤ the period), got 0.05 s"),
])
def test_range_says_the_bounds(value, bounds, text):
    assert _refused(check_range, value, **bounds) == f"{NAME}: {text}"


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, "1", None, True])
def test_range_refuses_what_is_not_a_finite_number(value):
    assert "finite number" in _refused(check_range, value, above=0.0)


# ------------------------------------------------------------------ check_integer


def test_integer_maximum():
    assert check_integer(NAME, 10**6, minimum=1, maximum=10**6) == 10**6
    assert "≤ 1000000" in _refused(check_integer, 10**6 + 1, maximum=10**6)
    assert "≥ 1" in _refused(check_integer, 0, minimum=1, maximum=10**6)
    assert "an integer" in _refused(check_integer, 1000.0, maximum=10**6)


# ------------------------------------------------------------------ check_transform


def test_transform_gives_the_pose():
    X = check_transform(NAME, Transform(RigidTransform(RollPitchYaw(0.1, 0.2, 0.3),
                                                       [0.5, 0.0, 1.0])))
    expected = RigidTransform(RollPitchYaw(0.1, 0.2, 0.3), [0.5, 0.0, 1.0])
    assert X.IsNearlyEqualTo(expected, 1e-15)
    axis = Transform(translation=[0, 0, 1])
    axis.rotation = Rotation(value=Rotation.AngleAxis(angle_deg=-MAX_ANGLE_DEG,
                                                      axis=[0, 0, 2]))
    assert check_transform(NAME, axis).rotation().IsNearlyIdentity(1e-12)
    far = Transform(translation=[MAX_TRANSLATION, 0.0, 0.0])
    assert check_transform(NAME, far).translation()[0] == MAX_TRANSLATION


def _with_rotation(value):
    transform = Transform(translation=[0.0, 0.0, 1.0])
    transform.rotation = Rotation(value=value)
    return transform


@pytest.mark.parametrize("transform, text", [
    (Transform(translation=[math.nan, 0, 0]), f"{NAME}: translation must be finite"),
    (Transform(translation=[0, 0, 1.001 * MAX_TRANSLATION]),
     f"{NAME}.translation: must be within 1000 m"),
    (Transform(translation=[1e17, 0, 0]), "‖t‖ = 1e+17 m"),
    (_with_rotation(Rotation.AngleAxis(angle_deg=30.0, axis=[0, 0, 0])),
     f"{NAME}.rotation.axis: must be a non-zero vector"),
    (_with_rotation(Rotation.AngleAxis(angle_deg=30.0, axis=[0, math.nan, 1])),
     f"{NAME}.rotation.axis: values must be finite"),
    (_with_rotation(Rotation.AngleAxis(angle_deg=math.inf, axis=[0, 0, 1])),
     f"{NAME}.rotation.angle_deg: must be a finite number"),
    (_with_rotation(Rotation.AngleAxis(angle_deg=361.0, axis=[0, 0, 1])),
     f"{NAME}.rotation.angle_deg: must be ≥ -360° and ≤ 360°"),
    (_with_rotation(Rotation.Rpy(deg=[0, 0, -400])), f"{NAME}.rotation.deg[2]: "),
    (_with_rotation(Rotation.Rpy(deg=[math.nan, 0, 0])), f"{NAME}.rotation.deg: "),
    (_with_rotation(Rotation.Uniform()), f"{NAME}: its rotation must be fixed"),
    (Transform(base_frame="world"), f"{NAME}.base_frame: not used here"),
])
def test_transform_refuses(transform, text):
    assert text in _refused(check_transform, transform)


def test_transform_refuses_a_random_translation():
    transform = Transform()
    transform.translation = UniformVector[3](min=[0, 0, 0], max=[1, 1, 1])
    assert "its translation must be fixed" in _refused(check_transform, transform)
