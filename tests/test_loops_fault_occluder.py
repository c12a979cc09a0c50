"""The static partial occluder of ArmFaults (``occluded_disk``,
``occluded_fraction``) in the rendered arm loop: the box hides the fraction asked
for (ray casting from the goal's camera centre), the detected centroid moves to
the visible part as the closed-form centroid of the visible disk predicts, and
the loop ends at a biased pose with its true error."""

import functools
import math

import numpy as np
import pytest

from drake_vs.control.status import ServoStatus
from drake_vs.diagrams import arm_ibvs
from drake_vs.scenes.arm import TARGET_DISK_RADIUS, TARGET_POINTS_O
from drake_vs.scenes.moving_target import partial_occluder_box
from fixtures_faults import check_summary_pose_error, fault_run, fault_scenario


def _hidden_fraction(X_OB, size, p_OD, p_OC, count=120):
    """The fraction of a grid over the disk whose rays to the camera centre cross
    the box (slab test in the box's frame)."""
    u = np.linspace(-1, 1, count)
    grid = np.array([(a, b) for a in u for b in u if a * a + b * b <= 1.0])
    points = np.column_stack([p_OD[:2] + TARGET_DISK_RADIUS * grid,
                              np.zeros(len(grid))])
    X_BO = X_OB.inverse()
    start = points @ X_BO.rotation().matrix().T + X_BO.translation()
    end = X_BO.multiply(np.asarray(p_OC, dtype=float))
    half = 0.5 * np.asarray(size)
    hidden = 0
    for a in start:
        d = end - a
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = (-half - a) / d, (half - a) / d
        lo = np.nanmax(np.where(d == 0, -np.inf, np.minimum(t0, t1)))
        hi = np.nanmin(np.where(d == 0, np.inf, np.maximum(t0, t1)))
        inside = np.all(np.abs(a[d == 0]) <= half[d == 0])
        hidden += inside and max(lo, 0.0) <= min(hi, 1.0)
    return hidden / len(start)


@pytest.mark.parametrize("disk, fraction", [(0, 0.1), (1, 0.3), (2, 0.55), (3, 0.8)])
def test_the_occluder_hides_the_fraction_seen_from_the_goal(disk, fraction):
    X_CdO = fault_scenario().X_CO_desired.GetDeterministicValue()
    p_OC = X_CdO.inverse().translation()
    X_OB, size = partial_occluder_box(p_OD=TARGET_POINTS_O[disk], radius=TARGET_DISK_RADIUS,
                                      fraction=fraction, p_OC=p_OC, standoff=0.05)
    assert _hidden_fraction(X_OB, size, TARGET_POINTS_O[disk], p_OC) == pytest.approx(
        fraction, abs=0.02)  # The grid's resolution and the box's 2 mm thickness.
    for other in set(range(4)) - {disk}:  # And nothing of the other disks.
        assert _hidden_fraction(X_OB, size, TARGET_POINTS_O[other], p_OC, 30) == 0.0


def _segment_area(r, d):
    return r * r * math.acos(d / r) - d * math.sqrt(r * r - d * d)


def _visible_centroid_O(disk, fraction):
    """The centroid of the disk less its outer segment of area ``fraction`` · πr²,
    in O: by moments, the segment's (2/3)(r² − d²)^{3/2} about the centre,
    over the visible area, toward the plate's centre."""
    r = TARGET_DISK_RADIUS
    lo, hi = -r, r
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _segment_area(r, mid) > fraction * math.pi * r * r else (lo, mid)
    d = 0.5 * (lo + hi)
    outward = np.array([*TARGET_POINTS_O[disk][:2], 0.0])
    outward /= np.linalg.norm(outward)
    return TARGET_POINTS_O[disk] - outward * (2 / 3) * (r * r - d * d) ** 1.5 / (
        math.pi * r * r - _segment_area(r, d))


@functools.lru_cache(maxsize=None)
def _pixels_at_goal(**faults):
    """The detected pixels with the arm started at the taught goal's q."""
    scenario = fault_scenario(max_steps=1, **faults)
    scenario.q_initial = [float(v) for v in arm_ibvs.teach(scenario).q_desired]
    trace = arm_ibvs.simulate(scenario).trace
    return np.array([[trace[f"u{i}"][0], trace[f"v{i}"][0]] for i in range(4)])


@pytest.mark.parametrize("disk, fraction", [(0, 0.25), (2, 0.4), (3, 0.6)])
def test_the_occluded_centroid_moves_to_the_visible_part_as_its_area_predicts(disk,
                                                                             fraction):
    clear = _pixels_at_goal()
    occluded = _pixels_at_goal(occluded_disk=disk, occluded_fraction=fraction)
    camera = arm_ibvs.resolve(fault_scenario()).camera
    X_CdO = fault_scenario().X_CO_desired.GetDeterministicValue()

    def pixel(p_O):
        p = X_CdO.multiply(np.asarray(p_O, dtype=float))
        return np.array([camera.focal_x * p[0] / p[2] + camera.center_x,
                         camera.focal_y * p[1] / p[2] + camera.center_y])

    predicted = pixel(_visible_centroid_O(disk, fraction)) - pixel(TARGET_POINTS_O[disk])
    shift = occluded[disk] - clear[disk]
    # Pixels quantise the occluder's edge; its 2 mm thickness widens the shadow.
    assert np.linalg.norm(shift - predicted) < 0.1 * np.linalg.norm(predicted) + 0.3
    assert shift @ predicted > 0.95 * np.linalg.norm(shift) * np.linalg.norm(predicted)
    np.testing.assert_array_equal(np.delete(occluded, disk, 0), np.delete(clear, disk, 0))


def test_an_occluded_run_ends_at_a_biased_pose_with_its_true_error():
    scenario, result = fault_run(occluded_disk=0, occluded_fraction=0.3)
    # s* was taught unoccluded: one biased point of four is no pose's image, so
    # ‖e‖ stalls above stop_error (max_steps, or local_minimum where it applies).
    assert result.summary["status"] in ("max_steps", "local_minimum", "converged")
    check_summary_pose_error(scenario, result)
    _, nominal = fault_run()
    assert result.summary["final_pose_error_mm"] > nominal.summary["final_pose_error_mm"]
    assert not np.any(result.trace["status"] == ServoStatus.FEATURES_LOST)
