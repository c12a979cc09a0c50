"""The LQG law (34.5.1) on the free camera with noisy image points, judged on the
true (noise-free) image error: at the convergence time of the proportional law
with the same λ, it holds the true error at less than half of that law's, while
moving the camera less."""

import dataclasses

import numpy as np
import pytest

from drake_vs.diagrams.free_camera import build, load_scenario, simulate
from drake_vs.features.points import project_points
from drake_vs.loops.law_configs import Lqg, Proportional
from drake_vs.spatial import homogeneous, rotation_from_theta_u
from fixtures_paths import DIAGRAMS

TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]
POSE = ["X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]


def _metrics(scenario):
    """(trace, summary, steady true RMS over the last second [px], first time the
    true error is below 1 px [s], ∫‖v‖ dt)."""
    result = simulate(scenario)
    trace = result.trace
    true = trace["true_pixel_error_rms"]
    last = true[-int(round(1.0 / scenario.period)):]
    below = np.flatnonzero(true < 1.0)
    motion = np.sum(np.linalg.norm(trace[TWIST], axis=1)) * scenario.period
    return (trace, result.summary, float(np.sqrt(np.mean(last ** 2))),
            float(below[0] * scenario.period), float(motion))


@pytest.fixture(scope="module")
def runs():
    lqg = load_scenario(filename=DIAGRAMS / "free_camera_lqg.yaml")
    assert isinstance(lqg.law, Lqg) and lqg.feature_noise_px == 1.0
    return _metrics(lqg), _metrics(dataclasses.replace(lqg, law=Proportional()))


def test_lqg_halves_the_true_error_at_matched_convergence_time(runs):
    (_, summary, rms_lqg, t_lqg, motion_lqg), (_, _, rms_p, t_p, motion_p) = runs
    assert abs(t_lqg - t_p) <= 0.1 * t_p  # Matched: the 1 px time within 10 %.
    assert rms_lqg <= 0.5 * rms_p, (rms_lqg, rms_p)  # Measured 0.38.
    assert motion_lqg < motion_p  # It does not chase the noise.
    assert summary["gain_solves"] >= 1
    assert summary["final_true_pixel_error_rms"] < 0.1


def test_the_true_pixel_error_is_the_exact_projection_and_the_measured_is_noisy(runs):
    (trace, _, _, _, _), _ = runs
    scenario = load_scenario(filename=DIAGRAMS / "free_camera_lqg.yaml")
    built = build(scenario)
    camera, p_OP = built.camera, built.goal.p_OP
    pose = trace[POSE]
    X_CO = homogeneous(rotation_from_theta_u(pose[:, 3:]), pose[:, :3])
    s, _ = project_points(X_CO, p_OP)
    true = camera.normalized_to_pixel(s.reshape(len(trace), -1, 2))
    desired = camera.normalized_to_pixel(built.goal.s_star.reshape(-1, 2))
    rms = np.sqrt(np.mean(np.sum((true - desired) ** 2, axis=-1), axis=-1))
    np.testing.assert_allclose(trace["true_pixel_error_rms"], rms, rtol=1e-9, atol=1e-9)
    # The u, v columns are what the loop measured: the truth plus σ = 1 px.
    measured = np.stack([trace[[f"u{i}", f"v{i}"]] for i in range(4)], axis=1)
    noise = (measured - true).ravel()
    assert abs(np.std(noise) - 1.0) < 0.05 and abs(np.mean(noise)) < 0.05


@pytest.mark.parametrize("field, value, name", [
    ("law", Lqg(process_noise_ratio=0.0), "law.process_noise_ratio"),
    ("law", Lqg(measurement_noise_px=-1.0), "law.measurement_noise_px"),
    ("law", Lqg(state_weight=0.0), "law.state_weight"),
    ("feature_noise_px", -0.5, "feature_noise_px"),
])
def test_bad_lqg_settings_are_refused_by_name(field, value, name):
    scenario = dataclasses.replace(load_scenario(filename=DIAGRAMS / "free_camera_lqg.yaml"),
                                   **{field: value})
    with pytest.raises(ValueError, match=rf"^{name}: "):
        build(scenario)


def test_lqg_refuses_a_scheme_with_a_law_of_its_own():
    scenario = load_scenario(filename=DIAGRAMS / "free_camera_partitioned.yaml")
    with pytest.raises(ValueError, match="^law: !Lqg needs the scheme's L̂"):
        build(dataclasses.replace(scenario, law=Lqg()))
