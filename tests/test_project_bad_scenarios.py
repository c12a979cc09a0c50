"""Issue 9: ``drake-vs run`` refuses a bad scenario before anything runs — exit
code 2, ONE line ``drake-vs: error: …`` on stderr that names the field, no
traceback, no output folder.

Every field of every config class (each diagram's Scenario with the ServoSettings
fields, every scheme config, CameraIntrinsics, PdGains, JointLimitStop, a
Transform and its rotations) gets a wrong-type, a non-finite and an out-of-range
value. The fields are read from the classes (``dataclasses.fields``, Drake's
``__fields__``), so a field added without a row in CASES fails
``test_every_field_has_cases``. Then the specific cases of the issue, and two runs
out of process. Every case is refused at load or in ``resolve``, before teaching
or rendering: the module takes a few seconds."""

import dataclasses
import math
import subprocess
import sys
import types
import typing

import numpy as np
import pytest
from pydrake.common import pretty_class_name
from pydrake.common.yaml import yaml_dump, yaml_load_data

from drake_vs.cli import main
from drake_vs.diagrams import (
    arm_eye_to_hand,
    arm_ibvs,
    free_camera,
    pan_tilt,
    quadrotor_ibvs,
    wheeled_base,
)
from drake_vs.loops import ServoSettings
from fixtures_paths import DIAGRAMS, REPO

BASES = {"free_camera": "free_camera_tutorial.yaml", "arm_ibvs": "arm_ibvs.yaml",
         "pan_tilt": "pan_tilt_constant_velocity.yaml",
         "arm_eye_to_hand": "arm_eye_to_hand.yaml", "quadrotor": "quadrotor_ibvs.yaml",
         "wheeled_base": "wheeled_base_polar.yaml"}
MODULES = {"free_camera": free_camera, "arm_ibvs": arm_ibvs, "pan_tilt": pan_tilt,
           "arm_eye_to_hand": arm_eye_to_hand, "quadrotor": quadrotor_ibvs,
           "wheeled_base": wheeled_base}
TUTORIAL = (DIAGRAMS / BASES["free_camera"]).read_text()
ARM = (DIAGRAMS / BASES["arm_ibvs"]).read_text()
SKIP = None  # A category that makes no sense for a field (the comment says why).
NAN, INF = math.nan, math.inf
NAN3 = [NAN, 0.0, 1.0]

