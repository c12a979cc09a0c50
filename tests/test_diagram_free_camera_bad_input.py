"""The scenario layer (diagrams/free_camera.py): bad scenarios are refused by
``load_scenario`` or ``build`` with a ValueError naming the field (a scheme
config's as ``scheme.<field>``), and bad runs end cleanly."""

import copy
import dataclasses
import math
import re

import numpy as np
import pytest
from pydrake.common.schema import Transform
from pydrake.systems.sensors import CameraInfo

from drake_vs.diagrams.arm_ibvs import load_scenario as arm_load_scenario
from drake_vs.diagrams.free_camera import (
    CameraIntrinsics,
    build,
    load_scenario,
    simulate,
)
from drake_vs.loops import scheme_configs as sc
from fixtures_paths import DIAGRAMS

TUTORIAL = DIAGRAMS / "free_camera_tutorial.yaml"
ROT180_CURRENT = DIAGRAMS / "free_camera_rot180_current.yaml"
ROT90_DESIRED = DIAGRAMS / "free_camera_rot90_desired.yaml"
# The tutorial's scheme line, which the YAML cases below rewrite.
TUTORIAL_SCHEME = "scheme: !IbvsPoints {interaction: current}"

V_COLUMNS = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _tutorial():
    return load_scenario(filename=TUTORIAL)


def _with_translation(transform, translation):
    transform = copy.deepcopy(transform)
    transform.translation = np.asarray(translation, dtype=float)
    return transform


def _assert_build_refuses(scenario, field):
    with pytest.raises(ValueError, match=rf"\b{re.escape(field)}\b") as info:
        build(scenario)
    return str(info.value)


def _assert_yaml_refused(text, field):
    """The YAML ``text`` is refused, when loaded or built, naming ``field``."""
    with pytest.raises(ValueError, match=rf"\b{re.escape(field)}\b") as info:
        build(load_scenario(data=text))
    return str(info.value)


def _tutorial_with_scheme(scheme_line):
    text = TUTORIAL.read_text()
    assert TUTORIAL_SCHEME in text
    return text.replace(TUTORIAL_SCHEME, scheme_line)


# ------------------------------------------------------------------ the baseline


def test_tutorial_builds():
    scenario = _tutorial()
    assert scenario.scheme == sc.IbvsPoints(
        interaction="current", depth="measured", planned_duration=0.0)
    assert scenario.scheme.name == "ibvs_points"
    built = build(scenario)
    for name in ("camera_twist", "status", "error", "features", "X_CO", "visibility"):
        built.diagram.GetOutputPort(name)
    assert built.goal.s_star.shape == (8,) and built.goal.Z_star.shape == (4,)
    np.testing.assert_allclose(built.goal.Z_star, 0.75)
    assert (built.camera.width, built.camera.height) == (640, 480)


# ------------------------------------------------------------------ one bad field each


@pytest.mark.parametrize("field, value", [
    ("gain", 0.0),
    ("gain", -1.0),
    ("gain", math.nan),
    ("gain", math.inf),
    ("period", 0.0),
    ("period", -0.04),
    ("period", math.nan),
    ("max_steps", 0),
    ("max_steps", -3),
    ("stop_error", -1.0),
    ("stop_error", math.nan),
    ("max_linear_speed", 0.0),
    ("max_angular_speed", -1.0),
    ("divergence_depth_ratio", 0.0),
])
def test_bad_scalar_field(field, value):
    _assert_build_refuses(dataclasses.replace(_tutorial(), **{field: value}), field)


@pytest.mark.parametrize("scheme, field", [
    (sc.IbvsPoints(interaction="median"), "scheme.interaction"),
    (sc.IbvsPoints(depth="sonar"), "scheme.depth"),
    (sc.IbvsPoints(planned_duration=-1.0), "scheme.planned_duration"),
    (sc.IbvsPoints(planned_duration=math.inf), "scheme.planned_duration"),
    (sc.IbvsPoints(planned_duration=math.nan), "scheme.planned_duration"),
    (sc.Partitioned(gain_vz=0.0), "scheme.gain_vz"),
    (sc.Partitioned(gain_wz=-0.5), "scheme.gain_wz"),
    (sc.Partitioned(gain_vz=math.inf), "scheme.gain_vz"),
    (sc.Switching(gamma_I=math.nan), "scheme.gamma_I"),
    (sc.Switching(gamma_P=-1.0), "scheme.gamma_P"),
    (sc.Switching(interaction="median"), "scheme.interaction"),
    (sc.IbvsPolar(interaction="nearest"), "scheme.interaction"),
    (sc.IbvsSpherical(interaction=""), "scheme.interaction"),
    (sc.IbvsUvz(interaction="median"), "scheme.interaction"),
    (sc.IbvsLines(interaction="median"), "scheme.interaction"),
    (sc.IbvsMoments(interaction="median"), "scheme.interaction"),
    (sc.IbvsStereo(interaction="median"), "scheme.interaction"),
    (sc.IbvsStereo(X_LR=Transform(translation=[math.nan, 0.0, 0.0])), "scheme.X_LR"),
])
def test_bad_scheme_config_field(scheme, field):
    message = _assert_build_refuses(dataclasses.replace(_tutorial(), scheme=scheme),
                                    field)
    assert message.startswith(field + ":"), message


