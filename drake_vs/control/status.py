"""The servo controller's status codes."""

import enum


class ServoStatus(enum.IntEnum):
    """What the controller reports on its ``status`` port, one code per step.

    OK: servoing. CONVERGED: ‖e‖ is below the convergence threshold (the command is
    still output). FEATURES_LOST: a feature is not visible or not finite; the
    command is zero. SINGULAR: L̂ has lost rank; the command is the pseudo-inverse's
    minimum-norm one, or zero if that is not finite.
    """

    OK = 0
    CONVERGED = 1
    FEATURES_LOST = 2
    SINGULAR = 3
