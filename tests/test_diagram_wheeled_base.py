"""Layer-5 tests of the non-holonomic wheeled base as a closed visual-servo loop
(diagrams/wheeled_base.py, Handbook ch. 34.10): from the rendered disks (PnP),
the polar law (with the pan keeping the plate in view) and the redundancy law
both bring the mast camera to 0.5 m in front of the vertical plate, on its axis,
from 1.5 m and 40° off the axis and from a pure sideways displacement of the
goal; without the pan's gaze the polar law loses the plate and the run ends
features_lost with a zero command; bad scenarios are refused naming the field.
Runs diagrams/wheeled_base_polar.yaml, wheeled_base_redundancy.yaml and
wheeled_base_sideways.yaml."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform

from drake_vs.control.status import ServoStatus
from drake_vs.diagrams import wheeled_base as dut
from drake_vs.loops.outputs import OUTPUT_FILES
from drake_vs.reporting.trace import Trace
from drake_vs.control.wheeled_base import wheeled_base_command
from drake_vs.systems.wheeled_base_laws import WheeledBaseServoLaw
from fixtures_paths import DIAGRAMS

POLAR = DIAGRAMS / "wheeled_base_polar.yaml"
REDUNDANCY = DIAGRAMS / "wheeled_base_redundancy.yaml"
SIDEWAYS = DIAGRAMS / "wheeled_base_sideways.yaml"
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]
BASE = ["base_x", "base_y", "base_theta", "base_pan"]


def _scenario(path, **overrides):
    text = path.read_text()
    lines = [line for line in text.splitlines()
             if line.split(":")[0] not in overrides]
    return dut.load_scenario(data="\n".join(
        lines + [f"{name}: {value}" for name, value in overrides.items()]))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheeled_base_polar")
    polar_summary = dut.run(dut.load_scenario(filename=POLAR), str(out))
    results = {"polar_40": (polar_summary, Trace.read_csv(out / "trace.csv"))}
    for name, scenario in (
            ("redundancy_40", dut.load_scenario(filename=REDUNDANCY)),
            ("polar_sideways", dut.load_scenario(filename=SIDEWAYS)),
            ("redundancy_sideways", _scenario(SIDEWAYS, base_law="redundancy"))):
        result = dut.simulate(scenario)
        results[name] = (result.summary, result.trace)
    return out, results


@pytest.mark.parametrize("name", ["polar_40", "redundancy_40", "polar_sideways",
                                  "redundancy_sideways"])
def test_both_laws_bring_the_camera_to_the_goal_from_both_starts(runs, name):
    summary, trace = runs[1][name]
    assert summary["status"] == "converged", summary["message"]
    # The TRUE camera (from the base state), not the estimate the law stopped on.
    assert summary["final_position_error"] < 0.01
    assert summary["final_heading_error_deg"] < 1.0
    # 0.5 m in front of the plate, on its axis, looking at it: the true ᶜt_o.
    t_CO = trace[["X_CO_x", "X_CO_y", "X_CO_z"]][-1]
    np.testing.assert_allclose(t_CO, [0.0, 0.0, 0.5], atol=0.01)
    assert summary["final_time"] < 15.0
    # Never a NaN: the twist and the base's path are finite throughout.
    assert np.all(np.isfinite(trace[TWIST + BASE]))
    assert summary["lost_samples"] == 0


def test_the_sideways_start_needs_a_manoeuvre_of_the_base(runs):
    _, polar = runs[1]["polar_sideways"]
    _, redundancy = runs[1]["redundancy_sideways"]
    # The camera starts at the goal's heading and ends there, but the unicycle
    # cannot slide: the polar base turns well away from the axis on the way.
    assert np.abs(polar["base_theta"]).max() > math.radians(20.0)
    assert polar["base_theta"][0] == 0.0
    # The redundancy law leaves the base's heading free: the camera is at the
    # goal (above) while the base is turned under it, the pan undoing the turn.
    theta, pan = redundancy[["base_theta", "base_pan"]][-1]
    assert abs(theta) > math.radians(20.0)
    assert abs(math.degrees(theta + pan)) < 1.0


def test_the_polar_yaml_writes_every_output(runs):
    out, results = runs
    for name in OUTPUT_FILES:
        assert (out / name).stat().st_size > 0, name
    summary, trace = results["polar_40"]
    assert summary["base_law"] == "polar" and summary["diagram"] == "wheeled_base"
    assert set(BASE) <= set(trace.columns)


@pytest.mark.parametrize("path", [POLAR, SIDEWAYS], ids=["40_degrees", "sideways"])
def test_without_the_pan_gaze_the_polar_law_loses_the_plate_cleanly(path):
    # The base turns towards its goal (40°), or spins to back away (sideways),
    # and the camera, fixed on it, turns the plate out of the image.
    result = dut.simulate(_scenario(path, pan_gain=0.0))
    summary, trace = result.summary, result.trace
    assert summary["status"] == "features_lost", summary
    assert "not visible" in summary["message"]
    assert trace["status"][-1] == ServoStatus.FEATURES_LOST
    np.testing.assert_array_equal(trace[TWIST][-1], np.zeros(6))  # Zero command.
    assert np.all(np.isfinite(trace[TWIST + BASE]))
    assert np.all(trace["base_pan"] == 0.0)


def _law(law="polar", **kwargs):
    X_WO = RigidTransform([0.0, 0.0, 0.6])
    return WheeledBaseServoLaw(law=law, X_WO=X_WO, X_WCd=RigidTransform(),
                               pan_offset=kwargs.pop("pan_offset", 0.2), period=0.05,
                               **kwargs)


def test_the_law_commands_zero_when_the_estimate_is_not_valid():
    law = _law("redundancy")
    context = law.CreateDefaultContext()
    law.GetInputPort("X_CO").FixValue(context, AbstractValue.Make(
        RigidTransform([0.1, 0.0, 1.0])))
    law.GetInputPort("base_state").FixValue(context, np.zeros(4))
    for valid, status in ((0.0, ServoStatus.FEATURES_LOST), (1.0, ServoStatus.OK)):
        law.GetInputPort("valid").FixValue(context, [valid])
        state = law.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(state)
        assert law.GetOutputPort("status").Eval(context)[0] == status
        moving = np.any(law.GetOutputPort("command").Eval(context) != 0.0)
        assert moving == (valid == 1.0)


def test_the_redundancy_command_moves_the_camera_against_its_error():
    # ė = J u = −λ e: the camera's planar velocity from the twist is −λ e.
    e = np.array([0.3, -0.2, 0.4])
    command, error, _, twist = wheeled_base_command(
        "redundancy", (0.3, -0.2, 0.4), (0.0, 0.0, 0.0), 0.7, d=0.2, gain=2.0)
    np.testing.assert_allclose(error, e)
    phi = 0.4
    R_WC = np.array([[math.sin(phi), 0.0, math.cos(phi)],
                     [-math.cos(phi), 0.0, math.sin(phi)], [0.0, -1.0, 0.0]])
    np.testing.assert_allclose((R_WC @ twist[:3])[:2], -2.0 * e[:2], atol=1e-12)
    np.testing.assert_allclose((R_WC @ twist[3:])[2], -2.0 * e[2], atol=1e-12)


@pytest.mark.parametrize("overrides, field", [
    (dict(wheel_radius=0.0), "wheel_radius"),
    (dict(base_law="redundancy", pan_offset=0.0), "pan_offset"),
    (dict(polar_gains="[1.0, 3.0, 0.5]"), "polar_gains"),   # k_β ≥ 0.
    (dict(polar_gains="[1.0, 1.2, -1.0]"), "polar_gains"),  # Not strongly stable.
    (dict(initial_camera="[-1.5, 0.0, 60.0]"), "initial_camera"),  # Looks away.
    (dict(initial_camera="[0.5, 0.0, 180.0]"), "initial_camera"),  # Behind it.
    (dict(base_law="'holonomic'"), "base_law"),
    (dict(park_radius=0.005), "park_radius"),
    (dict(goal_distance=0.1), "goal_distance"),
    (dict(pan_gain=-1.0), "pan_gain"),
    (dict(mast_height=0.25), "mast_height"),
    (dict(scheme="!IbvsPoints {}"), "scheme"),
])
def test_bad_scenarios_are_refused_naming_the_field(overrides, field):
    scenario = _scenario(POLAR, **overrides)
    with pytest.raises(ValueError, match=f"^{field}"):
        dut.build(scenario)


def test_the_law_system_refuses_a_zero_offset_for_the_redundancy_law():
    with pytest.raises(ValueError, match="pan_offset"):
        _law("redundancy", pan_offset=0.0)
    _law("polar", pan_offset=0.0)  # The polar law needs no offset.


def test_the_law_scales_its_whole_command_into_the_wheel_speed_limit():
    # Were only (v, ω) scaled (the base's own limit), the pan would stop
    # cancelling the base's turn and the redundancy law would lose the plate.
    result = dut.simulate(_scenario(REDUNDANCY, max_wheel_speed=2.0))
    summary, trace = result.summary, result.trace
    assert summary["status"] == "converged", summary["message"]
    assert summary["final_position_error"] < 0.01
    assert summary["final_heading_error_deg"] < 1.0
    np.testing.assert_allclose(trace["command_scale"], 1.0)  # Never clipped.


def test_the_recording_shows_the_base_the_plate_and_the_camera_moving(tmp_path):
    from drake_vs.cli import main
    from drake_vs.reporting.browser import find_chromium, meshcat_scene_report

    if find_chromium() is None:
        pytest.skip("headless Chromium not found: `apt-get install -y chromium` "
                    "(Debian) to run this test; .ci/run installs it")
    text = "\n".join(line for line in (DIAGRAMS / "wheeled_base_polar.yaml").read_text()
                     .splitlines() if not line.startswith("max_steps:"))
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text + "\nmax_steps: 40\n")
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 0
    report = meshcat_scene_report(tmp_path / "out" / "meshcat.html", timeout_s=300)
    nodes = report["nodes"]
    for node in ("/drake/visualizer/base/chassis", "/drake/visualizer/base/left_wheel",
                 "/drake/visualizer/wheeled_base/camera", "/drake/visualizer/target_plate",
                 "/camera/frustum", "/camera/trajectory"):
        assert node in nodes, node
    roots = {clip["root"]: clip for clip in report["animation"]}
    tracks = {k["name"]: k for k in roots["base"]["tracks"]}
    p = np.reshape(tracks[".position"]["values"], (-1, 3))
    assert np.linalg.norm(p[-1] - p[0]) > 0.05  # The base drove.
