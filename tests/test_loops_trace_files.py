"""The run's files: every trace column means what the README says (checked against
the loop's own ports and an independent projection), the CSV round trip is exact,
and summary.json is strict JSON whatever the values."""

import json
import math

import numpy as np
import pytest

from drake_vs.diagrams.free_camera import build, load_scenario, simulate
from drake_vs.features.points import project_points
from drake_vs.loops import scheme_configs, trace_columns
from drake_vs.reporting.trace import Trace, write_summary
from drake_vs.spatial import rotation_from_theta_u
from fixtures_paths import DIAGRAMS
from fixtures_reference_math import L_points

TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]


@pytest.fixture(scope="module")
def tutorial():
    scenario = load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    scenario.max_steps = 40
    built = build(scenario)
    return scenario, built, simulate(scenario, built=built)


def test_columns_are_the_documented_layout():
    columns = trace_columns(num_features=8, num_points=4, num_positions=6,
                            optional=("active_law",))
    assert columns[:15] == ["k", "t", *TWIST, "e_norm", "X_CO_x", "X_CO_y", "X_CO_z",
                            "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
    assert columns[15:23] == [f"s{i}" for i in range(8)]
    assert columns[23:25] == ["status", "condition_number"]
    assert columns[25:33] == ["u0", "v0", "u1", "v1", "u2", "v2", "u3", "v3"]
    assert columns[33:37] == ["Z0", "Z1", "Z2", "Z3"]
    assert columns[37:] == ["pixel_error_rms", "q1", "q2", "q3", "q4", "q5", "q6",
                            "active_law"]
    assert len(set(columns)) == len(columns)


def test_every_column_of_a_run_against_independent_values(tutorial):
    scenario, built, result = tutorial
    trace = result.trace
    n = len(trace)
    diagnostics = ([f"sigma{i}" for i in range(1, 7)]
                   + ["perceptibility", "margin_34_14", "margin_34_13", "margins_valid",
                      "interaction_error"])
    assert n == 40 and trace.columns == trace_columns(
        8, 4, optional=("gain", "command_scale", *diagnostics))
    np.testing.assert_array_equal(trace["k"], np.arange(n))
    np.testing.assert_allclose(trace["t"], np.arange(n) * scenario.period, atol=1e-12)
    # X_CO: the pose columns rebuild a pose whose projection of the model gives
    # the s, Z and pixel columns (an independent projection, not the projector).
    R = rotation_from_theta_u(trace[["X_CO_tux", "X_CO_tuy", "X_CO_tuz"]])
    p = trace[["X_CO_x", "X_CO_y", "X_CO_z"]]
    X_CO = np.zeros((n, 4, 4))
    X_CO[:, :3, :3], X_CO[:, :3, 3], X_CO[:, 3, 3] = R, p, 1.0
    s, Z = project_points(X_CO, built.goal.p_OP)
    np.testing.assert_allclose(trace[[f"s{i}" for i in range(8)]], s, atol=1e-12)
    np.testing.assert_allclose(trace[[f"Z{i}" for i in range(4)]], Z, atol=1e-12)
    camera = built.camera
    u = camera.center_x + camera.focal_x * s[:, 0::2]
    v = camera.center_y + camera.focal_y * s[:, 1::2]
    np.testing.assert_allclose(trace[[f"u{i}" for i in range(4)]], u, atol=1e-9)
    np.testing.assert_allclose(trace[[f"v{i}" for i in range(4)]], v, atol=1e-9)
    # e_norm and the pixel RMS from the goal's s*.
    s_star = built.goal.s_star
    np.testing.assert_allclose(trace["e_norm"], np.linalg.norm(s - s_star, axis=1),
                               rtol=1e-12)
    du = u - (camera.center_x + camera.focal_x * s_star[0::2])
    dv = v - (camera.center_y + camera.focal_y * s_star[1::2])
    np.testing.assert_allclose(trace["pixel_error_rms"],
                               np.sqrt(np.mean(du ** 2 + dv ** 2, axis=1)), rtol=1e-9)
    assert np.all(trace["status"] == 0)  # OK throughout (40 steps: not converged).
    assert np.all(np.isfinite(trace["condition_number"]))
    assert np.all(trace["condition_number"] >= 1.0)
    assert np.abs(trace[TWIST]).max() > 0
    np.testing.assert_array_equal(trace["command_scale"], 1.0)  # No speed limits.
    np.testing.assert_array_equal(trace["gain"], scenario.gain)
    # The diagnostics of L̂ = L_e = L(s, Z) (34.12), from the s and Z columns.
    for k in range(n):
        L = L_points(s[k], Z[k])
        sigma = np.linalg.svd(L, compute_uv=False)
        np.testing.assert_allclose(trace[[f"sigma{i}" for i in range(1, 7)]][k], sigma,
                                   rtol=1e-9)
        np.testing.assert_allclose(trace["perceptibility"][k],
                                   np.sqrt(np.linalg.det(L.T @ L)), rtol=1e-9)
    # L̂⁺L_e = I (34.14's margin 1); L_e L̂⁺ is a rank-6 projector on 8 features
    # (34.13's margin 0).
    np.testing.assert_allclose(trace["margin_34_14"], 1.0, atol=1e-9)
    np.testing.assert_allclose(trace["margin_34_13"], 0.0, atol=1e-9)
    np.testing.assert_array_equal(trace["margins_valid"], 1.0)
    np.testing.assert_array_equal(trace["interaction_error"], 0.0)  # L̂ = L_e.


def test_a_law_without_interaction_matrix_records_nan_conditioning():
    scenario = load_scenario(filename=DIAGRAMS / "free_camera_partitioned.yaml")
    assert isinstance(scenario.scheme, scheme_configs.Partitioned)
    scenario.max_steps = 3
    trace = simulate(scenario).trace
    assert np.all(np.isnan(trace["condition_number"]))


def test_csv_round_trip_is_exact(tutorial, tmp_path):
    trace = tutorial[2].trace
    path = tmp_path / "trace.csv"
    trace.write_csv(path)
    back = Trace.read_csv(path)
    assert back.columns == trace.columns
    np.testing.assert_array_equal(back.data, trace.data)  # repr precision: exact.
    header, first = path.read_text().splitlines()[:2]
    assert header.split(",") == trace.columns
    assert first.split(",")[0] == "0"  # k and status are written as integers.
    assert first.split(",")[trace.columns.index("status")] == "0"


def test_csv_round_trip_keeps_non_finite_values(tmp_path):
    trace = Trace.FromArray(["k", "t", "x"], [[0, 0.0, math.nan], [1, 0.1, math.inf],
                                              [2, 0.2, -math.inf]])
    trace.write_csv(tmp_path / "t.csv")
    back = Trace.read_csv(tmp_path / "t.csv")
    np.testing.assert_array_equal(back["x"], [math.nan, math.inf, -math.inf])


def test_summary_is_strict_json_with_non_finite_values_as_strings(tmp_path):
    path = tmp_path / "summary.json"
    write_summary(path, {"a": math.nan, "b": np.float64(math.inf), "c": -math.inf,
                         "d": np.int64(3), "e": [1.5, math.nan], "f": {"g": np.nan},
                         "h": None, "i": "text"})

    def refuse(token):
        raise AssertionError(f"non-standard JSON token {token}")

    summary = json.loads(path.read_text(), parse_constant=refuse)
    assert summary == {"a": "nan", "b": "inf", "c": "-inf", "d": 3, "e": [1.5, "nan"],
                       "f": {"g": "nan"}, "h": None, "i": "text"}
    assert isinstance(summary["d"], int)


def test_a_run_summary_has_every_field(tutorial, tmp_path):
    summary = tutorial[2].summary
    assert tutorial[2].summary["message"] is None  # Set only for a failed run.
    for name in ("diagram", "scheme", "interaction", "status", "steps", "final_time",
                 "initial_error", "final_error", "final_pixel_error_rms", "min_depth",
                 "max_depth"):
        assert name in summary, name
    trace = tutorial[2].trace
    assert summary["steps"] == len(trace)
    assert summary["final_error"] == trace["e_norm"][-1]
    assert summary["min_depth"] == trace[["Z0", "Z1", "Z2", "Z3"]].min()


def test_a_ground_robots_trace_gets_the_base_path_panel(tmp_path):
    import matplotlib.image

    from drake_vs.reporting.plots import plot_servo_run

    columns = ["t", "vx", "vy", "vz", "wx", "wy", "wz", "u0", "v0"] + [
        f"X_CO_{c}" for c in ("x", "y", "z", "tux", "tuy", "tuz")]
    t = np.linspace(0.0, 3.0, 31)
    rows = np.zeros((t.size, len(columns)))
    rows[:, 0], rows[:, columns.index("X_CO_z")] = t, 0.5 + 0.1 * t
    widths = {}
    for base in (False, True):
        names = columns + (["base_x", "base_y", "base_theta"] if base else [])
        data = np.column_stack([rows] + ([t, np.sin(t), 0.3 * t] if base else []))
        path = tmp_path / f"plots_{base}.png"
        plot_servo_run(Trace.FromArray(names, data), desired_pixels=[[160.0, 120.0]],
                       image_size=(320, 240), X_CdO=np.eye(4), path=path)
        widths[base] = matplotlib.image.imread(path).shape[1]
    assert widths[False] == 1600 and widths[True] == 2100  # 16 in, 21 in at 100 dpi.
