"""Layer-5 tests of the gaze-control loop on the pan-tilt head (diagrams/pan_tilt.py,
Handbook ch. 34, Fig. 34.16): the rendered head centres a fixed target where the
geometry says it looks at it, keeps a moving one centred (the tracking laws'
∂ê/∂t cancels the lag e = b/λ that no compensation leaves, 34.32), stops at a
joint limit it cannot pass with finite commands, and refuses bad scenarios
naming the field. Every pan_tilt_*.yaml shipped is run here."""

import math

import numpy as np
import pytest

from drake_vs.diagrams import pan_tilt as dut
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN
from drake_vs.scenes.pan_tilt import PAN_TILT_POSITION_UPPER
from fixtures_paths import DIAGRAMS

CONSTANT_VELOCITY = DIAGRAMS / "pan_tilt_constant_velocity.yaml"
SINUSOID = DIAGRAMS / "pan_tilt_sinusoid.yaml"
OUT_OF_RANGE = DIAGRAMS / "pan_tilt_out_of_range.yaml"
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _with_tracking(path, tracking):
    """The shipped scenario at ``path`` with its ``tracking:`` line replaced."""
    lines = [line for line in path.read_text().splitlines()
             if not line.startswith("tracking:")]
    return dut.load_scenario(data="\n".join(lines + [f"tracking: {tracking}"]))


@pytest.fixture(scope="module")
def fixed_run():
    scenario = dut.load_scenario(data="diagram: pan_tilt\n")
    built = dut.build(scenario)
    return scenario, built, dut.simulate(scenario, built=built)


def test_fixed_target_is_centred_where_the_head_looks_at_it(fixed_run):
    scenario, built, result = fixed_run
    summary = result.summary
    assert summary["status"] == "converged", summary["message"]
    assert summary["final_pixel_error_rms"] < 1.0
    # The optical axis passes through the tilt axis (0, 0, 1.2) (the camera sits
    # on it, 5 cm ahead): centred, it points from there at the plate's centre.
    d = built.setup.X_WO.translation() - [0.0, 0.0, 1.2]
    expected = [math.atan2(d[1], d[0]), math.atan2(d[2], math.hypot(d[0], d[1]))]
    # ‖e‖ < stop_error = 1e-3 (normalised) leaves ≲ 1e-3 rad of gaze error.
    np.testing.assert_allclose(summary["q_final"], expected, atol=3e-3)
    # The e = s − s* of the direct law decays as exp(−λt) (λ = 2 s⁻¹): halved
    # every ln 2/λ = 0.35 s, so from 42 px below 1 px in ~1.9–2.6 s.
    assert 1.5 < summary["final_time"] < 3.0


def test_runner_sees_the_centroid_against_the_image_centre(fixed_run):
    """The documented choice: image_points/depths are the disks' centroid and
    mean depth, s* = (0, 0), so pixel_error_rms = f ‖(x̄, ȳ)‖."""
    _, built, result = fixed_run
    diagram = built.diagram
    assert diagram.GetOutputPort("image_points").size() == 2
    assert diagram.GetOutputPort("depths").size() == 1
    np.testing.assert_array_equal(built.goal.s_star, [0.0, 0.0])
    trace = result.trace
    camera = built.camera
    assert camera.focal_x == pytest.approx(camera.focal_y)
    np.testing.assert_allclose(
        trace["pixel_error_rms"], camera.focal_x * np.hypot(trace["s0"], trace["s1"]),
        rtol=1e-9, atol=1e-9)
    # The centroid's depth is that of the plate's centre, ~2 m.
    assert 1.9 < trace["Z0"][0] < 2.1


def test_twist_joint_law_also_centres_the_target():
    scenario = dut.load_scenario(data="diagram: pan_tilt\njoint_law: twist\n")
    summary = dut.simulate(scenario).summary
    assert summary["status"] == "converged", summary["message"]
    assert summary["final_pixel_error_rms"] < 1.0