@pytest.mark.parametrize("scheme", ["ibvs_points", "ibvs_ellipses", "", None])
def test_scheme_that_is_not_a_scheme_config(scheme):
    message = _assert_build_refuses(dataclasses.replace(_tutorial(), scheme=scheme),
                                    "scheme")
    assert message.startswith("scheme: expected a scheme config"), message


def test_old_scheme_names_get_the_tag_they_mean_now():
    # The arm's old hybrid_25d was the homography one; the free camera's is not.
    arm = "diagram: arm_ibvs\nscheme: hybrid_25d\n"
    with pytest.raises(ValueError, match=r"!Hybrid25dHomography \{\}"):
        arm_load_scenario(data=arm)
    with pytest.raises(ValueError, match=r"!Hybrid25d \{\}"):
        load_scenario(data="diagram: free_camera\nscheme: hybrid_25d\n")


def test_unknown_field_of_a_scheme_config_names_the_scheme():
    with pytest.raises(ValueError, match=r"scheme\.planned_duration: !PbvsCto has no "
                                         r"field 'planned_duration' \(its fields: none\)"):
        load_scenario(data="diagram: free_camera\nscheme: !PbvsCto {planned_duration: 2}\n")
    with pytest.raises(ValueError, match=r"scheme\.gain: !Partitioned has no field "
                                         r"'gain' \(its fields: gain_vz, gain_wz\)"):
        load_scenario(data="diagram: free_camera\nscheme: !Partitioned {gain: 2}\n")


@pytest.mark.parametrize("points", [
    [[-0.1, -0.1, 0.0], [0.1, -0.1], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]],  # 2 coordinates
    [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]],                  # all 2-D
    [[-0.1, -0.1, 0.0, 1.0], [0.1, -0.1, 0.0, 1.0], [0.1, 0.1, 0.0, 1.0]],  # 4 coordinates
    [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0]],                                 # 2 points, IBVS
    [[-0.1, -0.1, 0.0], [0.1, math.nan, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]],
    [[-0.1, -0.1, 0.0], [0.1, -0.1, math.inf], [0.1, 0.1, 0.0]],
    [],
])
def test_bad_target_points(points):
    _assert_build_refuses(dataclasses.replace(_tutorial(), target_points=points),
                          "target_points")


def test_nan_target_points_from_yaml():
    text = TUTORIAL.read_text().replace("[0.1, 0.1, 0]", "[0.1, .nan, 0]")
    assert ".nan" in text
    _assert_build_refuses(load_scenario(data=text), "target_points")


def test_two_points_are_enough_to_build_pbvs():
    # The 3-point minimum is IBVS's; a PBVS scheme on the same points builds.
    scenario = dataclasses.replace(
        _tutorial(), scheme=sc.PbvsCto(),
        target_points=[[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0]])
    build(scenario)


def test_nan_translation_in_initial_pose():
    scenario = _tutorial()
    scenario = dataclasses.replace(scenario, X_CO_initial=_with_translation(
        scenario.X_CO_initial, [math.nan, -0.1, 1.0]))
    _assert_build_refuses(scenario, "X_CO_initial")


def test_nan_translation_in_desired_pose():
    scenario = _tutorial()
    scenario = dataclasses.replace(scenario, X_CO_desired=_with_translation(
        scenario.X_CO_desired, [0.0, math.nan, 0.75]))
    _assert_build_refuses(scenario, "X_CO_desired")


def test_target_behind_camera_at_start():
    scenario = _tutorial()
    scenario = dataclasses.replace(scenario, X_CO_initial=_with_translation(
        scenario.X_CO_initial, [0.15, -0.1, -1.0]))
    message = _assert_build_refuses(scenario, "X_CO_initial")
    assert "behind" in message


