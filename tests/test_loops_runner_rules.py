"""The runner's end-of-run rules on a diagram of constant outputs, whose every
sample is known: a lost feature's ‖e‖ is unknown (NaN, not 0) and the message
names it, a twist too large to execute diverges, a joint held at its limit with a
stalled ‖e‖ ends with ``joint_limit`` after exactly the window, a stalled ‖e‖
with ‖v‖/(λ‖e‖) below the threshold ends with ``local_minimum``, and the
wall-clock limit ends a run with ``max_wall_time``."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

from drake_vs.camera_model import PinholeCamera
from drake_vs.control.status import ServoStatus
from drake_vs.loops import RunStatus, run_servo_loop
from drake_vs.loops.stall import JointLimitStop, LocalMinimumStop

S_STAR = np.array([0.1, 0.1, -0.1, 0.1, -0.1, -0.1, 0.1, -0.1])
CAMERA = PinholeCamera(width=320, height=240, focal_x=300.0, focal_y=300.0,
                       center_x=160.0, center_y=120.0)


def _constant_loop(*, s, status=ServoStatus.OK, twist=np.zeros(6), visibility=None,
                   limited_joint=None, gain=None):
    """A 'loop' whose outputs are constants: e = s − s* (NaN entries zeroed, as
    the law does), Z = 0.5 m, X_CO the identity."""
    builder = DiagramBuilder()
    e = np.where(np.isfinite(s), s - S_STAR, 0.0)
    vectors = {"camera_twist": twist, "status": [float(status)], "error": e,
               "features": s, "image_points": np.where(np.isfinite(s), s, 0.0),
               "depths": np.full(4, 0.5)}
    if visibility is not None:
        vectors["visibility"] = visibility
    if limited_joint is not None:
        vectors["limited_joint"] = [float(limited_joint)]
        vectors["command_scale"] = [0.0]
    if gain is not None:
        vectors["gain"] = [gain]
    for name, value in vectors.items():
        source = builder.AddNamedSystem(name, ConstantVectorSource(np.asarray(value)))
        builder.ExportOutput(source.get_output_port(), name)
    pose = builder.AddNamedSystem("X_CO", ConstantValueSource(
        AbstractValue.Make(RigidTransform())))
    builder.ExportOutput(pose.get_output_port(), "X_CO")
    return builder.Build()


def _run(diagram, **kwargs):
    options = dict(period=0.04, max_steps=50, camera=CAMERA, depth_limit=10.0,
                   desired_pixels=CAMERA.normalized_to_pixel(S_STAR.reshape(-1, 2)))
    options.update(kwargs)
    return run_servo_loop(diagram, **options)


def test_a_non_finite_feature_makes_the_error_unknown_and_is_named():
    s = S_STAR + 0.05
    s[5] = np.nan  # Point 2's y.
    run = _run(_constant_loop(s=s, status=ServoStatus.FEATURES_LOST,
                              visibility=[1.0, 1.0, 1.0, 1.0]))
    assert run.status == RunStatus.FEATURES_LOST and len(run.trace) == 1
    assert math.isnan(run.trace["e_norm"][0])  # Not the 0 of the zeroed entries.
    assert run.message == "features lost at t = 0.000 s: features [5] not finite"


def test_points_out_of_view_are_named_and_their_error_is_known():
    s = S_STAR + 0.05
    run = _run(_constant_loop(s=s, status=ServoStatus.FEATURES_LOST,
                              visibility=[1.0, 0.0, 1.0, 0.0]))
    assert run.status == RunStatus.FEATURES_LOST
    np.testing.assert_allclose(run.trace["e_norm"][0], np.sqrt(8) * 0.05, rtol=1e-12)
    assert run.message == "features lost at t = 0.000 s: target points [1, 3] not visible"


def test_a_twist_too_large_to_execute_diverges():
    run = _run(_constant_loop(s=S_STAR + 0.05, twist=np.full(6, 7e284)))
    assert run.status == RunStatus.DIVERGED and len(run.trace) == 1
    assert run.message.startswith("the law's twist is too large to execute")


@pytest.mark.parametrize("window", [1, 5, 10])
def test_a_blocked_joint_with_a_stalled_error_ends_after_the_window(window):
    stop = JointLimitStop(window_steps=window)
    run = _run(_constant_loop(s=S_STAR + 0.05, limited_joint=5), joint_limit=stop)
    # ‖e‖ is constant: stalled as soon as W + 1 samples exist.
    assert run.status == RunStatus.JOINT_LIMIT and len(run.trace) == window + 1
    assert run.message.startswith("q5 held at its limit from t = ")
    assert run.trace["limited_joint"][-1] == 5 and run.trace["command_scale"][-1] == 0


def test_no_blocked_joint_or_no_stop_means_no_joint_limit():
    stop = JointLimitStop()
    assert _run(_constant_loop(s=S_STAR + 0.05, limited_joint=0),
                joint_limit=stop).status == RunStatus.MAX_STEPS
    assert _run(_constant_loop(s=S_STAR + 0.05, limited_joint=5),
                joint_limit=None).status == RunStatus.MAX_STEPS


def test_the_wall_clock_limit_ends_the_run_with_its_own_status():
    run = _run(_constant_loop(s=S_STAR + 0.05), max_steps=10**6, max_wall_s=0.2)
    assert run.status == RunStatus.MAX_WALL_TIME
    assert run.message == "the wall-clock limit max_wall_s = 0.2 s"
    assert 1 <= len(run.trace) < 10**6


@pytest.mark.parametrize("window", [1, 5, 20])
def test_a_stalled_error_with_a_vanishing_twist_ends_at_a_local_minimum(window):
    # ‖e‖ = √8 · 0.05 constant, ‖v‖ = 1e-5, λ = 0.5: ‖v‖/(λ‖e‖) = 1.4e-4 < 1e-3.
    stop = LocalMinimumStop(window_steps=window)
    twist = np.array([1e-5, 0, 0, 0, 0, 0])
    run = _run(_constant_loop(s=S_STAR + 0.05, twist=twist, gain=0.5),
               local_minimum=stop, stop_error=1e-6)
    assert run.status == RunStatus.LOCAL_MINIMUM and len(run.trace) == window + 1
    assert run.message.startswith("‖e‖ = 0.141 stalled from t = ")


@pytest.mark.parametrize("twist_x, gain, stop_error, expected", [
    (1e-3, 0.5, 1e-6, RunStatus.MAX_STEPS),  # Ratio 1.4e-2: a slow descent, not zero.
    (1e-5, 0.5, 1.0, RunStatus.MAX_STEPS),  # ‖e‖ below the stop threshold.
    (1e-5, None, 1e-6, RunStatus.MAX_STEPS),  # No gain output: no λ, no test.
    (0.0, 0.5, 1e-6, RunStatus.LOCAL_MINIMUM),
])
def test_the_local_minimum_needs_all_three_conditions(twist_x, gain, stop_error,
                                                      expected):
    run = _run(_constant_loop(s=S_STAR + 0.05, twist=np.array([twist_x, 0, 0, 0, 0, 0]),
                              gain=gain),
               local_minimum=LocalMinimumStop(window_steps=5), stop_error=stop_error)
    assert run.status == expected


def test_a_tracking_run_or_a_disabled_stop_never_ends_at_a_local_minimum():
    loop = _constant_loop(s=S_STAR + 0.05, twist=np.zeros(6), gain=0.5)
    off = LocalMinimumStop(window_steps=5, max_descent_ratio=0.0)
    assert _run(loop, local_minimum=off).status == RunStatus.MAX_STEPS
    assert _run(loop, local_minimum=LocalMinimumStop(window_steps=5),
                tracking=True).status == RunStatus.TRACKING


def test_a_run_riding_through_lost_samples_ends_when_they_stay_lost():
    # Every sample lost: the run goes on for max_lost_steps samples in a row,
    # then ends features_lost at the next one.
    loop = _constant_loop(s=S_STAR + 0.05, status=ServoStatus.FEATURES_LOST,
                          visibility=[1.0, 0.0, 1.0, 1.0])
    run = _run(loop, ride_through_lost=True, max_lost_steps=7)
    assert run.status == RunStatus.FEATURES_LOST and len(run.trace) == 8
    assert run.message == "features lost at t = 0.280 s: target points [1] not visible"
    # Fewer samples than that: the run ends max_steps, not features_lost.
    run = _run(loop, ride_through_lost=True, max_lost_steps=7, max_steps=5)
    assert run.status == RunStatus.MAX_STEPS and len(run.trace) == 5
    assert _run(loop).status == RunStatus.FEATURES_LOST and len(_run(loop).trace) == 1