@pytest.fixture(scope="module")
def constant_velocity_runs():
    runs = {"none": dut.simulate(dut.load_scenario(filename=CONSTANT_VELOCITY))}
    for tracking in ("!Integral {gain: 0.02}", "!FiniteDifference {}", "!Kalman {}",
                     "!KnownTwist {}"):
        scenario = _with_tracking(CONSTANT_VELOCITY, tracking)
        runs[scenario.tracking.name] = dut.simulate(scenario)
    return runs


def test_no_compensation_lags_by_the_rate_over_the_gain(constant_velocity_runs):
    """The uncompensated lag is e = b/λ (34.32): the plate's bearing turns at
    about v/d = 0.15/2 rad/s, so ‖e‖ ≈ 0.0375 and f‖e‖ ≈ 10.9 px (f = 290 px);
    measured 10.4 px (the bearing rate falls off the axis)."""
    run = constant_velocity_runs["none"]
    assert run.summary["status"] == "tracking" and run.summary["lost_samples"] == 0
    f = 120.0 / math.tan(math.radians(22.5))
    expected = f * (0.15 / 2.0) / 2.0
    assert 0.8 * expected < run.summary["steady_pixel_error_rms"] < 1.2 * expected


@pytest.mark.parametrize("law, ratio", [("integral", 0.5), ("finite_difference", 0.05),
                                        ("kalman", 0.05), ("known", 0.05)])
def test_tracking_laws_cancel_the_lag(constant_velocity_runs, law, ratio):
    """Measured (px): none 10.4, integral 3.1 (µ = 0.02 still converging), finite
    difference 0.045, Kalman 0.041, known 0.054. The bounds are the property
    with a margin of ~2× for the integral and ~10× for the others: a feed-forward
    of the right ∂e/∂t leaves only the detector's sub-pixel noise."""
    run = constant_velocity_runs[law]
    summary = run.summary
    assert summary["status"] == "tracking", summary["message"]
    assert summary["lost_samples"] == 0
    none = constant_velocity_runs["none"].summary["steady_pixel_error_rms"]
    assert summary["steady_pixel_error_rms"] < ratio * none
    # The target ends ~0.7 m to the right at 2 m: the head panned about −19°.
    assert -0.36 < summary["q_final"][0] < -0.30


def test_sinusoid_is_followed_by_the_feed_forward():
    """The shipped sinusoid (Kalman) against no compensation: measured 2.3 px
    and 28.9 px; an accelerating image leaves the filter a small lag only."""
    kalman = dut.simulate(dut.load_scenario(filename=SINUSOID)).summary
    none = dut.simulate(_with_tracking(SINUSOID, "!NoCompensation {}")).summary
    assert kalman["status"] == none["status"] == "tracking"
    assert none["steady_pixel_error_rms"] > 10.0
    assert kalman["steady_pixel_error_rms"] < 0.2 * none["steady_pixel_error_rms"]


def test_target_beyond_the_tilt_range_ends_at_the_joint_limit():
    scenario = dut.load_scenario(filename=OUT_OF_RANGE)
    result = dut.simulate(scenario)
    summary, trace = result.summary, result.trace
    assert summary["status"] in ("joint_limit", "features_lost"), summary
    assert summary["final_time"] < scenario.duration
    assert np.all(np.isfinite(trace[TWIST])) and np.all(np.isfinite(trace[["q1", "q2"]]))
    tilt_upper = PAN_TILT_POSITION_UPPER[1] - POSITION_LIMIT_MARGIN
    assert np.all(trace["q2"] <= tilt_upper + 1e-9)
    # The tilt got to within a degree of its limit, and the mapper said so.
    assert trace["q2"][-1] > tilt_upper - math.radians(1.0)
    if summary["status"] == "joint_limit":
        assert trace["limited_joint"][-1] == 2 and "q2" in summary["message"]