# field name → (wrong type, non-finite, out of range): the raw YAML value written
# at the field. A field of the same name means the same in every class that has
# it (interaction, X_CO_desired, …). Fields holding a mapping (a scheme, a pose,
# the camera) get a wrong type only: their values are their fields' cases.
CASES = {
    # ServoSettings (every diagram).
    "diagram": (3, SKIP, "nowhere"),  # A string: nothing to be non-finite.
    "scheme": (3, SKIP, {"_tag": "!IbvsEllipses"}),  # A mapping; an unknown tag.
    "gain": ("fast", NAN, 1e308),  # λ·period ≥ 2.
    "period": ([0.04], INF, 1e-6),
    "max_steps": (2.5, INF, 10**7),
    "stop_error": ("small", INF, -1.0),
    "divergence_depth_ratio": (True, NAN, 1.0),
    "max_wall_s": ("1 min", NAN, 0.0),  # .inf is allowed: no limit.
    "law": (3, SKIP, {"_tag": "!Pid"}),  # A mapping; an unknown tag.
    "target": (3, SKIP, {"_tag": "!Teleport"}),  # A mapping; an unknown tag.
    "tracking": (3, SKIP, {"_tag": "!Pid"}),
    "duration": ("long", NAN, -1.0),  # Also the occlusion's.
    "steady_window": ("last", INF, 0.0),
    "max_lost_s": ("1 s", NAN, -1.0),
    "local_minimum": (1, SKIP, SKIP),  # A mapping: LocalMinimumStop's cases.
    # The target motions (target_configs) and the occlusion.
    "twist": ("fast", [NAN, 0, 0, 0, 0, 0], [20.0, 0, 0, 0, 0, 0]),  # > 10 m/s.
    "frequency_hz": ("1 Hz", INF, 0.0),
    "phase_deg": ("ninety", NAN, 720.0),
    "times": ("soon", [0.0, NAN], [1.0, 0.5]),  # Out of time order.
    "poses": (3, SKIP, SKIP),  # Transforms: their fields' cases.
    "occlusion": (3, SKIP, SKIP),  # A mapping: its fields' cases.
    "start": ("soon", INF, -1.0),
    "points": ("all", [NAN], [7]),  # A point the target does not have.
    # The tracking laws (tracking_configs): Integral's gain is "gain", Kalman's.
    "acceleration_noise": ("fast", INF, 0.0),
    # The laws (law_configs): Lqg.
    "state_weight": ("heavy", INF, 0.0),
    "input_weight": ([1.0], NAN, -1.0),
    "measurement_noise_px": ("1 px", INF, 0.0),
    "process_noise_ratio": ("small", NAN, 2.0),
    "resolve_threshold": ("often", INF, -0.1),
    # free_camera.Scenario.
    "target_points": ("square", [NAN3, [0.1, 0, 0], [0, 0.1, 0]],
                      [[0.0, 0.0, 0.0]] * 4),
    "X_CO_initial": (3, SKIP, SKIP),  # A pose: its fields' cases (Transform below).
    "X_CO_desired": (3, SKIP, SKIP),
    "X_WC_initial": (3, SKIP, SKIP),
    "camera": ("hd", SKIP, SKIP),  # A mapping: CameraIntrinsics' cases.
    "max_linear_speed": ("fast", NAN, 0.0),
    "max_angular_speed": ([1.0], NAN, -1.0),
    "feature_noise_px": ("noisy", NAN, 50.0),
    "noise_seed": (1.5, INF, -1),
    # CameraIntrinsics.
    "width": (640.5, INF, 8),
    "height": ("480", INF, 100_000),  # 640 × 100 000 pixels.
    "fov_y_deg": ("wide", NAN, 179.0),
    # arm_ibvs.Scenario.
    "image_size": ([320.5, 240], [INF, 240], [8, 240]),
    "q_initial": ("ready", [NAN] * 6, [0.0, -1.5, 4.6, 0.0, 1.5, 0.0]),  # q3 > 256°.
    "X_WO": (3, SKIP, SKIP),
    "joint_law": (3, SKIP, "sideways"),  # A string: nothing to be non-finite.
    "dynamics": (["dynamic"], SKIP, "floating"),
    "time_step": ("2 ms", INF, 1e-6),
    "pd_gains": (4000, SKIP, SKIP),  # A mapping: PdGains' cases.
    "desired_features": (1, SKIP, "guess"),
    "intrinsics_error": ("5%", NAN, 0.7),
    "damping": ("a bit", INF, -0.1),
    "singular_threshold": ([0.1], NAN, -1.0),
    "position_limit_time_constant": ("slow", INF, 0.01),  # ≤ the period.
    "joint_limit": (1, SKIP, SKIP),  # A mapping: JointLimitStop's cases.
    "camera_mount": (1, SKIP, SKIP),  # A mapping: Extrinsics' cases.
    "renderer": (["gl"], SKIP, "opengl"),  # A string: nothing to be non-finite.
    "faults": (1, SKIP, SKIP),  # A mapping: ArmFaults' cases.
    "lens_distortion": (1, SKIP, SKIP),  # A mapping: LensDistortion's cases.
    # LensDistortion: each coefficient |k| ≤ 1, |p| ≤ 0.1.
    "k1": ("barrel", NAN, 1.5),
    "k2": ([0.1], INF, -2.0),
    "p1": ("off", NAN, 0.2),
    "p2": (True, INF, -0.5),
    "k3": ("some", NAN, 3.0),
    # ArmFaults (feature_noise_px and noise_seed as free_camera's, above).
    "dropout_probability": ("often", NAN, 1.0),  # 1: never a frame seen.
    "occluded_disk": ("blue", INF, 4),  # The plate has disks 0–3.
    "occluded_fraction": ("half", NAN, 1.0),  # All of it: lost, not biased.
    "latency_frames": (1.5, INF, 4),
    # arm_eye_to_hand.Scenario.
    "X_WC": (3, SKIP, SKIP),  # A pose: Transform's cases.
    "X_CM_desired": (3, SKIP, SKIP),
    "X_CM_initial": (3, SKIP, SKIP),
    "jacobian": (3, SKIP, "hand"),  # A string: nothing to be non-finite.
    "extrinsics": (1, SKIP, SKIP),  # A mapping: Extrinsics' cases.
    # quadrotor_ibvs.Scenario and its QuadrotorParams.
    "params": (1, SKIP, SKIP),  # A mapping: QuadrotorParams' cases.
    "camera_tilt_deg": ("forward", NAN, 60.0),
    "hover_height": ("high", INF, 0.1),
    "yaw_deg": ("north", NAN, 270.0),
    "X_WB_initial": (3, SKIP, SKIP),  # A pose: Transform's cases.
    "derotation": ("yes please", SKIP, SKIP),  # A bool.
    "imu_noise_deg": ("some", INF, -1.0),
    "imu_bias_deg": (1.0, [NAN, 0.0, 0.0], [20.0, 0.0, 0.0]),
    "imu_seed": (1.5, INF, -1),
    "wind_force": ("gusty", [INF, 0.0, 0.0], SKIP),  # Any finite force.
    "mass": ("heavy", NAN, 0.0),
    "arm_length": ("long", INF, -0.1),
    "inertia": (0.001, [NAN, 0.0025, 0.0035], [0.0015, -0.0025, 0.0035]),
    "max_thrust": ("strong", NAN, 1.0),  # Below hover.
    "kF": ("one", INF, 0.0),
    "kM": ([0.02], NAN, SKIP),  # Any sign: the rotors' spin direction.
    "motor_time_constant": ("slow", INF, -0.01),
    # wheeled_base.Scenario.
    "base_law": (3, SKIP, "holonomic"),  # A string: nothing to be non-finite.
    "stop_heading_deg": ("small", NAN, -1.0),
    "polar_gains": ("fast", [NAN, 3.0, -1.0], [1.0, 3.0, 1.0]),  # k_β ≥ 0.
    "pan_gain": ("some", INF, -1.0),
    "park_radius": ("near", NAN, 0.01),  # ≥ stop_error.
    "initial_camera": ("there", [NAN, 0.0, 0.0], [-1.5, 0.0, 60.0]),
    "goal_distance": ("close", INF, 0.1),
    "wheel_radius": ("small", NAN, 0.0),
    "axle_width": ("wide", INF, -0.4),
    "pan_offset": ("off", NAN, SKIP),  # Any finite offset with the polar law.
    "mast_height": ("tall", INF, 0.2),
    "max_wheel_speed": ("fast", NAN, 0.0),
    "max_pan_rate": ("fast", NAN, 0.0),
    # Extrinsics.
    "source": (3, SKIP, "guessed"),  # A string: nothing to be non-finite.
    "error": (3, SKIP, SKIP),  # A pose: Transform's cases.
    "calibration_poses": (2.5, INF, 2),
    "calibration_spread_deg": ("wide", NAN, 90.0),
    "seed": (1.5, INF, -1),
    # PdGains.
    "kp": (4000, [NAN], [-1.0]),  # A list of 1 or 6 values, each ≥ 0.
    "kd": ("stiff", [INF] * 6, [1.0, 2.0]),
    # JointLimitStop.
    "margin_deg": ("one", NAN, 0.0),
    "window_steps": (10.5, INF, 0),
    "min_decrease": ("1%", NAN, 1.5),
    # LocalMinimumStop (window_steps and min_decrease as JointLimitStop's).
    "max_descent_ratio": ("small", INF, -1.0),
    # The scheme configs.
    "interaction": (3, SKIP, "median"),  # A string: nothing to be non-finite.
    "depth": ([1], SKIP, "sonar"),
    "planned_duration": ("long", INF, -1.0),
    "gain_vz": ("fast", NAN, 100.0),  # λ·period ≥ 2 at either diagram's period.
    "gain_wz": ([1.0], INF, 0.0),
    "gamma_I": ("high", NAN, 0.0),
    "gamma_P": (True, INF, -4.0),
    "X_LR": (3, SKIP, SKIP),  # A pose: Transform's cases.
    "numerical": (3, SKIP, SKIP),  # A mapping: NumericalInteraction's cases.
    # NumericalInteraction.
    "pattern": (3, SKIP, "random"),  # A string: nothing to be non-finite.
    "amplitude": ("big", NAN, 0.5),
    "num_probes": (6.5, INF, 5),
    "alpha": ("fast", NAN, 1.5),
    "min_motion": ("tiny", INF, -1.0),
    "initial": (3, SKIP, "somewhere"),
    "depth_scale": ("x2", NAN, 0.0),
    # Transform (every pose above), its Rpy and AngleAxis rotations.
    "base_frame": (3, SKIP, "world"),  # A string; a pose here takes none.
    "translation": ("up", NAN3, [1e17, 0.0, 0.0]),
    "rotation": (5, SKIP, {"_tag": "!Uniform"}),  # A random rotation.
    "deg": (["a", 0, 0], [0.0, NAN, 0.0], [0.0, 0.0, 720.0]),
    "angle_deg": ("thirty", INF, 1e17),
    "axis": ("z", [0.0, 0.0, NAN], [0.0, 0.0, 0.0]),
}
CATEGORIES = ("wrong type", "non-finite", "out of range")


