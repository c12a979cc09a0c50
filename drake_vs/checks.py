"""The argument checks that systems, methods and scenario configs share.

Each raises a one-line ``ValueError`` that starts with the name it was given (a
constructor argument, or a scenario field such as ``scheme.gain_vz``; or a field
below it, ``X_WO.rotation.axis``), and returns
the checked value converted (float, int, array) so that callers write
``self._gain = check_positive("gain", gain)``.
"""

import math
import numbers

import numpy as np
from pydrake.common.schema import Rotation

__all__ = [
    "MAX_ANGLE_DEG",
    "MAX_TRANSLATION",
    "check_choice",
    "check_finite",
    "check_integer",
    "check_non_negative",
    "check_positive",
    "check_range",
    "check_shape",
    "check_transform",
]

# The largest ‖translation‖ [m] of a scenario pose. Composing poses rounds at
# ‖t‖·2⁻⁵² (2e-13 m at 1 km), seven orders below the 1e-6 stop threshold; at
# 1e17 m the spacing of doubles is 16 m, so the pose validated is not the one run.
# Every scene here is within 2 m.
MAX_TRANSLATION = 1e3
# The largest |angle| [deg] of a scenario rotation (AngleAxis angle_deg, each Rpy
# angle): one turn. Beyond it an angle means nothing more, and at 1e17° float
# precision leaves no fraction of a turn.
MAX_ANGLE_DEG = 360.0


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


def check_integer(name, value, *, minimum=None, maximum=None):
    """An integer (not a bool, not a float), ≥ ``minimum`` and ≤ ``maximum`` if
    given, as int."""
    if not (isinstance(value, numbers.Integral) and not isinstance(value, bool)):
        raise ValueError(f"{name}: must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{name}: must be an integer ≥ {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name}: must be an integer ≤ {maximum}, got {value!r}")
    return int(value)


def check_range(name, value, *, above=None, at_least=None, below=None, at_most=None,
                unit="", why=""):
    """A finite real number > ``above``, ≥ ``at_least``, < ``below``, ≤ ``at_most``
    (each bound if given), as float; the message says the bounds (in ``unit``)
    and ``why``."""
    value = check_finite(name, value)
    bounds = [(op, bound) for op, bound in
              ((">", above), ("≥", at_least), ("<", below), ("≤", at_most))
              if bound is not None]
    if not all({">": value > b, "≥": value >= b, "<": value < b, "≤": value <= b}[op]
               for op, b in bounds):
        text = " and ".join(f"{op} {b:g}{unit}" for op, b in bounds)
        raise ValueError(f"{name}: must be {text}{f' ({why})' if why else ''}, got "
                         f"{value:g}{unit}")
    return value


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
    """The RigidTransform of a ``pydrake.common.schema.Transform``: deterministic,
    with no ``base_frame`` (a scenario pose X_AB is in the frame its name says), a
    finite translation within MAX_TRANSLATION of the origin, and a rotation of
    finite angles within MAX_ANGLE_DEG about a non-zero axis (Drake would take a
    zero axis for the identity)."""
    if getattr(transform, "base_frame", None) is not None:
        raise ValueError(f"{name}.base_frame: not used here (the pose is in the frame "
                         f"its name says); remove it, got {transform.base_frame!r}")
    if not transform.IsDeterministic():
        part = "translation" if transform.rotation.IsDeterministic() else "rotation"
        raise ValueError(f"{name}: its {part} must be fixed, not a random "
                         f"distribution")
    rotation = transform.rotation.value
    angles = []
    if isinstance(rotation, Rotation.AngleAxis):
        axis = _vector3(f"{name}.rotation.axis", rotation.axis)
        if axis is not None and not np.linalg.norm(axis) > 1e-9:
            raise ValueError(f"{name}.rotation.axis: must be a non-zero vector (the "
                             f"axis of the rotation), got {axis.tolist()}")
        angles.append((f"{name}.rotation.angle_deg", rotation.angle_deg))
    elif isinstance(rotation, Rotation.Rpy):
        deg = _vector3(f"{name}.rotation.deg", rotation.deg)
        angles += [(f"{name}.rotation.deg[{i}]", v) for i, v in enumerate(
            () if deg is None else deg)]
    for field, angle in angles:
        if isinstance(angle, numbers.Real):  # Not a !Deterministic wrapper.
            check_range(field, angle, at_least=-MAX_ANGLE_DEG, at_most=MAX_ANGLE_DEG,
                        unit="°")
    try:
        X = transform.GetDeterministicValue()
    except Exception as e:  # A malformed transform: say which field.
        raise ValueError(f"{name}: {str(e).splitlines()[0]}") from None
    if not np.all(np.isfinite(X.translation())):
        raise ValueError(f"{name}: translation must be finite, got "
                         f"{X.translation().tolist()}")
    if not np.all(np.isfinite(X.GetAsMatrix4())):
        raise ValueError(f"{name}: pose must be finite")
    distance = np.linalg.norm(X.translation())
    if not distance <= MAX_TRANSLATION:
        raise ValueError(f"{name}.translation: must be within {MAX_TRANSLATION:g} m of "
                         f"the origin (float precision), got ‖t‖ = {distance:.3g} m")
    return X


def _vector3(name, value):
    """check_shape (3,) of a plain array; None for a !Deterministic… wrapper."""
    return check_shape(name, value, (3,)) if isinstance(value, np.ndarray) else None


def _shape_text(shape):
    """(6,), (n, 3): as numpy prints a shape, n for any length."""
    parts = ["n" if n is None else str(n) for n in shape]
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
