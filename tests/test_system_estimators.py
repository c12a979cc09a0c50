"""PoseEstimator (PnP) and HomographyEstimator as systems, against the poses that
generated their input images."""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import DiagramBuilder, PortDataType
from pydrake.systems.primitives import ConstantVectorSource

from drake_vs.estimation import EstimationStatus, estimate_pose_pnp
from drake_vs.features.points import project_points
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.spatial import theta_u_from_rotation
from drake_vs.systems.estimators import HomographyEstimator, PoseEstimator

X_CO = RigidTransform(RollPitchYaw(math.pi + 0.2, -0.15, 0.9), [0.04, -0.03, 0.7])
X_CdO = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.0), [0.0, 0.0, 0.55])


def _fix(system, s, visibility=None):
    context = system.CreateDefaultContext()
    system.GetInputPort("features").FixValue(context, s)
    if visibility is not None:
        system.GetInputPort("visibility").FixValue(context, visibility)
    return context


def test_pose_estimator_recovers_the_pose():
    system = PoseEstimator(p_OP=TARGET_POINTS_O)
    s, _ = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    context = _fix(system, s, visibility=np.ones(4))
    npt.assert_allclose(system.GetOutputPort("X_CO").Eval(context).GetAsMatrix4(),
                        X_CO.GetAsMatrix4(), atol=1e-7)
    assert system.GetOutputPort("valid").Eval(context)[0] == 1.0
    assert system.GetOutputPort("status").Eval(context)[0] == 0.0
    assert system.GetOutputPort("reprojection_rms").Eval(context)[0] < 1e-9


def test_pose_estimator_reports_lost_and_degenerate_input():
    system = PoseEstimator(p_OP=TARGET_POINTS_O)
    s, _ = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    context = _fix(system, s, visibility=np.array([1.0, 1.0, 0.0, 1.0]))
    assert system.GetOutputPort("valid").Eval(context)[0] == 0.0
    npt.assert_array_equal(system.GetOutputPort("X_CO").Eval(context).GetAsMatrix4(),
                           np.eye(4))
    collinear = np.array([0.0, 0.0, 0.1, 0.0, 0.2, 0.0, 0.3, 0.0])
    context = _fix(system, collinear)
    assert system.GetOutputPort("valid").Eval(context)[0] == 0.0
    context = _fix(system, np.full(8, np.nan))
    assert system.GetOutputPort("valid").Eval(context)[0] == 0.0
    with pytest.raises(ValueError):
        PoseEstimator(p_OP=np.zeros((4, 2)))


def test_homography_estimator_gives_the_partial_pose_of_2_5d_servoing():
    s_star, Z_star = project_points(X_CdO.GetAsMatrix4(), TARGET_POINTS_O)
    s, Z = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    system = HomographyEstimator(desired_features=s_star, n_star_hint=[0, 0, 1])
    context = _fix(system, s)
    assert system.GetOutputPort("valid").Eval(context)[0] == 1.0
    X_CdC = X_CdO.multiply(X_CO.inverse())
    npt.assert_allclose(system.GetOutputPort("theta_u").Eval(context),
                        theta_u_from_rotation(X_CdC.rotation().matrix()), atol=1e-9)
    # The plane z_O = 0 seen at the desired pose: normal −Z_O in C*, distance d*.
    n_star = -X_CdO.rotation().matrix()[:, 2]
    d_star = float(n_star @ X_CdO.translation())
    npt.assert_allclose(system.GetOutputPort("normal").Eval(context), n_star, atol=1e-9)
    npt.assert_allclose(system.GetOutputPort("translation_over_d").Eval(context),
                        X_CdC.translation() / d_star, atol=1e-9)
    # The reference point: the plane point at the centroid of s* (here the plate's
    # centre, as the desired view is fronto-parallel and centred).
    centre_C = X_CO.multiply(np.zeros(3))
    npt.assert_allclose(system.GetOutputPort("depth_ratio").Eval(context)[0],
                        centre_C[2] / X_CdO.translation()[2], atol=1e-9)
    npt.assert_allclose(system.GetOutputPort("reference_point").Eval(context),
                        centre_C[:2] / centre_C[2], atol=1e-9)


def test_homography_estimator_reports_degenerate_points():
    s_star, _ = project_points(X_CdO.GetAsMatrix4(), TARGET_POINTS_O)
    system = HomographyEstimator(desired_features=s_star)
    context = _fix(system, np.array([0.0, 0.0, 0.1, 0.0, 0.2, 0.0, 0.3, 0.1]))
    assert system.GetOutputPort("valid").Eval(context)[0] == 0.0
    npt.assert_array_equal(system.GetOutputPort("theta_u").Eval(context), np.zeros(3))
    assert system.GetOutputPort("depth_ratio").Eval(context)[0] == 1.0


