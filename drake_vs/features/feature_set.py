"""The shape of a visual feature, as in ViSP's feature classes: value, desired value,
interaction matrix, error."""

import typing

import numpy as np


class FeatureSet(typing.NamedTuple):
    """A feature vector with its desired value and interaction matrix.

    Attributes:
        s: (..., k) current value.
        s_star: (..., k) desired value.
        L: (..., k, 6) interaction matrix L_s, with ṡ = L_s v_c (34.2).
    """

    s: np.ndarray
    s_star: np.ndarray
    L: np.ndarray

    @property
    def error(self):
        """e = s − s* (34.1)."""
        return self.s - self.s_star


INVALID_POLICIES = ("raise", "nan")


def check_invalid_policy(invalid):
    """Raises unless ``invalid`` is one of INVALID_POLICIES."""
    if invalid not in INVALID_POLICIES:
        raise ValueError(f"invalid must be 'raise' or 'nan', got {invalid!r}")


def mark_lost(fs, ok, invalid, message):
    """The one handling of poses whose features cannot be measured.

    Args:
        fs: a FeatureSet of batch shape (...).
        ok: (...) bool, False where the current pose gives no measurement (a point
            on or behind the camera plane, a line with no image, …).
        invalid: "raise" a ValueError(``message``) if any is not ok, or "nan": s
            of those poses NaN and their L 0, which the servo step reports as
            FEATURES_LOST.

    Returns:
        ``fs`` unchanged when every pose is ok, else as ``invalid`` says.
    """
    check_invalid_policy(invalid)
    ok = np.asarray(ok, dtype=bool)
    if np.all(ok):
        return fs
    if invalid == "raise":
        raise ValueError(message)
    return FeatureSet(s=np.where(ok[..., None], fs.s, np.nan), s_star=fs.s_star,
                      L=np.where(ok[..., None, None], fs.L, 0.0))
