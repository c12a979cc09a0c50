"""A run that has started always writes its outputs, whatever stops it: the
simulator failing (status ``simulation_failed`` with its message, exit code 3),
Ctrl-C or SIGTERM (``interrupted``, 130); the trace holds the samples recorded
until then."""

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from pydrake.systems.framework import EventStatus

from drake_vs.cli import main
from drake_vs.diagrams import arm_ibvs, free_camera
from drake_vs.loops import EXIT_CODES, RunStatus
from drake_vs.scenes.arm import VIPER850_POSITION_UPPER
from drake_vs.scenes.arm_station import POSITION_LIMIT_MARGIN
from fixtures_outputs import read_run_outputs
from fixtures_paths import DIAGRAMS


def _tutorial():
    return free_camera.load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")


def _stop_after(t_stop, how):
    """A simulator hook whose monitor ends the run once t > t_stop."""
    def hook(simulator):
        system = simulator.get_system()

        def monitor(context):
            if context.get_time() > t_stop:
                if how == "interrupt":
                    raise KeyboardInterrupt
                return EventStatus.Failed(system, "forced failure for the test")
            return EventStatus.Succeeded()
        simulator.set_monitor(monitor)
    return hook


@pytest.mark.parametrize("how, status", [("fail", RunStatus.SIMULATION_FAILED),
                                         ("interrupt", RunStatus.INTERRUPTED)])
def test_the_runner_keeps_the_samples_before_the_failure(how, status):
    scenario = _tutorial()
    result = free_camera.simulate(scenario, simulator_hook=_stop_after(0.5, how))
    # Samples at t_k = 0.04 k; the step to 0.52 is the first past 0.5.
    assert result.summary["status"] == status
    assert len(result.trace) == 13
    np.testing.assert_allclose(result.trace["t"][-1], 0.48, atol=1e-12)
    if how == "fail":
        assert "forced failure for the test" in result.summary["message"]
    else:
        assert "interrupted" in result.summary["message"]
    # The samples kept are those of the full run, row for row.
    full = free_camera.simulate(scenario).trace
    np.testing.assert_array_equal(result.trace.data, full.data[:13])


def test_a_failure_before_the_first_sample_still_summarises():
    result = free_camera.simulate(_tutorial(), simulator_hook=_stop_after(-1.0, "fail"))
    summary = result.summary
    assert summary["status"] == "simulation_failed" and summary["steps"] == 0
    assert math.isnan(summary["final_error"]) and math.isnan(summary["final_time"])


def test_exit_codes_of_the_statuses():
    assert EXIT_CODES == {RunStatus.SIMULATION_FAILED: 3, RunStatus.INTERRUPTED: 130}
    assert {str(s) for s in RunStatus} >= {"converged", "max_steps", "features_lost",
                                            "diverged", "joint_limit",
                                            "simulation_failed", "interrupted",
                                            "local_minimum", "tracking"}


def _arm_turned_90(tmp_path, dynamics):
    """The demo turned 50° further about the optical axis (90° from the goal),
    on the dynamic or the kinematic arm."""
    scenario = tmp_path / f"rot90_{dynamics}.yaml"
    demo = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    q = list(demo.q_initial)
    q[5] += math.radians(50.0)
    text = (DIAGRAMS / "arm_ibvs.yaml").read_text()
    old_q = next(line for line in text.splitlines() if line.startswith("q_initial:"))
    text = text.replace(old_q, f"q_initial: {q}").replace(
        "dynamics: dynamic", f"dynamics: {dynamics}")
    assert f"dynamics: {dynamics}" in text
    scenario.write_text(text)
    return scenario