BOX = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.05], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.08],
                [0.0, 0.0, 0.12], [0.05, -0.07, -0.06], [-0.06, 0.03, 0.1],
                [0.08, 0.06, -0.04]])


def test_essential_estimator_gives_rotation_and_direction_and_reports_degeneracy():
    from drake_vs.estimation import EstimationStatus
    from drake_vs.systems.two_view_estimators import EssentialEstimator

    X_CdO_box = RigidTransform(RollPitchYaw(math.pi, 0, 0), [0.0, 0.0, 0.7])
    s_star, _ = project_points(X_CdO_box.GetAsMatrix4(), BOX)
    system = EssentialEstimator(desired_features=s_star)
    X_CO_box = RigidTransform(RollPitchYaw(math.pi + 0.15, 0.1, 0.3), [0.08, -0.05, 0.8])
    s, _ = project_points(X_CO_box.GetAsMatrix4(), BOX)
    context = _fix(system, s)
    assert system.GetOutputPort("valid").Eval(context)[0] == 1.0
    X_CdC = X_CdO_box.multiply(X_CO_box.inverse())
    npt.assert_allclose(system.GetOutputPort("theta_u").Eval(context),
                        theta_u_from_rotation(X_CdC.rotation().matrix()), atol=1e-7)
    t = X_CdC.translation()
    npt.assert_allclose(system.GetOutputPort("translation_direction").Eval(context),
                        t / np.linalg.norm(t), atol=1e-7)
    # Near convergence (0.1 mm, 0.01° from the goal) the geometry degenerates.
    X_near = RigidTransform(RollPitchYaw(math.pi + 1.7e-4, 0, 0), [1e-4, 0.0, 0.7])
    s_near, _ = project_points(X_near.GetAsMatrix4(), BOX)
    context = _fix(system, s_near)
    assert system.GetOutputPort("valid").Eval(context)[0] == 0.0
    assert system.GetOutputPort("status").Eval(context)[0] == EstimationStatus.DEGENERATE


def test_stereo_depth_estimator_triangulates_the_depths():
    from drake_vs.systems.two_view_estimators import StereoDepthEstimator

    X_LR = RigidTransform(RollPitchYaw(0.0, -0.05, 0.0), [0.12, 0.0, 0.0])
    system = StereoDepthEstimator(X_LR=X_LR, num_points=4)
    s_left, Z_left = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    X_RO = X_LR.inverse().multiply(X_CO)
    s_right, Z_right = project_points(X_RO.GetAsMatrix4(), TARGET_POINTS_O)
    context = _fix(system, s_left)
    system.GetInputPort("right_features").FixValue(context, s_right)
    assert system.GetOutputPort("valid").Eval(context)[0] == 1.0
    npt.assert_allclose(system.GetOutputPort("depths").Eval(context), Z_left, atol=1e-9)
    npt.assert_allclose(system.GetOutputPort("right_depths").Eval(context), Z_right,
                        atol=1e-9)
    npt.assert_allclose(system.GetOutputPort("points").Eval(context).reshape(4, 3),
                        [X_CO.multiply(p) for p in TARGET_POINTS_O], atol=1e-9)
    # A parallel rig seeing the same image on both sides: parallel rays.
    parallel = StereoDepthEstimator(X_LR=RigidTransform([0.12, 0.0, 0.0]), num_points=4)
    context = _fix(parallel, s_left)
    parallel.GetInputPort("right_features").FixValue(context, s_left)
    assert parallel.GetOutputPort("valid").Eval(context)[0] == 0.0
    assert np.all(np.isfinite(parallel.GetOutputPort("depths").Eval(context)))


def _port_list(system):
    def describe(port):
        return (port.get_name(), port.size() if port.get_data_type() == PortDataType.kVectorValued
                else "abstract")
    return ([describe(system.get_input_port(i)) for i in range(system.num_input_ports())],
            [describe(system.get_output_port(i)) for i in range(system.num_output_ports())])


