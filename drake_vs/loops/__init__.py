"""Closed loops (layer 4b): every loop is a sensor × a scheme × a robot.

A *sensor* adds ``Measurements`` (``AddPointSensor``, ``AddDiskCamera``), a
*scheme* turns them into ``SchemePorts`` and a law (``AddServoScheme``, from a
tagged scheme config of ``scheme_configs``), a *robot* turns the law's camera
twist into motion (``AddFreeCamera``, ``AddEyeInHandArm``); a moving target
(``AddTargetMotion``, 34.8) and the scenario's tracking law come with them.
``ExportLoopOutputs`` names the outputs that ``run_servo_loop`` records, and
``run_and_write`` writes every loop's trace, summary, plots and Meshcat recording.
"""

from drake_vs.loops import scheme_configs
from drake_vs.loops.built import BuiltLoop
from drake_vs.loops.compose import AddServoScheme, ExportLoopOutputs
from drake_vs.loops.fault_configs import ArmFaults
from drake_vs.loops.faults import AddArmFaults
from drake_vs.loops.laws import add_servo_law
from drake_vs.loops.outputs import OUTPUT_FILES, run_and_write
from drake_vs.loops.ports import Goal, Measurements, SchemePorts
from drake_vs.loops.robots import AddEyeInHandArm, AddEyeToHandArm, AddFreeCamera
from drake_vs.loops.runner import (
    ServoRun,
    pixel_error_rms,
    run_built_loop,
    run_servo_loop,
    trace_columns,
)
from drake_vs.loops.scenario import ServoSettings, load_scenario_file
from drake_vs.loops.scene_checks import check_points_visible, depth_limit
from drake_vs.loops.schemes import add_scheme
from drake_vs.loops.sensors import AddDiskCamera, AddPointSensor
from drake_vs.loops.status import EXIT_CODES, RunStatus
from drake_vs.loops.summary import RunResult, summarize_run
from drake_vs.loops.target_motion import AddTargetMotion, TargetMotionPorts

__all__ = [
    "AddArmFaults",
    "AddDiskCamera",
    "AddEyeInHandArm",
    "AddEyeToHandArm",
    "AddFreeCamera",
    "AddPointSensor",
    "AddServoScheme",
    "AddTargetMotion",
    "ArmFaults",
    "BuiltLoop",
    "EXIT_CODES",
    "ExportLoopOutputs",
    "Goal",
    "Measurements",
    "OUTPUT_FILES",
    "RunResult",
    "RunStatus",
    "SchemePorts",
    "TargetMotionPorts",
    "ServoRun",
    "ServoSettings",
    "add_scheme",
    "add_servo_law",
    "check_points_visible",
    "depth_limit",
    "load_scenario_file",
    "pixel_error_rms",
    "run_and_write",
    "run_built_loop",
    "run_servo_loop",
    "scheme_configs",
    "summarize_run",
    "trace_columns",
]