@pytest.mark.parametrize("text, field", [
    ("q_initial: [0.0, 0.6]", "q_initial[1]"),
    ("q_initial: [3.1, 0.0]", "q_initial[0]"),
    ("q_initial: [0.0]", "q_initial"),
    ("q_initial: [0.0, 0.0, 0.0]", "q_initial"),
    ("image_size: [320]", "image_size"),
    ("image_size: [4, 240]", "image_size"),
    ("fov_y_deg: 0.5", "fov_y_deg"),
    ("scheme: !Nope {}", "scheme"),
    ("scheme: !Partitioned {}", "joint_law"),
    ("joint_law: estimated", "joint_law"),
    ("joint_law: twist\nlaw: !Lqg {}", "law"),
    ("gain: 50.0", "gain"),
    ("position_limit_time_constant: 0.01", "position_limit_time_constant"),
    ("X_WO: {translation: [-2.0, 0.0, 1.2], rotation: !Rpy {deg: [90, 0, -90]}}",
     "X_WO"),
    ("X_WO: {translation: [2.05, 1.5, 1.2], rotation: !Rpy {deg: [90, 0, -90]}}",
     "X_WO"),
    ("X_WO: {translation: [2.05, 0.0, 1.2], rotation: !Rpy {deg: [90, 0, 90]}}",
     "X_WO"),
    ("target: !ConstantVelocity {twist: [0.1, 0, 0, 0, 0, 0]}", "duration"),
    ("diagram: arm_ibvs", "diagram"),
])
def test_bad_scenarios_are_refused_naming_the_field(text, field):
    lines = ["diagram: pan_tilt"] if not text.startswith("diagram:") else []
    with pytest.raises(ValueError, match=r"^(scenario: )?" + field.replace("[", r"\[")
                       .replace("]", r"\]")) as info:
        dut.resolve(dut.load_scenario(data="\n".join(lines + [text])))
    assert "\n" not in str(info.value)


def test_centroid_scheme_on_the_free_camera_is_minimum_norm():
    """The same !Centroid scheme on 6 dof: the first twist is −λ L̂⁺ e with L̂ the
    points' mean L (34.12) at their true depths, in L̂'s row space (the
    minimum-norm twist), and the centroid converges to s*'s."""
    from drake_vs.diagrams import free_camera
    from drake_vs.features.centroid import centroid_feature, centroid_interaction_matrix
    from drake_vs.features.points import project_points

    text = (DIAGRAMS / "free_camera_tutorial.yaml").read_text().splitlines()
    scenario = free_camera.load_scenario(data="\n".join(
        [line for line in text if not line.startswith(("scheme:", "max_steps:"))]
        + ["scheme: !Centroid {}", "max_steps: 400"]))
    built = free_camera.build(scenario)
    result = free_camera.simulate(scenario, built=built)
    trace = result.trace
    setup = built.setup
    s, Z = project_points(setup.X_CO_initial.GetAsMatrix4(), setup.p_OP)
    s_star, _ = project_points(setup.X_CdO.GetAsMatrix4(), setup.p_OP)
    L = centroid_interaction_matrix(s, Z)
    e = centroid_feature(s) - centroid_feature(s_star)
    v = np.array([trace[name][0] for name in TWIST])
    np.testing.assert_allclose(v, -scenario.gain * np.linalg.pinv(L) @ e, atol=1e-12)
    np.testing.assert_allclose(L.T @ np.linalg.lstsq(L.T, v, rcond=None)[0], v,
                               atol=1e-12)
    assert result.summary["status"] in ("converged", "max_steps")
    assert trace["e_norm"][-1] < 1e-3 * trace["e_norm"][0]


def test_centroid_features_mark_a_lost_point():
    from drake_vs.loops.image_feature_schemes import centroid_features_from_points

    s = np.array([0.1, 0.0, -0.1, 0.2])
    s_star = np.array([0.05, 0.05, -0.05, -0.05])
    fs = centroid_features_from_points(s, [2.0, 2.0], s_star, [1.0, 1.0])
    np.testing.assert_allclose(fs.s, [0.0, 0.1])
    np.testing.assert_allclose(fs.s_star, [0.0, 0.0])
    desired = centroid_features_from_points(s, [2.0, 2.0], s_star, [1.0, 1.0],
                                            depth="desired")
    np.testing.assert_allclose(desired.L[:, :3], 2.0 * fs.L[:, :3])  # 1/Z* = 2/Z
    lost = centroid_features_from_points(s, [2.0, 0.0], s_star, [1.0, 1.0])
    assert np.all(np.isnan(lost.s)) and np.array_equal(lost.L, np.zeros((2, 6)))