def test_estimator_ports_keep_their_names_sizes_and_order():
    from drake_vs.systems.two_view_estimators import EssentialEstimator, StereoDepthEstimator

    s_star, _ = project_points(X_CdO.GetAsMatrix4(), BOX)
    assert _port_list(PoseEstimator(p_OP=BOX)) == (
        [("features", 16), ("visibility", 8)],
        [("X_CO", "abstract"), ("reprojection_rms", 1), ("status", 1), ("valid", 1)])
    assert _port_list(HomographyEstimator(desired_features=s_star)) == (
        [("features", 16), ("visibility", 8)],
        [("theta_u", 3), ("translation_over_d", 3), ("normal", 3), ("depth_ratio", 1),
         ("reference_point", 2), ("status", 1), ("valid", 1)])
    assert _port_list(EssentialEstimator(desired_features=s_star)) == (
        [("features", 16), ("visibility", 8)],
        [("theta_u", 3), ("translation_direction", 3), ("parallax", 1), ("status", 1),
         ("valid", 1)])
    assert _port_list(StereoDepthEstimator(X_LR=RigidTransform([0.1, 0, 0]),
                                           num_points=3)) == (
        [("features", 6), ("right_features", 6), ("visibility", 3)],
        [("points", 9), ("depths", 3), ("right_depths", 3), ("status", 1), ("valid", 1)])


def test_pose_estimator_solves_pnp_once_per_context(monkeypatch):
    import drake_vs.systems.estimators as estimators

    system = PoseEstimator(p_OP=TARGET_POINTS_O)
    calls = []

    def counted(*args, **kwargs):
        calls.append(1)
        return estimate_pose_pnp(*args, **kwargs)

    monkeypatch.setattr(estimators, "estimate_pose_pnp", counted)
    s, _ = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    context = _fix(system, s)
    names = ["valid", "X_CO", "reprojection_rms", "status", "X_CO", "valid"]
    for name in names:
        system.GetOutputPort(name).Eval(context)
    assert len(calls) == 1
    system.GetInputPort("features").FixValue(context, s + 1e-3)
    X = system.GetOutputPort("X_CO").Eval(context).GetAsMatrix4()
    assert system.GetOutputPort("valid").Eval(context)[0] == 1.0
    assert len(calls) == 2
    assert not np.array_equal(X, X_CO.GetAsMatrix4())
    # A point lost after the pose was estimated: both kinds of output follow.
    system.GetInputPort("visibility").FixValue(context, np.array([1.0, 0.0, 1.0, 1.0]))
    assert system.GetOutputPort("status").Eval(context)[0] == EstimationStatus.TOO_FEW_POINTS
    npt.assert_array_equal(system.GetOutputPort("X_CO").Eval(context).GetAsMatrix4(),
                           np.eye(4))
    assert system.GetOutputPort("reprojection_rms").Eval(context)[0] == 0.0
    assert len(calls) == 2


def test_estimators_in_a_diagram_with_visibility_optional():
    s_star, _ = project_points(X_CdO.GetAsMatrix4(), TARGET_POINTS_O)
    s, _ = project_points(X_CO.GetAsMatrix4(), TARGET_POINTS_O)
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource(s))
    hidden = builder.AddSystem(ConstantVectorSource(np.array([1.0, 1.0, 1.0, 0.0])))
    pose = builder.AddNamedSystem("pose", PoseEstimator(p_OP=TARGET_POINTS_O))
    seen = builder.AddNamedSystem("seen", HomographyEstimator(desired_features=s_star))
    lost = builder.AddNamedSystem("lost", HomographyEstimator(
        desired_features=s_star, n_star_hint=[0.0, 0.6, 0.8], reference_s_star=[0.01, 0.02]))
    for system in (pose, seen, lost):
        builder.Connect(source.get_output_port(), system.GetInputPort("features"))
    builder.Connect(hidden.get_output_port(), lost.GetInputPort("visibility"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()

    def value(system, name):
        return system.GetOutputPort(name).Eval(system.GetMyContextFromRoot(context))

    assert value(pose, "valid")[0] == 1.0
    npt.assert_allclose(value(pose, "X_CO").GetAsMatrix4(), X_CO.GetAsMatrix4(), atol=1e-7)
    assert value(seen, "valid")[0] == 1.0
    assert value(lost, "valid")[0] == 0.0
    assert value(lost, "status")[0] == EstimationStatus.TOO_FEW_POINTS
    npt.assert_array_equal(value(lost, "theta_u"), np.zeros(3))
    npt.assert_array_equal(value(lost, "translation_over_d"), np.zeros(3))
    npt.assert_array_equal(value(lost, "normal"), [0.0, 0.6, 0.8])
    npt.assert_array_equal(value(lost, "depth_ratio"), [1.0])
    npt.assert_array_equal(value(lost, "reference_point"), [0.01, 0.02])


@pytest.mark.parametrize("num_points", [0, -1])
def test_stereo_depth_estimator_needs_a_point(num_points):
    from drake_vs.systems.two_view_estimators import StereoDepthEstimator

    with pytest.raises(ValueError, match=r"^num_points: expected at least one point"):
        StereoDepthEstimator(X_LR=np.eye(4), num_points=num_points)