def _record_options(kind):
    """The classes with fields that a field of type ``kind`` holds: the class, or
    the options of a union of such classes (the scheme configs, the rotations).
    None for a value: a number, a list, a union with a plain option (a vector)."""
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        options = [o for o in typing.get_args(kind) if o is not type(None)]
        return options if all(_fields(o) is not None for o in options) else None
    return [kind] if _fields(kind) is not None else None


def _fields(kind):
    if dataclasses.is_dataclass(kind):
        return {f.name: f.type for f in dataclasses.fields(kind)}
    fields = getattr(kind, "__fields__", None)
    return None if fields is None else {f.name: f.type for f in fields}


def _field_paths(schema, path=()):
    """(field name, path) for every field below ``schema``; a path is a tuple of
    (name, tag), the tag the union option the field lies in (or None)."""
    for name, kind in _fields(schema).items():
        yield name, path + ((name, None),)  # A mapping (a pose, a scheme) too.
        options = _record_options(kind) or ()
        tagged = len(options) > 1
        for option in options:
            tag = "!" + pretty_class_name(option) if tagged else None
            yield from _field_paths(option, path + ((name, tag),))


def _generated_cases():
    cases = []
    for diagram, module in MODULES.items():
        for name, path in _field_paths(module.Scenario):
            for category, value in zip(CATEGORIES, CASES.get(name, (SKIP,) * 3)):
                if value is not SKIP:
                    cases.append(pytest.param(
                        diagram, path, value,
                        id=f"{diagram}-{_dotted(path)}-{category.replace(' ', '_')}"))
    return cases


