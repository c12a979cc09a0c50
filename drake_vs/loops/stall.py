"""When a run has stopped making progress: the window test on ‖e‖ that the
``joint_limit`` and ``local_minimum`` statuses share, and the settings of those
two stops."""

import dataclasses
import math

import numpy as np

from drake_vs.checks import check_integer, check_positive

__all__ = ["JointLimitStop", "LocalMinimumStop", "at_local_minimum", "error_stalled"]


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


@dataclasses.dataclass
class LocalMinimumStop:
    """When a run ends with ``local_minimum`` (34.2.4, Fig. 34.6): e ≠ 0 with
    L̂⁺e = 0, where v = −λ L̂⁺ e vanishes although the goal is not reached.

    At a sample where ‖e‖ is above the stop threshold, fell by less than
    ``min_decrease`` (a fraction) over the last ``window_steps`` samples, and the
    descent ratio ‖L̂⁺e‖ / ‖e‖ = ‖v‖ / (λ ‖e‖) is below ``max_descent_ratio``.
    The ratio is what separates a local minimum from a slow convergence: along
    ė = −λ L L̂⁺ e the ratio is at least 1/σ_max(L̂) (e in the range of L̂), which
    is of order the depth Z, not zero; at a local minimum e lies in ker L̂ᵀ and the
    ratio falls to 0. ``max_descent_ratio`` = 0 turns the stop off.

    The defaults: 50 samples are 2 s at the free camera's 25 Hz, 1.7 s at the
    arm's 30 Hz, over which a loop converging at λ = 0.5 s⁻¹ falls by 63 %; less
    than 1 % is a stall. 1e-3 is far below 1/σ_max of the point schemes' L̂ at
    the depths the scenarios use (0.1–2 m: ratios ≥ 0.05), and far above what is
    left at a true minimum once ‖e‖ has settled (below 1e-6).
    """

    window_steps: int = 50
    min_decrease: float = 0.01
    max_descent_ratio: float = 1e-3

    def Validate(self, prefix="local_minimum"):
        check_integer(f"{prefix}.window_steps", self.window_steps, minimum=1)
        if not (check_positive(f"{prefix}.min_decrease", self.min_decrease) < 1.0):
            raise ValueError(f"{prefix}.min_decrease: must be in (0, 1), got "
                             f"{self.min_decrease!r}")
        if not (math.isfinite(self.max_descent_ratio) and self.max_descent_ratio >= 0.0):
            raise ValueError(f"{prefix}.max_descent_ratio: must be finite and ≥ 0, got "
                             f"{self.max_descent_ratio!r}")

    @property
    def enabled(self):
        return self.max_descent_ratio > 0.0


def at_local_minimum(e_now, e_before, twist_norm, gain, stop_error, stop):
    """The ``local_minimum`` test of LocalMinimumStop ``stop``, elementwise (floats
    or arrays of one value per run, as the batched engine calls it).

    Args:
        e_now: ‖e‖ at this sample.
        e_before: ‖e‖ ``stop.window_steps`` samples earlier (NaN when there are
            not that many samples yet: the test is then False).
        twist_norm: ‖v‖ of the law's command at this sample, v = −λ L̂⁺ e.
        gain: λ of that command (> 0).
        stop_error: the run's convergence threshold on ‖e‖.
        stop: a LocalMinimumStop.
    """
    e_now, e_before = np.asarray(e_now, dtype=float), np.asarray(e_before, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.asarray(twist_norm, dtype=float) / (np.asarray(gain, dtype=float) * e_now)
        result = ((e_now >= stop_error) & (e_now > (1.0 - stop.min_decrease) * e_before)
                  & (ratio < stop.max_descent_ratio))
    return bool(result) if result.ndim == 0 else result