def test_target_point_outside_image_at_start():
    # Independently: with no rotation, point (0.1, ·, 0) at x_CO = 0.7, Z = 1 projects
    # to u = c_u + f_x · 0.8, right of the 640-pixel-wide image.
    info = CameraInfo(640, 480, math.radians(60.0))
    assert info.center_x() + info.focal_x() * 0.8 > 639.5
    assert info.center_x() + info.focal_x() * 0.6 < 639.5  # the others are inside
    text = TUTORIAL.read_text()
    start = text.index("X_CO_initial:")
    end = text.index("\n", start)
    text = text[:start] + "X_CO_initial: {translation: [0.7, 0.0, 1.0]}" + text[end:]
    message = _assert_build_refuses(load_scenario(data=text), "X_CO_initial")
    assert "outside" in message and "behind" not in message


def test_target_point_outside_image_at_desired_pose():
    scenario = _tutorial()
    scenario = dataclasses.replace(scenario, X_CO_desired=_with_translation(
        scenario.X_CO_desired, [0.0, 0.6, 0.75]))
    _assert_build_refuses(scenario, "X_CO_desired")


@pytest.mark.parametrize("camera, word", [
    (CameraIntrinsics(width=0), "width"),
    (CameraIntrinsics(height=0), "height"),
    (CameraIntrinsics(width=-640), "width"),
    (CameraIntrinsics(fov_y_deg=0.0), "fov_y_deg"),
    (CameraIntrinsics(fov_y_deg=180.0), "fov_y_deg"),
    (CameraIntrinsics(fov_y_deg=math.nan), "fov_y_deg"),
])
def test_bad_camera(camera, word):
    message = _assert_build_refuses(dataclasses.replace(_tutorial(), camera=camera), "camera")
    assert word in message


def test_bad_camera_from_yaml():
    text = TUTORIAL.read_text() + "camera: {width: 0, height: 480, fov_y_deg: 60}\n"
    message = _assert_build_refuses(load_scenario(data=text), "camera")
    assert "width" in message


@pytest.mark.parametrize("tag", ["PbvsCto", "Partitioned", "IbvsPolar", "Hybrid25d"])
def test_planning_is_refused_for_schemes_it_does_not_apply_to(tag):
    # Only !IbvsPoints has a planned_duration: elsewhere it is an unknown key.
    _assert_yaml_refused(_tutorial_with_scheme(f"scheme: !{tag} {{planned_duration: 2.0}}"),
                         "planned_duration")


@pytest.mark.parametrize("old, new, field", [
    ("gain: 0.5", "gain: 0", "gain"), ("gain: 0.5", "gain: -1", "gain"),
    ("gain: 0.5", "gain: .nan", "gain"),
    ("period: 0.04", "period: 0", "period"), ("period: 0.04", "period: -0.04", "period"),
    ("period: 0.04", "period: .nan", "period"),
    ("max_steps: 1000", "max_steps: 0", "max_steps"),
    ("stop_error: 1.0e-6", "stop_error: -1", "stop_error"),
    (TUTORIAL_SCHEME, "scheme: !IbvsPoints {interaction: nearest}", "scheme.interaction"),
    (TUTORIAL_SCHEME, "scheme: !IbvsPoints {depth: sonar}", "scheme.depth"),
    (TUTORIAL_SCHEME, "scheme: !IbvsPoints {planned_duration: -1}",
     "scheme.planned_duration"),
    (TUTORIAL_SCHEME, "scheme: !Partitioned {gain_vz: 0}", "scheme.gain_vz"),
    (TUTORIAL_SCHEME, "scheme: !Partitioned {gain_wz: .nan}", "scheme.gain_wz"),
    (TUTORIAL_SCHEME, "scheme: !Switching {gamma_I: -1}", "scheme.gamma_I"),
    (TUTORIAL_SCHEME, "scheme: !Switching {gamma_P: 0}", "scheme.gamma_P"),
    (TUTORIAL_SCHEME, "scheme: !IbvsStereo {X_LR: {translation: [.nan, 0, 0]}}",
     "scheme.X_LR"),
    (TUTORIAL_SCHEME, "scheme: !IbvsPhotometric {}", "scheme"),
])
def test_bad_field_from_yaml(old, new, field):
    text = TUTORIAL.read_text()
    assert old in text
    _assert_yaml_refused(text.replace(old, new), field)