def _dotted(path):
    return ".".join(name for name, _ in path)


def _with_value(diagram, path, value):
    """The diagram's base YAML with ``value`` at ``path`` (a mapping on the way
    that is not of the path's tag is replaced by one that is)."""
    raw = yaml_load_data((DIAGRAMS / BASES[diagram]).read_text())
    parent = raw
    for name, tag in path[:-1]:
        child = parent.get(name)
        if not isinstance(child, dict) or (tag is not None and child.get("_tag") != tag):
            child = {} if tag is None else {"_tag": tag}
        parent[name] = child
        parent = child
    parent[path[-1][0]] = value
    return yaml_dump(raw)


def _refused(tmp_path, capsys, text, *words):
    """``drake-vs run`` of ``text`` exits 2 with one stderr line that holds every
    word, no traceback, no output folder. Returns the line."""
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    code = main(["run", str(scenario), "--out", str(out)])
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert code == 2, (code, captured.out[-300:], captured.err[-300:])
    assert len(lines) == 1 and lines[0].startswith("drake-vs: error: "), captured.err
    assert "Traceback" not in captured.err
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert not out.exists()
    return lines[0]


def test_every_field_has_cases():
    reached = {name for module in MODULES.values()
               for name, _ in _field_paths(module.Scenario)}
    assert {f.name for f in dataclasses.fields(ServoSettings)} <= reached
    assert reached - CASES.keys() == set(), "fields without cases"
    assert CASES.keys() - reached == set(), "cases of fields that are gone"
    for name, values in CASES.items():
        assert len(values) == 3 and values[0] is not SKIP, name  # A wrong type each.


@pytest.mark.parametrize("diagram, path, value", _generated_cases())
def test_a_bad_value_of_each_field_is_refused(tmp_path, capsys, diagram, path, value):
    # The line names the field: each name on its path (a pose's translation may be
    # "X_WO: translation must be finite", a list item "q_initial[2]: …").
    _refused(tmp_path, capsys, _with_value(diagram, path, value),
             *(name for name, _ in path))


def _sub(text, old, new):
    assert old in text, old
    return text.replace(old, new)


SQUARE = "[[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]"
TUTORIAL_SCHEME = "scheme: !IbvsPoints {interaction: current}"
ARM_SCHEME = "scheme: !IbvsPoints {interaction: current}"
TUTORIAL_AXIS = "axis: [0.19245008972987526, -0.19245008972987526, 0.9622504486493763]"


def _tutorial(scheme=None, points=None, extra=""):
    text = TUTORIAL
    if scheme is not None:
        text = _sub(text, TUTORIAL_SCHEME, f"scheme: {scheme}")
    if points is not None:
        text = _sub(text, f"target_points: {SQUARE}", f"target_points: {points}")
    return text + extra


