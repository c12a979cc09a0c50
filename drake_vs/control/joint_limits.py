"""Joint position limits as velocity bounds: the arm may approach a limit but not
cross it (layer 2, plain numpy)."""

import numpy as np

from drake_vs.checks import check_positive


def position_limited_velocity_bounds(q, q_lower, q_upper, v_lower, v_upper,
                                     time_constant):
    """Velocity bounds that keep q inside [q_lower, q_upper].

    Joint i may move toward a limit at most at (distance to it) / τ:

        max(v_lower_i, (q_lower_i − q_i)/τ) ≤ q̇_i ≤ min(v_upper_i, (q_upper_i − q_i)/τ)

    Under q̇ within these bounds, q approaches a limit no faster than
    exp(−t/τ) (and an explicit Euler step h ≤ τ never crosses it), so a limit is
    never exceeded, whatever the task asks. Combined with
    ``scale_to_velocity_limits`` (uniform scaling) the whole command slows down
    as the first joint nears its limit and stops there, keeping its direction.
    A joint already outside its range may only move back toward it.

    Args:
        q: (n,) joint positions.
        q_lower, q_upper: (n,) position limits (±inf for none).
        v_lower, v_upper: (n,) velocity limits with v_lower ≤ 0 ≤ v_upper.
        time_constant: τ > 0 [s].

    Returns:
        (lower, upper): (n,) bounds with lower ≤ 0 ≤ upper.

    Raises:
        ValueError: if τ is not positive and finite.
    """
    time_constant = check_positive("time_constant", time_constant)
    q = np.asarray(q, dtype=float)
    with np.errstate(invalid="ignore"):  # inf − inf for an unbounded joint at inf.
        to_upper = np.nan_to_num((np.asarray(q_upper, float) - q) / time_constant,
                                 nan=np.inf)
        to_lower = np.nan_to_num((np.asarray(q_lower, float) - q) / time_constant,
                                 nan=-np.inf)
    upper = np.minimum(np.asarray(v_upper, float), np.maximum(to_upper, 0.0))
    lower = np.maximum(np.asarray(v_lower, float), np.minimum(to_lower, 0.0))
    return lower, upper


def blocked_joints(q, q_lower, q_upper, requested, lower, upper, margin):
    """The joints held at a position limit: within ``margin`` of it, with a
    requested q̇ into it beyond its bound (``position_limited_velocity_bounds``).

    Args:
        q: (n,) joint positions; q_lower, q_upper: (n,) their limits.
        requested: (n,) the q̇ the task asks for.
        lower, upper: (n,) the bounds on q̇.
        margin: how close [rad] to a limit counts.

    Returns:
        The indices of those joints, ascending (a non-finite request blocks none).
    """
    q = np.asarray(q, dtype=float)
    requested = np.asarray(requested, dtype=float)
    with np.errstate(invalid="ignore"):  # inf − inf for an unbounded joint.
        into_upper = (requested > upper) & (np.asarray(q_upper, float) - q <= margin)
        into_lower = (requested < lower) & (q - np.asarray(q_lower, float) <= margin)
    return np.flatnonzero(into_upper | into_lower)
