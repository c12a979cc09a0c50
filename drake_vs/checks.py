"""The argument checks that systems, methods and scenario configs share.

Each raises a one-line ``ValueError`` that starts with the name it was given (a
constructor argument, or a scenario field such as ``scheme.gain_vz``), and returns
the checked value converted (float, int, array) so that callers write
``self._gain = check_positive("gain", gain)``.
"""

import math
import numbers

import numpy as np

__all__ = [
    "check_choice",
    "check_finite",
    "check_integer",
    "check_non_negative",
    "check_positive",
    "check_shape",
    "check_transform",
]


def _is_real(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def check_finite(name, value):
    """A finite real number, as float."""
    if not (_is_real(value) and math.isfinite(value)):
        raise ValueError(f"{name}: must be a finite number, got {value!r}")
    return float(value)


def check_positive(name, value, *, allow_inf=False):
    """A real number > 0 (finite unless ``allow_inf``), as float."""
    ok = _is_real(value) and value > 0 and (allow_inf or math.isfinite(value))
    if not ok:
        what = "positive (or .inf)" if allow_inf else "positive and finite"
        raise ValueError(f"{name}: must be {what}, got {value!r}")
    return float(value)


def check_non_negative(name, value):
    """A finite real number ≥ 0, as float."""
    if not (_is_real(value) and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}: must be ≥ 0 and finite, got {value!r}")
    return float(value)


def check_integer(name, value, *, minimum=None):
    """An integer (not a bool, not a float), ≥ ``minimum`` if given, as int."""
    if not (isinstance(value, numbers.Integral) and not isinstance(value, bool)):
        raise ValueError(f"{name}: must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{name}: must be an integer ≥ {minimum}, got {value!r}")
    return int(value)


def check_choice(name, value, choices):
    """One of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name}: unknown {value!r}; expected one of {tuple(choices)}")
    return value


def check_shape(name, value, shape):
    """A finite float array of ``shape`` (None in it matches any length)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers of shape {_shape_text(shape)}, "
                         f"got {value!r}") from None
    if array.ndim != len(shape) or any(
            want is not None and have != want for have, want in zip(array.shape, shape)):
        raise ValueError(f"{name}: expected shape {_shape_text(shape)}, got "
                         f"{array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: values must be finite")
    return array


def check_transform(name, transform):
    """The RigidTransform of a ``pydrake.common.schema.Transform``, finite and
    deterministic."""
    try:
        X = transform.GetDeterministicValue()
    except Exception as e:  # A stochastic or malformed transform: say which field.
        raise ValueError(f"{name}: {e}") from None
    if not np.all(np.isfinite(X.GetAsMatrix4())):
        raise ValueError(f"{name}: pose must be finite")
    return X


def _shape_text(shape):
    """(6,), (n, 3): as numpy prints a shape, n for any length."""
    parts = ["n" if n is None else str(n) for n in shape]
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