SPECIFIC = {
    # The adaptive gain (a tagged option of ``gain``, beside a number).
    "adaptive_gain_fast": (_sub(TUTORIAL, "gain: 0.5", "gain: !Adaptive {gain_at_zero: fast}"),
                           "gain.gain_at_zero", "a number"),
    "adaptive_gain_order": (_sub(TUTORIAL, "gain: 0.5",
                                 "gain: !Adaptive {gain_at_zero: 0.3, gain_at_infinity: 0.4}"),
                            "gain.gain_at_zero", "gain_at_infinity"),
    "adaptive_gain_too_high": (_sub(TUTORIAL, "gain: 0.5", "gain: !Adaptive {gain_at_zero: 60}"),
                               "gain.gain_at_zero", "2/period"),
    "adaptive_slope_nan": (_sub(TUTORIAL, "gain: 0.5", "gain: !Adaptive {slope_at_zero: .nan}"),
                           "gain.slope_at_zero"),
    # 1. Type errors name the field.
    "gain_fast": (_sub(TUTORIAL, "gain: 0.5", "gain: fast"), "gain", "a number"),
    "max_steps_1.0e3": (_sub(TUTORIAL, "max_steps: 1000", "max_steps: 1.0e3"),
                        "max_steps", "an integer"),
    "max_steps_1000.0": (_sub(TUTORIAL, "max_steps: 1000", "max_steps: 1000.0"),
                         "max_steps", "an integer"),
    "image_size_320.5": (_sub(ARM, "image_size: [320, 240]", "image_size: [320.5, 240]"),
                         "image_size[0]", "an integer"),
    "stop_error_inf": (_sub(TUTORIAL, "stop_error: 1.0e-6", "stop_error: .inf"),
                       "stop_error", "finite"),
    "translation_of_2": (_sub(TUTORIAL, "X_CO_desired: {translation: [0, 0, 0.75]}",
                              "X_CO_desired: {translation: [0, 0.75]}"),
                         "X_CO_desired.translation", "3 numbers"),
    "scheme_gain_fast": (_tutorial("!Partitioned {gain_vz: fast}"), "scheme.gain_vz"),
    "scheme_interaction_number": (_tutorial("!IbvsPolar {interaction: 2}"),
                                  "scheme.interaction", "a string"),
    "pd_gains_kp_scalar": (ARM + "pd_gains: {kp: 4000}\n", "pd_gains.kp", "a list"),
    "pd_gains_kp_fast": (ARM + "pd_gains: {kp: [fast]}\n", "pd_gains.kp[0]"),
    # Within its bound, but the radius folds over inside the 45° image (r ≈ 0.7).
    "lens_distortion_folds": (ARM + "lens_distortion: {k1: -0.9}\n",
                              "lens_distortion.k1", "not invertible"),
    "rotation_not_tagged": (_sub(ARM, "rotation: !Rpy {deg: [0, 0, 180]}",
                                 "rotation: {deg: [0, 0, 180]}"), "X_WO.rotation.deg"),
    # 2. Keys given twice, at the top and in a tagged mapping.
    "gain_twice": (TUTORIAL + "gain: 0.7\n", "gain", "twice", "line 11", "line 4"),
    "scheme_field_twice": (_tutorial("!Partitioned {gain_vz: 0.5, gain_vz: 0.7}"),
                           "scheme.gain_vz", "twice", "line 3"),
    # 3. Resource bounds.
    "image_size_small": (_sub(ARM, "image_size: [320, 240]", "image_size: [320, 8]"),
                         "image_size[1]", "≥ 16"),
    "image_size_huge": (_sub(ARM, "image_size: [320, 240]", "image_size: [5000, 5000]"),
                        "image_size", "4096×4096"),
    "image_size_int64": (_sub(ARM, "image_size: [320, 240]",
                              "image_size: [100000000000, 240]"), "image_size"),
    "camera_width_int64": (TUTORIAL + "camera: {width: 100000000000}\n", "camera"),
    "time_step_tiny": (_sub(ARM, "time_step: 2.0e-3", "time_step: 1.0e-5"),
                       "time_step", "0.0001"),
    "time_step_over_period": (_sub(ARM, "time_step: 2.0e-3", "time_step: 0.05"),
                              "time_step", "period"),
    "max_steps_huge": (_sub(TUTORIAL, "max_steps: 1000", "max_steps: 10000000"),
                       "max_steps", "1000000"),
    "fov_0": (_sub(ARM, "fov_y_deg: 45.0", "fov_y_deg: 0"), "fov_y_deg"),
    "fov_180": (TUTORIAL + "camera: {fov_y_deg: 180}\n", "camera.fov_y_deg", "170"),
    "period_long": (_sub(TUTORIAL, "period: 0.04", "period: 5"), "period", "1 s"),
    "position_limit_time_constant_long": (ARM + "position_limit_time_constant: 1000\n",
                                          "position_limit_time_constant", "10 s"),
    # 4. Nonsense.
    "zero_axis": (_sub(TUTORIAL, TUTORIAL_AXIS, "axis: [0, 0, 0]"),
                  "X_CO_initial.rotation.axis", "non-zero"),
    "zero_axis_arm": (_sub(ARM, "rotation: !Rpy {deg: [0, 0, 180]}",
                           "rotation: !AngleAxis {angle_deg: 30, axis: [0, 0, 0]}"),
                      "X_WO.rotation.axis"),
    "divergence_depth_ratio_1": (TUTORIAL + "divergence_depth_ratio: 1.0\n",
                                 "divergence_depth_ratio", "> 1"),
    "divergence_depth_ratio_half": (ARM + "divergence_depth_ratio: 0.5\n",
                                    "divergence_depth_ratio"),
    "three_identical_points": (_tutorial(points="[[0, 0, 0], [0, 0, 0], [0, 0, 0]]"),
                               "target_points", "coincide"),
    "two_points_coincide": (_tutorial(points="[[-0.1, -0.1, 0], [0.1, 0.1, 0], "
                                             "[0.1, 0.1, 0], [-0.1, 0.1, 0]]"),
                            "target_points", "points 1 and 2"),
    "collinear_points": (_tutorial(points="[[-0.1, 0, 0], [0, 0, 0], [0.1, 0, 0]]"),
                         "target_points", "line"),
    "far_points": (_tutorial("!PbvsCto {}", points="[[1.0e4, 0, 0]]"), "target_points"),
    "X_WC_initial_1e17": (TUTORIAL + "X_WC_initial: {translation: [1.0e+17, 0, 0]}\n",
                          "X_WC_initial.translation", "1000 m"),
    "X_WO_base_frame": (_sub(ARM, "X_WO: {translation", "X_WO: {base_frame: world, "
                                                        "translation"),
                        "X_WO.base_frame"),
    "gain_period_2": (_sub(TUTORIAL, "gain: 0.5", "gain: 50"), "gain", "< 2/period"),
    "gain_1e308": (_sub(TUTORIAL, "gain: 0.5", "gain: 1e308"), "gain", "diverges"),
    "arm_gain_period_2": (_sub(ARM, "gain: 3.0", "gain: 61"), "gain"),
    "gain_vz_period_2": (_tutorial("!Partitioned {gain_vz: 50}"), "scheme.gain_vz"),
    "moments_2_points": (_tutorial("!IbvsMoments {}", "[[-0.1, -0.1, 0], [0.1, -0.1, 0]]"),
                         "target_points", "ibvs_moments", "at least 3"),
    "moments_collinear": (_tutorial("!IbvsMoments {}",
                                    "[[-0.1, 0, 0], [0, 0, 0], [0.1, 0, 0]]"),
                          "target_points", "line"),
    "ellipse_4_points": (_tutorial("!IbvsEllipse {}", SQUARE), "target_points",
                         "ibvs_ellipse", "at least 5"),
    "ellipse_hyperbola": (_tutorial("!IbvsEllipse {}",
                                    "[[0.1, 0.1, 0], [0.2, 0.05, 0], [0.05, 0.2, 0], "
                                    "[-0.1, -0.1, 0], [-0.2, -0.05, 0], [-0.05, -0.2, 0]]"),
                          "target_points", "no ellipse"),
    "homography_3_points": (_tutorial("!Hybrid25dHomography {}",
                                      "[[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0]]"),
                            "target_points", "at least 4"),
    "homography_not_planar": (_tutorial("!Hybrid25dHomography {}",
                                        "[[-0.1, -0.1, 0], [0.1, -0.1, 0.05], "
                                        "[0.1, 0.1, 0], [-0.1, 0.1, 0]]"),
                              "target_points", "plane"),
    "homography_three_in_a_line": (_tutorial("!Hybrid25dHomography {}",
                                             "[[-0.1, -0.1, 0], [0.1, -0.1, 0], "
                                             "[0.1, 0.1, 0], [0, -0.1, 0]]"),
                                   "target_points", "line"),
    "ibvs_points_2_points": (_tutorial(points="[[-0.1, -0.1, 0], [0.1, -0.1, 0]]"),
                             "target_points", "at least 3"),
    "partitioned_2_points": (_tutorial("!Partitioned {}",
                                       "[[-0.1, -0.1, 0], [0.1, -0.1, 0]]"),
                             "target_points"),
    "lines_1_point": (_tutorial("!IbvsLines {}", "[[0.05, 0, 0]]"), "target_points"),
    "too_many_points": (_tutorial(points=str([[0.001 * i, 0.002 * (i % 7), 0]
                                              for i in range(101)])),
                        "target_points", "at most 100"),
    "polar_point_at_the_principal_point": (
        _tutorial("!IbvsPolar {}", "[[0, 0, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], "
                                   "[-0.1, 0.1, 0]]"), "X_CO_desired", "principal point"),
    "stereo_right_camera_behind": (
        _tutorial("!IbvsStereo {X_LR: {translation: [0.1, 0, 0], rotation: !Rpy "
                  "{deg: [0, 180, 0]}}}"), "scheme.X_LR", "behind"),
    "q_initial_outside_limits": (_sub(ARM, "q_initial: [0.14153788419716196",
                                      "q_initial: [3.5"),
                                 "q_initial[0]", "joint1", "-170", "170"),
    "random_pose": (_sub(ARM, "X_WO: {translation: [0.48, 0.0, 0.005]",
                         "X_WO: {translation: !UniformVector {min: [0.4, 0, 0], "
                         "max: [0.5, 0, 0]}"), "X_WO", "random"),
    # 5. A moving target and the tracking laws (issue 11).
    "waypoints_out_of_order": (TUTORIAL + "duration: 2.0\ntarget: !Waypoints {times: "
                               "[0, 2, 1], poses: [{}, {}, {}]}\n", "target.times[2]",
                               "strictly increasing"),
    "waypoints_one_point": (TUTORIAL + "duration: 2.0\ntarget: !Waypoints {times: [0], "
                            "poses: [{}]}\n", "target.times", "≥ 2"),
    "frequency_zero": (TUTORIAL + "duration: 2.0\ntarget: !Sinusoid {amplitude: "
                       "[0.01, 0, 0, 0, 0, 0], frequency_hz: 0}\n",
                       "target.frequency_hz", "> 0"),
    "frequency_negative": (ARM + "duration: 2.0\ntarget: !Sinusoid {amplitude: "
                           "[0.01, 0, 0, 0, 0, 0], frequency_hz: -1}\n",
                           "target.frequency_hz"),
    "twist_nan": (TUTORIAL + "duration: 2.0\ntarget: !ConstantVelocity {twist: "
                  "[.nan, 0, 0, 0, 0, 0]}\n", "target.twist"),
    "integral_gain_negative": (TUTORIAL + "tracking: !Integral {gain: -0.1}\n",
                               "tracking.gain", "≥ 0"),
    "integral_gain_unstable": (TUTORIAL + "tracking: !Integral {gain: 200}\n",
                               "tracking.gain", "unstable"),
    "moving_target_without_duration": (TUTORIAL + "target: !ConstantVelocity {twist: "
                                       "[0.01, 0, 0, 0, 0, 0]}\n", "duration", "> 0"),
    "steady_window_over_duration": (TUTORIAL + "duration: 2.0\nsteady_window: 3.0\n",
                                    "steady_window", "duration"),
    "tracking_with_its_own_law": (_tutorial("!Partitioned {}") + "tracking: "
                                  "!FiniteDifference {}\n", "tracking", "partitioned"),
    "tracking_with_lqg": (_sub(TUTORIAL, "gain: 0.5", "gain: 0.5\nlaw: !Lqg {}")
                          + "tracking: !Kalman {}\n", "tracking", "Proportional"),
    "arm_path_out_of_reach": (ARM + "duration: 6.0\ntarget: !ConstantVelocity {twist: "
                              "[0.3, 0, 0, 0, 0, 0]}\n", "target", "cannot reach", "t = "),
    "arm_path_too_fast": (ARM + "duration: 1.0\ntarget: !Sinusoid {amplitude: "
                          "[0, 0, 0, 0, 0, 0.5], frequency_hz: 5}\n", "target",
                          "velocity limit"),
    "occlusion_point_7": (TUTORIAL + "occlusion: {start: 1, duration: 1, points: [7]}\n",
                          "occlusion.points[0]"),
    # 6. The under-actuated robots (issue 13).
    "redundancy_without_pan_offset": (
        _sub((DIAGRAMS / "wheeled_base_redundancy.yaml").read_text(), "pan_offset: 0.2",
             "pan_offset: 0.0"), "pan_offset", "redundancy"),
    "quadrotor_thrust_below_hover": (
        (DIAGRAMS / "quadrotor_ibvs.yaml").read_text() + "params: {max_thrust: 1.0}\n",
        "params.max_thrust"),
    "quadrotor_pad_out_of_view": (
        _sub((DIAGRAMS / "quadrotor_ibvs.yaml").read_text(),
             "X_WB_initial: {translation: [0.5, 0.0, 1.53]",
             "X_WB_initial: {translation: [3.0, 0.0, 1.53]"), "X_WB_initial"),
    # 7. max_wall_s.
    "max_wall_s_zero": (TUTORIAL + "max_wall_s: 0\n", "max_wall_s", "positive"),
    "max_wall_s_negative": (ARM + "max_wall_s: -1\n", "max_wall_s"),
    "max_wall_s_nan": (TUTORIAL + "max_wall_s: .nan\n", "max_wall_s"),
    "max_wall_s_word": (TUTORIAL + "max_wall_s: soon\n", "max_wall_s", "a number"),
}