# Each field that moved from the top level into a scheme config, a valid value for
# it there, and the tag the refusal points to.
MOVED_FIELDS = [
    ("interaction", "mean", "IbvsPoints"),
    ("depth", "desired", "IbvsPoints"),
    ("planned_duration", "4.0", "IbvsPoints"),
    ("gain_vz", "0.5", "Partitioned"),
    ("gain_wz", "0.5", "Partitioned"),
    ("gamma_I", "1.0", "Switching"),
    ("gamma_P", "4.0", "Switching"),
    ("X_LR", "{translation: [0.1, 0, 0]}", "IbvsStereo"),
]


@pytest.mark.parametrize("field, value, tag", MOVED_FIELDS)
def test_top_level_field_that_moved_into_the_scheme_is_refused(field, value, tag):
    text = TUTORIAL.read_text() + f"{field}: {value}\n"
    with pytest.raises(ValueError, match=rf"'{re.escape(field)}'") as info:
        load_scenario(data=text)
    message = str(info.value)
    assert "scheme" in message and f"!{tag}" in message, message


@pytest.mark.parametrize("field, value, tag", MOVED_FIELDS)
def test_moved_field_is_accepted_in_its_scheme_config(field, value, tag):
    # The counterpart: the same field and value where it lives now load and build.
    scenario = load_scenario(data=_tutorial_with_scheme(f"scheme: !{tag} {{{field}: {value}}}"))
    assert type(scenario.scheme).__name__ == tag
    build(scenario)


def test_top_level_moved_field_is_refused_from_a_file(tmp_path):
    path = tmp_path / "old.yaml"
    path.write_text(TUTORIAL.read_text() + "gamma_P: 4.0\n")
    with pytest.raises(ValueError, match="'gamma_P'") as info:
        load_scenario(filename=path)
    assert str(path) in str(info.value) and "scheme" in str(info.value)


@pytest.mark.parametrize("config", sc.SCHEME_CONFIGS, ids=lambda c: c.name)
def test_scheme_given_by_its_old_name_is_refused(config):
    with pytest.raises(ValueError, match=r"\bscheme\b") as info:
        load_scenario(data=_tutorial_with_scheme(f"scheme: {config.name}"))
    # The message points to the tag that replaces the name.
    assert f"!{config.__name__}" in str(info.value)


@pytest.mark.parametrize("line", ["scheme: !Foo {}", "scheme: !ibvs_points {}",
                                  "scheme: !IbvsPoint {}"])
def test_unknown_scheme_tag_is_refused(line):
    with pytest.raises(ValueError, match=r"\bscheme\b"):
        load_scenario(data=_tutorial_with_scheme(line))


def test_unknown_key_in_a_scheme_config():
    with pytest.raises(ValueError, match="gian_vz"):
        load_scenario(data=_tutorial_with_scheme("scheme: !Partitioned {gian_vz: 0.5}"))


def test_unknown_yaml_key():
    text = TUTORIAL.read_text() + "gian: 0.5\n"
    with pytest.raises(ValueError, match="gian"):
        load_scenario(data=text)


def test_unknown_nested_yaml_key():
    text = TUTORIAL.read_text() + "camera: {width: 640, heigth: 480}\n"
    with pytest.raises(ValueError, match="heigth"):
        load_scenario(data=text)


# ------------------------------------------------------------------ bad runs


def _image_bounds():
    info = CameraInfo(640, 480, math.radians(60.0))  # the scenarios' default camera
    return info.width(), info.height()


def _points_inside(trace):
    """Per row, whether every target point is in front of the camera and inside the
    image (pixel centres at integers, so the image spans [−0.5, size − 0.5])."""
    width, height = _image_bounds()
    u = trace[trace.columns_with_prefix("u")]
    v = trace[trace.columns_with_prefix("v")]
    Z = trace[trace.columns_with_prefix("Z")]
    return np.all((Z > 0) & (u >= -0.5) & (u <= width - 0.5)
                  & (v >= -0.5) & (v <= height - 0.5), axis=1)


def _check_features_lost_run(scenario):
    result = simulate(scenario)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "features_lost"
    inside = _points_inside(trace)
    assert not inside[-1], "the run stopped without a point leaving the image"
    assert np.all(inside[:-1]), "the loss was not reported at the first step it happened"
    v = trace[V_COLUMNS]
    assert not np.any(np.isnan(v))
    np.testing.assert_array_equal(v[-1], np.zeros(6))  # no command once features are lost
    assert summary["steps"] == len(trace) < scenario.max_steps
    return trace