@pytest.mark.parametrize("dynamics", ["dynamic", "kinematic"])
def test_the_90_degree_start_is_reported_blocked_by_q5(tmp_path, capsys, dynamics):
    # With L̂ = L_e the camera retreats as it turns (34.2.3): q5 reaches its 120°
    # limit (less the command's margin) with ‖e‖ ≈ 0.51, and the run says so
    # once ‖e‖ has stalled for the window. (The dynamic plant used to fail there:
    # the SAP solver did not converge with the arm nearly at rest under its PD
    # targets; the motors' reflected inertia in the model fixed that.)
    scenario = _arm_turned_90(tmp_path, dynamics)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    summary = read_run_outputs(out)
    assert summary["status"] == "joint_limit", summary
    assert summary["message"].startswith("q5 held at its limit"), summary["message"]
    assert 15 < summary["steps"] < 40  # Not the 300 of max_steps.
    assert 0.45 < summary["final_error"] < 0.55
    q5_upper = VIPER850_POSITION_UPPER[4] - POSITION_LIMIT_MARGIN
    assert abs(summary["q_final"][4] - q5_upper) < math.radians(1.0)
    rows = (out / "trace.csv").read_text().splitlines()
    assert len(rows) == summary["steps"] + 1  # The header and the samples.
    assert "joint_limit" in capsys.readouterr().out


def _failing(simulate, t_stop):
    """``simulate`` with the test's forced failure added to its simulator hook."""
    def failing(scenario, *, built=None, simulator_hook=None, **kwargs):
        def hook(simulator):
            simulator_hook(simulator)
            _stop_after(t_stop, "fail")(simulator)
        return simulate(scenario, built=built, simulator_hook=hook, **kwargs)
    return failing


@pytest.mark.parametrize("module, scenario", [
    (arm_ibvs, DIAGRAMS / "arm_ibvs.yaml"),
    (free_camera, DIAGRAMS / "free_camera_tutorial.yaml")])
def test_a_simulation_failure_writes_every_output(tmp_path, capsys, monkeypatch, module,
                                                  scenario):
    monkeypatch.setattr(module, "simulate", _failing(module.simulate, 0.5))
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 3
    summary = read_run_outputs(out)
    assert summary["status"] == "simulation_failed"
    assert "forced failure for the test" in summary["message"]
    period = module.load_scenario(filename=scenario).period
    assert summary["steps"] == math.floor(0.5 / period + 1e-9) + 1
    rows = (out / "trace.csv").read_text().splitlines()
    assert len(rows) == summary["steps"] + 1
    printed = capsys.readouterr().out
    assert "simulation_failed" in printed and "forced failure for the test" in printed


def test_sigterm_interrupts_a_run_and_its_outputs_are_written(tmp_path):
    scenario = tmp_path / "long.yaml"
    text = (DIAGRAMS / "free_camera_tutorial.yaml").read_text()
    text = text.replace("max_steps: 1000", "max_steps: 1000000").replace(
        "stop_error: 1.0e-6", "stop_error: 0.0")
    assert "max_steps: 1000000" in text and "stop_error: 0.0" in text
    scenario.write_text(text)
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "drake_vs", "run", str(scenario),
                                "--out", str(out)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not out.exists() and time.monotonic() < deadline:  # Built, running.
        time.sleep(0.1)
    time.sleep(1.0)
    os.kill(process.pid, signal.SIGTERM)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["steps"] > 10
    assert (out / "plots.png").stat().st_size > 0


@pytest.mark.parametrize("where", ["scenario", "flag"])
def test_the_wall_clock_limit_ends_a_run_and_its_outputs_are_written(tmp_path, where):
    text = (DIAGRAMS / "free_camera_tutorial.yaml").read_text()
    text = text.replace("max_steps: 1000", "max_steps: 1000000").replace(
        "stop_error: 1.0e-6", "stop_error: 0.0")
    flags = ["--max-wall-s", "1.5"] if where == "flag" else []
    if where == "scenario":
        text += "max_wall_s: 1.5\n"
    scenario = tmp_path / "long.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    start = time.monotonic()
    assert main(["run", str(scenario), "--out", str(out), *flags]) == 0
    assert time.monotonic() - start < 60  # Not the 10⁶ steps.
    summary = read_run_outputs(out)
    assert summary["status"] == "max_wall_time"
    assert summary["message"] == "the wall-clock limit max_wall_s = 1.5 s"
    assert 10 < summary["steps"] < 1000000