@pytest.mark.parametrize("text, words", [pytest.param(c[0], c[1:], id=k)
                                         for k, c in SPECIFIC.items()])
def test_the_issue_cases_are_refused(tmp_path, capsys, text, words):
    _refused(tmp_path, capsys, text, *words)


@pytest.mark.parametrize("diagram, text", [
    ("free_camera", TUTORIAL + "max_wall_s: .inf\n"),
    ("free_camera", TUTORIAL + "max_wall_s: 60\n"),
    ("arm_ibvs", ARM + "max_wall_s: 1.5\n"),
    # What PyYAML reads as a string (no dot, no exponent sign), a float field takes.
    ("free_camera", _sub(TUTORIAL, "stop_error: 1.0e-6", "stop_error: 1e-6")),
    # Drake's tags and a merge key pass the duplicate-key check.
    ("free_camera", _sub(TUTORIAL, "X_CO_desired: {translation: [0, 0, 0.75]}",
                         "_goal: &goal {translation: [0, 0, 0.75]}\n"
                         "X_CO_desired: {<<: *goal, rotation: !Rpy {deg: [0, 0, 0]}}")),
    # A tagged rotation with a !Deterministic angle.
    ("arm_ibvs", _sub(ARM, "rotation: !Rpy {deg: [0, 0, 180]}",
                      "rotation: !AngleAxis {angle_deg: !Deterministic {value: 180}, "
                      "axis: [0, 0, 1]}")),
])
def test_good_values_near_the_bounds_load_and_resolve(diagram, text):
    module = MODULES[diagram]
    scenario = module.load_scenario(data=text)
    module.resolve(scenario)


