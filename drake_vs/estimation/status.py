"""Status codes and input checks shared by the estimators.

An estimator never raises for bad *data* (too few, collinear, non-finite points):
it returns a status and finite placeholder values. Arrays of the wrong shape are
programming errors and raise ``ValueError``.
"""

import enum

import numpy as np

# Relative singular-value threshold below which a point set has lost a dimension
# (collinear, coplanar) or a linear system has lost rank.
RANK_TOL = 1e-9


class EstimationStatus(enum.IntEnum):
    """What an estimator reports.

    OK: the estimate is valid. TOO_FEW_POINTS: fewer points than the method needs.
    DEGENERATE: the configuration leaves the estimate undetermined (collinear
    points, a plane seen edge-on, no parallax between the two views).
    AMBIGUOUS: more than one solution explains the data equally well; the
    result holds one of them and lists the others. NOT_CONVERGED: the solver found
    no solution that satisfies the data's constraints (e.g. points in front of the
    camera). NON_FINITE: the input holds NaN or inf. BEHIND: a triangulated point
    lies behind one of the cameras. PARALLEL: a point's two rays are parallel.
    """

    OK = 0
    TOO_FEW_POINTS = 1
    DEGENERATE = 2
    AMBIGUOUS = 3
    NOT_CONVERGED = 4
    NON_FINITE = 5
    BEHIND = 6
    PARALLEL = 7


def as_points(name, a, dim, n=None):
    """Returns ``a`` as a float (n, dim) array; raises ValueError on a wrong shape."""
    a = np.asarray(a, dtype=float)
    if a.ndim != 2 or a.shape[1] != dim:
        raise ValueError(f"{name} must have shape (n, {dim}), got {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} has {a.shape[0]} points, expected {n}")
    return a


def as_matrix(name, a, shape):
    """Returns ``a`` as a float array of ``shape``; raises ValueError otherwise."""
    a = np.asarray(a, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    return a


def spread(points):
    """Returns the singular values of the centred points, divided by the largest.

    (1, 0, …) means all points coincide or are collinear (for 2-D and 3-D sets);
    a last value of ≈ 0 for a 3-D set means the points are coplanar.
    """
    centred = points - points.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if sv.size == 0 or sv[0] <= 0.0:
        return np.zeros(points.shape[1])
    return sv / sv[0]


def homogeneous_rays(s):
    """Returns the (n, 3) rays (x, y, 1) of normalised image points (n, 2)."""
    return np.hstack([s, np.ones((s.shape[0], 1))])
