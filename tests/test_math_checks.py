"""drake_vs.checks: each check returns the value converted, and refuses a bad one
with a one-line ValueError that starts with the name it was given."""

import math

import numpy as np
import numpy.testing as npt
import pytest

from drake_vs.checks import (
    check_choice,
    check_finite,
    check_integer,
    check_non_negative,
    check_positive,
    check_shape,
)

NAME = "scheme.gain_vz"  # a dotted scenario field, as the scenario layer names them
NOT_NUMBERS = [True, False, "1.0", None, [1.0], np.array([1.0])]
NOT_FINITE = [math.nan, math.inf, -math.inf, np.float64("nan")]


def _refused(check, *args, **kwargs):
    """Calls the check, expects its ValueError, returns the message."""
    with pytest.raises(ValueError) as info:
        check(NAME, *args, **kwargs)
    message = str(info.value)
    assert message.startswith(f"{NAME}: "), message
    assert "\n" not in message, message
    return message


def _is_exactly(value, kind, expected):
    return type(value) is kind and value == expected


# ------------------------------------------------------------------ check_finite


@pytest.mark.parametrize("value", [0, -3, 2.5, -1e300, np.float32(0.5), np.int64(7)])
def test_finite_accepts_and_returns_float(value):
    assert _is_exactly(check_finite(NAME, value), float, float(value))


@pytest.mark.parametrize("value", NOT_NUMBERS + NOT_FINITE)
def test_finite_refuses(value):
    _refused(check_finite, value)


# ------------------------------------------------------------------ check_positive


@pytest.mark.parametrize("value", [1, 1e-300, 0.04, np.float64(2.0), np.int32(3)])
def test_positive_accepts_and_returns_float(value):
    assert _is_exactly(check_positive(NAME, value), float, float(value))
    assert _is_exactly(check_positive(NAME, value, allow_inf=True), float, float(value))


@pytest.mark.parametrize("value", NOT_NUMBERS + NOT_FINITE + [0, 0.0, -0.0, -1, -1e-300])
def test_positive_refuses(value):
    message = _refused(check_positive, value)
    assert "positive and finite" in message


def test_positive_allow_inf_accepts_inf_only():
    assert check_positive(NAME, math.inf, allow_inf=True) == math.inf
    assert check_positive(NAME, np.inf, allow_inf=True) == math.inf
    for value in [math.nan, -math.inf, 0.0, -1.0, True, "inf"]:
        message = _refused(check_positive, value, allow_inf=True)
        assert "(or .inf)" in message


# ------------------------------------------------------------------ check_non_negative


@pytest.mark.parametrize("value", [0, 0.0, -0.0, 1e-300, 5, np.float64(0.25)])
def test_non_negative_accepts_and_returns_float(value):
    assert _is_exactly(check_non_negative(NAME, value), float, float(value))


@pytest.mark.parametrize("value", NOT_NUMBERS + NOT_FINITE + [-1, -1e-300])
def test_non_negative_refuses(value):
    message = _refused(check_non_negative, value)
    assert "≥ 0" in message


# ------------------------------------------------------------------ check_integer


@pytest.mark.parametrize("value", [0, -4, 12, np.int64(3), np.uint8(200)])
def test_integer_accepts_and_returns_int(value):
    assert _is_exactly(check_integer(NAME, value), int, int(value))


@pytest.mark.parametrize("value", [True, False, 1.0, 2.5, math.nan, math.inf, "3", None,
                                   np.float64(3.0)])
def test_integer_refuses_non_integers(value):
    message = _refused(check_integer, value)
    assert "must be an integer" in message


def test_integer_minimum():
    assert _is_exactly(check_integer(NAME, 1, minimum=1), int, 1)
    assert _is_exactly(check_integer(NAME, np.int64(6), minimum=1), int, 6)
    for value in [0, -1]:
        assert "≥ 1" in _refused(check_integer, value, minimum=1)
    assert "≥ 0" in _refused(check_integer, -1, minimum=0)
    _refused(check_integer, True, minimum=0)  # A bool is not an integer, even ≥ 0.


# ------------------------------------------------------------------ check_choice


def test_choice():
    choices = ("twist", "direct")
    assert check_choice(NAME, "direct", choices) == "direct"
    message = _refused(check_choice, "sideways", choices)
    assert "'sideways'" in message and "('twist', 'direct')" in message
    _refused(check_choice, "", choices)
    _refused(check_choice, None, choices)
    # Any iterable of choices; the message lists them.
    assert check_choice(NAME, 2, range(3)) == 2
    assert "(0, 1, 2)" in _refused(check_choice, 3, range(3))


# ------------------------------------------------------------------ check_shape


def test_shape_accepts_and_returns_float_array():
    result = check_shape(NAME, [[1, 2, 3], [4, 5, 6]], (None, 3))
    assert isinstance(result, np.ndarray) and result.dtype == float
    npt.assert_array_equal(result, [[1, 2, 3], [4, 5, 6]])
    assert check_shape(NAME, np.zeros(6), (6,)).shape == (6,)
    assert check_shape(NAME, np.zeros((0, 3)), (None, 3)).shape == (0, 3)
    assert check_shape(NAME, 2, ()).shape == ()


@pytest.mark.parametrize("value, shape", [
    (np.zeros(5), (6,)),          # wrong length
    (np.zeros((6, 1)), (6,)),     # wrong number of axes
    (np.zeros(6), (None, 3)),
    (np.zeros((4, 2)), (None, 3)),
    (np.zeros((2, 3)), (3, None)),
    (1.0, (1,)),
])
def test_shape_refuses_wrong_shapes(value, shape):
    assert "expected shape" in _refused(check_shape, value, shape)


@pytest.mark.parametrize("value", [
    [0.0, math.nan, 1.0], [math.inf, 0.0, 0.0], [0.0, 0.0, -math.inf]])
def test_shape_refuses_non_finite_arrays(value):
    assert "finite" in _refused(check_shape, value, (3,))
    assert "finite" in _refused(check_shape, [value], (None, 3))


@pytest.mark.parametrize("value", [["a", "b"], [None, 1.0], [[1.0, 2.0], [3.0]],
                                   {"x": 1.0}])
def test_shape_refuses_non_numbers(value):
    _refused(check_shape, value, (2,))