def test_max_wall_s_is_a_servo_setting():
    assert ServoSettings().max_wall_s == math.inf
    for module in MODULES.values():
        assert module.Scenario().max_wall_s == math.inf
    scenario = free_camera.load_scenario(data=TUTORIAL + "max_wall_s: 2.5\n")
    assert scenario.max_wall_s == 2.5


def test_every_shipped_scenario_stays_within_the_bounds():
    for path in sorted(DIAGRAMS.glob("*.yaml")):
        module = MODULES[yaml_load_data(path.read_text())["diagram"]]
        module.resolve(module.load_scenario(filename=path))


@pytest.mark.parametrize("text, word", [
    (_sub(TUTORIAL, "gain: 0.5", "gain: fast"), "gain"),         # refused at load
    (_sub(TUTORIAL, "gain: 0.5", "gain: 50"), "gain"),           # refused in resolve
    (_sub(ARM, "fov_y_deg: 45.0", "fov_y_deg: 179"), "fov_y_deg"),
])
def test_out_of_process_one_line_and_no_traceback(tmp_path, text, word):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    result = subprocess.run(
        [sys.executable, "-m", "drake_vs", "run", str(scenario), "--out", str(out)],
        capture_output=True, text=True, timeout=120, cwd=REPO)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("drake-vs: error: "), result.stderr
    assert word in lines[0] and "Traceback" not in result.stderr
    assert result.stdout == "" and not out.exists()


def test_the_line_numbers_of_a_duplicated_key_are_right():
    text = "diagram: free_camera\ngain: 0.5\nperiod: 0.04\ngain: 0.6\n"
    with pytest.raises(ValueError, match=r"^scenario: line 4: gain: given twice "
                                         r"\(first on line 2\)"):
        free_camera.load_scenario(data=text)
    assert np.isclose(free_camera.load_scenario(data=text[:-10]).gain, 0.5)
