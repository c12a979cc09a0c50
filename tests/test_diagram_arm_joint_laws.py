"""The eye-in-hand arm's two joint-space routes (34.9): the law's twist through
J⁺ (34.35) and the direct law q̇ = −λ Ĵ_s⁺ e (34.38), with the camera's mount
true, calibrated from rendered poses (calibrateHandEye) or coarse, and the
joint-space margins of 34.39/34.40 along the run."""

import numpy as np
import pytest

from drake_vs.diagrams import arm_ibvs
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u, se3_log
from fixtures_paths import DIAGRAMS

DEMO = (DIAGRAMS / "arm_ibvs.yaml").read_text().replace("dynamics: dynamic",
                                                        "dynamics: kinematic")
COARSE = "{error: {translation: [0.05, 0, 0], rotation: !Rpy {deg: [0, 0, 10]}}}"
Q = [f"q{i}" for i in range(1, 7)]


def _run(joint_law, camera_mount="{}", text=DEMO):
    scenario = arm_ibvs.load_scenario(
        data=text + f"joint_law: {joint_law}\ncamera_mount: {camera_mount}\n")
    return arm_ibvs.simulate(scenario)


def test_with_more_features_than_joints_the_two_routes_are_one_law():
    # k = 8 ≥ n = 6, J invertible, L̂ of full column rank: (L̂ J)⁺ = J⁻¹ L̂⁺.
    twist, direct = _run("twist"), _run("direct")
    assert twist.summary["status"] == direct.summary["status"] == "converged"
    np.testing.assert_allclose(direct.trace[Q], twist.trace[Q], atol=1e-9)
    # With the exact mount and L̂ = L_e both margins are 1 all along.
    np.testing.assert_allclose(direct.trace["joint_margin_sym"], 1.0, atol=1e-9)
    np.testing.assert_allclose(direct.trace["joint_margin_eig"], 1.0, atol=1e-9)


@pytest.mark.parametrize("camera_mount", ["{source: calibrated}", COARSE])
def test_a_calibrated_or_coarse_mount_still_converges(camera_mount):
    result = _run("direct", camera_mount)
    summary, trace = result.summary, result.trace
    assert summary["status"] == "converged"
    assert summary["final_pixel_error_rms"] < 0.3
    assert summary["final_pose_error_mm"] < 1.0 and summary["final_pose_error_deg"] < 0.1
    if camera_mount == COARSE:
        # The eigenvalues of Ĵ_s⁺ J_s are those of the mount's rotation error:
        # min Re λ = cos 10° (L̂ = L_e); the sufficient margin is lower.
        np.testing.assert_allclose(trace["joint_margin_eig"], np.cos(np.radians(10.0)),
                                   atol=1e-6)
        assert np.all(trace["joint_margin_sym"] < trace["joint_margin_eig"])
        assert summary["camera_mount_error_deg"] == pytest.approx(10.0, abs=1e-9)
    else:  # 12 rendered poses, ±10° a joint: a few mm, a few tenths of a degree.
        assert summary["camera_mount_error_mm"] < 5.0
        assert summary["camera_mount_error_deg"] < 0.5
        assert np.all(trace["joint_margin_eig"] > 0.99)


def test_a_mount_wrong_by_120_degrees_fails_with_a_status_and_its_margins():
    # Past 90° of rotation error the real parts turn negative: the loop drives the
    # features away and loses them, stopping with features_lost, not a crash.
    result = _run("direct", "{error: {rotation: !Rpy {deg: [0, 0, 120]}}}")
    summary, trace = result.summary, result.trace
    assert summary["status"] in ("features_lost", "diverged", "joint_limit")
    assert trace["joint_margin_eig"][0] == pytest.approx(np.cos(np.radians(120.0)),
                                                         abs=1e-6)
    assert np.all(np.isfinite(np.column_stack([trace[c] for c in Q])))


def _route(name, joint_law):
    text = (DIAGRAMS / name).read_text().replace("joint_law: direct",
                                                 f"joint_law: {joint_law}")
    scenario = arm_ibvs.load_scenario(data=text)
    return scenario, arm_ibvs.simulate(scenario)


def _first_step(trace, period):
    """(‖q̇‖, ‖v_c‖) over the first period, from the trace's q and X_CO (the
    camera's twist in its own frame, log of the relative pose / period)."""
    qdot = (trace[Q][1] - trace[Q][0]) / period
    poses = []
    for row in (0, 1):
        X_CO = homogeneous(rotation_from_theta_u(
            [trace[f"X_CO_tu{c}"][row] for c in "xyz"]),
            [trace[f"X_CO_{c}"][row] for c in "xyz"])
        poses.append(inverse_pose(X_CO))  # X_OC
    v_c = se3_log(inverse_pose(poses[0]) @ poses[1]) / period
    return np.linalg.norm(qdot), np.linalg.norm(v_c)


def test_with_fewer_features_than_joints_each_route_minimises_its_own_norm():
    # From the same state, both routes give ė = −λe (J invertible); the twist
    # route's v_c = −λ L̂⁺ e is the least ‖v_c‖ that does, the direct law's
    # q̇ = −λ (L̂ J)⁺ e the least ‖q̇‖.
    runs = {law: _route("arm_centroid.yaml", law) for law in ("twist", "direct")}
    steps = {law: _first_step(result.trace, scenario.period)
             for law, (scenario, result) in runs.items()}
    assert steps["direct"][0] < steps["twist"][0]
    assert steps["twist"][1] < steps["direct"][1]
    for _, result in runs.values():
        assert result.summary["status"] == "converged"


def test_near_a_singular_J_the_twist_route_saturates_and_the_direct_law_does_not():
    runs = {law: _route("arm_centroid_near_singular.yaml", law)[1]
            for law in ("twist", "direct")}
    twist, direct = runs["twist"].trace, runs["direct"].trace
    assert twist["command_scale"].min() < 0.5  # Clipped to the joints' speeds.
    np.testing.assert_array_equal(direct["command_scale"], 1.0)
    dq = {law: np.linalg.norm(np.diff(runs[law].trace[Q], axis=0), axis=1)
          for law in runs}
    assert dq["twist"].max() > 10 * dq["direct"].max()
    assert dq["twist"].sum() > 10 * dq["direct"].sum()  # The joints' path length.