def test_huge_gain_loses_features():
    # λ T = 1.6 on the tutorial: the discrete loop overshoots out of the image.
    scenario = dataclasses.replace(_tutorial(), gain=40.0, period=0.04)
    _check_features_lost_run(scenario)


def test_large_rotation_with_desired_interaction_loses_features():
    # 150° about the optical axis, target shifted toward the image border, L̂ = L(s*):
    # the camera retreats and translates, and the points leave the image.
    text = ROT90_DESIRED.read_text()
    old = "X_CO_initial: {translation: [0, 0, 0.75], rotation: !AngleAxis {angle_deg: 90,"
    assert old in text
    text = text.replace(old, "X_CO_initial: {translation: [0.3, 0, 0.75],"
                             " rotation: !AngleAxis {angle_deg: 150,")
    scenario = load_scenario(data=text)
    assert scenario.scheme == sc.IbvsPoints(interaction="desired")
    build(scenario)  # valid at the start
    _check_features_lost_run(scenario)


def test_rot180_current_retreats_along_the_optical_axis_until_diverged():
    # Handbook of Robotics ch. 34 (34.2.3, Fig. 34.5): a pure 180° turn about the
    # optical axis is the classical failure of IBVS on points. The points sit at
    # s = −(Z*/Z) s*, so e = s − s* = (1 + Z/Z*) s lies in the range of L_e's v_z
    # column (s/Z) alone: with L̂ = L_e, v = −λ L̂⁺e is a pure translation along
    # the optical axis, v_z = −λ Z (Z + Z*)/Z*, and never a rotation (the ω_z column
    # (y, −x) is orthogonal to e). The camera retreats, ever faster (Ż ≈ λZ²/Z*,
    # an infinite depth in finite time), and e never vanishes, so the run neither
    # converges nor reaches max_steps: it deterministically ends "diverged" at the
    # first sample deeper than divergence_depth_ratio × Z* (20 × 0.75 m), after
    # Z_{k+1} = Z_k − v_z,k T, the free camera's exact step (36 samples).
    scenario = load_scenario(filename=ROT180_CURRENT)
    assert scenario.scheme == sc.IbvsPoints(interaction="current")
    gain, period = scenario.gain, scenario.period
    Z_star = float(scenario.X_CO_desired.translation[2])
    assert Z_star == float(scenario.X_CO_initial.translation[2])
    depths = [Z_star]
    while depths[-1] <= scenario.divergence_depth_ratio * Z_star:
        depths.append(depths[-1] + period * gain * depths[-1] * (depths[-1] + Z_star)
                      / Z_star)
    result = simulate(scenario)
    trace, summary = result.trace, result.summary
    assert summary["status"] == "diverged"
    assert summary["steps"] == len(trace) == len(depths) == 36
    assert np.all(np.isfinite(trace.data))  # It ends cleanly.
    # The target's depth follows the recursion, the same for all four points, and
    # the camera stays on the axis: it only retreats.
    Z = trace["X_CO_z"]
    np.testing.assert_allclose(Z, depths, rtol=1e-9, atol=0)
    np.testing.assert_allclose(trace[trace.columns_with_prefix("Z")], np.tile(
        Z[:, None], 4), rtol=1e-9, atol=0)
    np.testing.assert_allclose(summary["max_depth"], Z[-1], rtol=1e-9, atol=0)
    np.testing.assert_allclose(trace[["X_CO_x", "X_CO_y"]], 0.0, rtol=0, atol=1e-9)
    # The twist is v_z = −λ Z (Z + Z*)/Z* alone.
    vz = trace["vz"]
    np.testing.assert_allclose(vz, -gain * Z * (Z + Z_star) / Z_star, rtol=1e-9, atol=0)
    np.testing.assert_allclose(trace[["vx", "vy"]] / vz[:, None], 0.0, rtol=0,
                               atol=1e-9)
    np.testing.assert_allclose(trace[["wx", "wy", "wz"]], 0.0, rtol=0, atol=1e-9)
    # No rotation is induced: the target stays turned by π about the optical axis
    # (θu at π has either sign: compare magnitudes).
    tu = trace[["X_CO_tux", "X_CO_tuy", "X_CO_tuz"]]
    np.testing.assert_allclose(np.linalg.norm(tu, axis=1), math.pi, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.abs(tu[:, 2]), math.pi, rtol=0, atol=1e-9)
