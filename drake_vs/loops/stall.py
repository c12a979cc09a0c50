"""When a run has stopped making progress: the window test on ‖e‖ that the
``joint_limit`` status uses (and the ``local_minimum`` status is to reuse), and
the joint-limit stop's settings."""

import dataclasses
import math

import numpy as np

from drake_vs.checks import check_integer, check_positive

__all__ = ["JointLimitStop", "error_stalled"]


def error_stalled(e_norms, window_steps, min_decrease):
    """Whether ‖e‖ fell by less than the fraction ``min_decrease`` over the last
    ``window_steps`` samples: ‖e_k‖ > (1 − min_decrease) ‖e_{k−W}‖.

    A loop converging exponentially at the rate λ (34.4: ė = −λe) falls by
    1 − exp(−λ W T) over W samples of period T, so a window test with a
    ``min_decrease`` far below that says the loop has stopped converging, not
    that it converges slowly. False while fewer than W + 1 samples exist, and
    for a non-finite ‖e‖ (another status says what happened then).

    Args:
        e_norms: (k + 1,) ‖e‖ of the samples so far, oldest first.
        window_steps: W ≥ 1.
        min_decrease: the fraction in (0, 1).
    """
    e_norms = np.asarray(e_norms, dtype=float)
    if len(e_norms) <= window_steps:
        return False
    now, before = e_norms[-1], e_norms[-1 - window_steps]
    if not (math.isfinite(now) and math.isfinite(before)):
        return False
    return bool(now > (1.0 - min_decrease) * before)


@dataclasses.dataclass
class JointLimitStop:
    """When an arm run ends with ``joint_limit``: at a sample where a joint is
    within ``margin_deg`` of its limit and the command into that limit was
    clipped, while ‖e‖ fell by less than ``min_decrease`` (a fraction) over the
    last ``window_steps`` samples.

    The defaults: 1° is about twice the 0.01 rad by which the command stops short
    of a hard limit (``POSITION_LIMIT_MARGIN``), so a joint held there counts as
    at its limit; 10 samples are 0.33 s at 30 Hz, several position-limit time
    constants (0.1 s), enough for the arm to come to rest against the limit; a
    loop converging at λ = 3 s⁻¹ falls by 63 % over that window, so less than
    1 % means it no longer converges.
    """

    margin_deg: float = 1.0
    window_steps: int = 10
    min_decrease: float = 0.01

    def Validate(self, prefix="joint_limit"):
        check_positive(f"{prefix}.margin_deg", self.margin_deg)
        check_integer(f"{prefix}.window_steps", self.window_steps, minimum=1)
        if not (check_positive(f"{prefix}.min_decrease", self.min_decrease) < 1.0):
            raise ValueError(f"{prefix}.min_decrease: must be in (0, 1), got "
                             f"{self.min_decrease!r}")
