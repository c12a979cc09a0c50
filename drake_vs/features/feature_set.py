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
