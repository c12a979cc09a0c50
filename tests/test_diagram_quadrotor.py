"""The quadrotor's visual loop (34.10, [71]): de-rotated IBVS over the pad
against the naive loop on the raw image, a biased IMU, a constant wind, the pad
leaving the view, bad input, the Meshcat recording."""

import json

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.control.status import ServoStatus
from drake_vs.diagrams import quadrotor_ibvs
from drake_vs.reporting.browser import find_chromium, meshcat_scene_report
from fixtures_paths import DIAGRAMS

DEROTATED = (DIAGRAMS / "quadrotor_ibvs.yaml").read_text()
NAIVE = (DIAGRAMS / "quadrotor_ibvs_naive.yaml").read_text()
WIND = (DIAGRAMS / "quadrotor_ibvs_wind.yaml").read_text()
IMU = (DIAGRAMS / "quadrotor_ibvs_imu.yaml").read_text()
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]
MASS, G = 0.775, 9.81


def _run(text, **fields):
    for name, value in fields.items():
        text = "\n".join(line for line in text.splitlines()
                         if not line.startswith(f"{name}:")) + f"\n{name}: {value}\n"
    return quadrotor_ibvs.simulate(quadrotor_ibvs.load_scenario(data=text))


@pytest.fixture(scope="module")
def derotated():
    return _run(DEROTATED)


@pytest.fixture(scope="module")
def naive():
    return _run(NAIVE)


def test_the_derotated_loop_converges_in_the_image_and_in_pose(derotated):
    summary = derotated.summary
    assert summary["status"] == "converged"
    assert summary["final_pixel_error_rms"] < 0.5
    assert summary["final_pose_error_mm"] < 10.0 and summary["final_pose_error_deg"] < 1.0
    assert summary["final_position_error_mm"] < 10.0
    assert summary["final_yaw_error_deg"] < 1.0


def test_and_holds_hover_there():
    # Run on past convergence (no stop): the last 3 s stay at the goal.
    result = _run(DEROTATED, stop_error="0.0", max_steps=900)
    trace = result.trace
    last = trace["t"] >= trace["t"][-1] - 3.0
    assert result.summary["status"] == "max_steps"
    assert trace["pixel_error_rms"][last].max() < 0.5
    assert result.summary["final_position_error_mm"] < 10.0
    assert trace["tilt_deg"][last].max() < 0.1


def test_the_naive_error_grows_before_the_vehicle_moves(derotated, naive):
    # 34.10: tilting to accelerate moves the raw image first. The de-rotated
    # error does not grow (the level virtual camera does not tilt).
    e_derotated, e_naive = derotated.trace["e_norm"], naive.trace["e_norm"]
    assert e_naive.max() > 1.2 * e_naive[0]
    assert e_derotated.max() < 1.02 * e_derotated[0]
    assert naive.summary["status"] == "converged"  # At this gain both converge.
    assert naive.summary["peak_tilt_deg"] > derotated.summary["peak_tilt_deg"]


def test_a_gain_that_tilts_the_pad_out_of_view_ends_features_lost_and_hovers():
    result = _run(DEROTATED, gain="1.0")
    summary, trace = result.summary, result.trace
    assert summary["status"] == "features_lost"
    assert "not visible" in summary["message"]
    lost = trace["status"] == ServoStatus.FEATURES_LOST
    np.testing.assert_array_equal(np.column_stack([trace[c] for c in TWIST])[lost], 0.0)
    assert np.all(np.isfinite(np.column_stack([trace[c] for c in TWIST])))


def test_a_1_degree_imu_bias_leaves_the_offset_of_a_1_degree_tilted_view():
    result = _run(IMU)
    summary, trace = result.summary, result.trace
    assert summary["status"] == "max_steps"
    # Biased roll and pitch tilt the virtual camera by 1° about two axes: the
    # loop centres the pad for that camera, ~1.0 m · tan 1° off along each.
    expected = np.hypot(1.0, 1.0) * np.tan(np.radians(1.0))
    assert 1e-3 * summary["final_position_error_mm"] == pytest.approx(expected, rel=0.3)
    assert summary["final_yaw_error_deg"] < 1.0


def test_against_a_constant_wind_the_derotated_loop_holds_position_and_the_naive_drifts():
    lean = np.degrees(np.arctan(0.5 / (MASS * G)))  # 3.76°: the wind's.
    runs = {"derotated": _run(WIND), "naive": _run(WIND, derotation="false")}
    for result in runs.values():
        assert result.trace["tilt_deg"][-1] == pytest.approx(lean, abs=0.05)
    assert runs["derotated"].summary["final_position_error_mm"] < 10.0
    offset = 1e3 * 1.0 * np.tan(np.radians(lean))  # 66 mm: centring a leaning view.
    assert runs["naive"].summary["final_position_error_mm"] == pytest.approx(offset,
                                                                             rel=0.1)


@pytest.mark.parametrize("line, field", [
    ("params: {mass: 0.0}", "params.mass"),
    ("params: {inertia: [0.0015, -0.0025, 0.0035]}", "params.inertia"),
    ("params: {max_thrust: 1.0}", "params.max_thrust"),
    ("X_WB_initial: {translation: [3.0, 0.0, 1.53]}", "X_WB_initial"),
    ("hover_height: 0.1", "hover_height"),
    ("imu_bias_deg: [1.0, .nan, 0.0]", "imu_bias_deg"),
    ("scheme: !PbvsCto {}", "scheme"),
])
def test_bad_input_is_refused_naming_the_field(line, field):
    name = line.split(":")[0]
    text = "\n".join(l for l in DEROTATED.splitlines() if not l.startswith(f"{name}:"))
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        quadrotor_ibvs.resolve(quadrotor_ibvs.load_scenario(data=text + "\n" + line + "\n"))


def test_the_recording_shows_the_vehicle_its_rotors_the_frustum_and_the_path(tmp_path):
    if find_chromium() is None:
        pytest.skip("headless Chromium not found: `apt-get install -y chromium` "
                    "(Debian) to run this test; .ci/run installs it")
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(DEROTATED.replace("max_steps: 900", "max_steps: 60"))
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["steps"] == 60
    report = meshcat_scene_report(tmp_path / "out" / "meshcat.html", timeout_s=300)
    nodes = report["nodes"]
    assert "/drake/visualizer/quadrotor/base_link" in nodes
    assert nodes["/camera/frustum"]["objects"] == ["LineSegments"]
    assert nodes["/camera/trajectory"]["objects"] == ["Line"]
    roots = {clip["root"]: clip for clip in report["animation"]}
    tracks = {k["name"]: k for k in roots["base_link"]["tracks"]}
    p = np.reshape(tracks[".position"]["values"], (-1, 3))
    assert np.linalg.norm(p[-1] - p[0]) > 0.05  # It flew.
