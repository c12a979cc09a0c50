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


def test_the_dynamic_arm_solver_failure_writes_every_output(tmp_path, capsys):
    # The demo turned 50° further about the optical axis: the dynamic plant's SAP
    # solver fails at t ≈ 1.42 s. The run still writes its files and says so.
    scenario = tmp_path / "rot90.yaml"
    demo = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    q = list(demo.q_initial)
    q[5] += math.radians(50.0)
    text = (DIAGRAMS / "arm_ibvs.yaml").read_text()
    old_q = next(line for line in text.splitlines() if line.startswith("q_initial:"))
    scenario.write_text(text.replace(old_q, f"q_initial: {q}"))
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == 3
    summary = read_run_outputs(out)
    assert summary["status"] == "simulation_failed"
    assert "SAP solver failed to converge" in summary["message"]
    assert 30 < summary["steps"] < 60
    rows = (out / "trace.csv").read_text().splitlines()
    assert len(rows) == summary["steps"] + 1  # The header and the samples.
    assert "simulation_failed" in capsys.readouterr().out


def test_sigterm_interrupts_a_run_and_its_outputs_are_written(tmp_path):
    scenario = tmp_path / "long.yaml"
    text = (DIAGRAMS / "free_camera_tutorial.yaml").read_text()
    text = text.replace("max_steps: 1000", "max_steps: 100000000").replace(
        "stop_error: 1.0e-6", "stop_error: 0.0")
    assert "max_steps: 100000000" in text and "stop_error: 0.0" in text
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
