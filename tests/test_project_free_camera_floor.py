"""The benchmark's floor of the free-camera step (benchmarks/free_camera_floor.py):
the same wiring with empty callbacks, and the per-callback timer that shows each
port computed once per step."""

import importlib.util

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram

from drake_vs.diagrams.free_camera import build, load_scenario
from fixtures_paths import DIAGRAMS, REPO

_SPEC = importlib.util.spec_from_file_location(
    "free_camera_floor", REPO / "benchmarks" / "free_camera_floor.py")
floor = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(floor)

STEPS = 20


def _scenario():
    return load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")


def _wiring(diagram):
    """Every system's name, type, ports (name, type, size) and state sizes, and
    the connections, nested diagrams included."""
    systems, connections = [], []
    for system in diagram.GetSystems():
        ports = [(p.get_name(), p.get_data_type(), p.size())
                 for p in (*[system.get_input_port(i) for i in range(system.num_input_ports())],
                           *[system.get_output_port(i) for i in range(system.num_output_ports())])]
        context = system.CreateDefaultContext()
        systems.append((system.get_name(), type(system).__name__, ports,
                        context.num_discrete_state_groups(), context.num_total_states()))
        if isinstance(system, Diagram):
            nested = _wiring(system)
            systems += nested[0]
            connections += nested[1]
    for (to_system, to_port), (from_system, from_port) in diagram.connection_map().items():
        connections.append((from_system.get_name(), int(from_port),
                            to_system.get_name(), int(to_port)))
    return sorted(systems, key=str), sorted(connections)


def _run(diagram, steps=STEPS, period=0.04):
    simulator = Simulator(diagram)
    simulator.Initialize()
    for k in range(steps):
        simulator.AdvanceTo(k * period)
        simulator.AdvancePendingEvents()
    return simulator.get_context()


def test_floor_has_the_same_wiring_with_empty_callbacks():
    scenario = _scenario()
    diagram = build(scenario).diagram
    with floor.empty_callbacks(diagram):
        empty = build(scenario).diagram
    assert _wiring(empty) == _wiring(diagram)
    # Empty updates: the camera never leaves its initial pose, the law never
    # commands, where the real loop has moved by then.
    real_context, empty_context = _run(diagram), _run(empty)
    X_WC = empty.GetOutputPort("X_WC").Eval(empty_context).GetAsMatrix4()
    assert np.array_equal(X_WC, np.eye(4))
    assert not np.array_equal(diagram.GetOutputPort("X_WC").Eval(real_context)
                              .GetAsMatrix4(), np.eye(4))
    assert np.array_equal(empty.GetOutputPort("camera_twist").Eval(empty_context),
                          np.zeros(6))


def test_data_flow_floor_evaluates_what_the_step_evaluates():
    scenario = _scenario()
    diagram = build(scenario).diagram
    with floor.callback_times(diagram) as real_calls:
        _run(build(scenario).diagram)
    with floor.pulling_callbacks(diagram), floor.callback_times(diagram) as pulled_calls:
        _run(build(scenario).diagram)
    assert set(real_calls) == set(pulled_calls)
    assert {k: n for k, (_, n) in real_calls.items()} == {
        k: n for k, (_, n) in pulled_calls.items()}


def test_every_callback_of_a_step_runs_once():
    """Each output is computed once per sample and cached: one projection, one
    L̂, one camera pose for each of the STEPS samples t = 0, …, (STEPS − 1)·T."""
    scenario = _scenario()
    diagram = build(scenario).diagram
    with floor.callback_times(diagram) as totals:
        _run(build(scenario).diagram)
    calls = {key: n for key, (_, n) in totals.items()}
    assert calls == {key: STEPS for key in (
        "FreeFlyingCamera._CalcPose", "FreeFlyingCamera._Update",
        "_Projection._CalcMeasurement", "_Estimate._Calc",
        "VisualServoController._Update")}


def test_a_python_system_without_empty_callbacks_is_refused():
    diagram = build(_scenario()).diagram
    assert {cls.__name__ for cls in floor.python_leaf_classes(diagram)} == {
        "FreeFlyingCamera", "_Projection", "_Estimate", "VisualServoController",
        "_Diagnose"}
    noisy = _scenario()
    noisy.feature_noise_px = 1.0  # Adds a FeatureNoise, which the floor lacks.
    with pytest.raises(ValueError, match="no empty callbacks for FeatureNoise"):
        with floor.empty_callbacks(build(noisy).diagram):
            pass
