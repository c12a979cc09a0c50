"""Layer-3 tests of the PoseFeatures system (and the FeaturesFromPose it builds on)
on its own: inputs fixed, outputs evaluated.

Expected values are computed here independently (Drake's RigidTransform / AngleAxis
math, Taylor-series matrix exponential, numpy's pinv and SVD), never copied from the
code under test.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import PortDataType

from drake_vs.systems import PoseFeatures
from fixtures_geometry import body_twist_exp, eval_output, rigid_transform
from fixtures_reference_math import theta_u


X_CO_CASES = [
    rigid_transform([0.17, -0.17, 0.87], [0.15, -0.1, 1.0]),
    rigid_transform([0.4, 0.3, -0.2], [-0.05, 0.2, 0.6]),
    RigidTransform(RotationMatrix(AngleAxis(math.radians(175.0),
                                            np.array([0.3, -0.4, 0.8]) / math.sqrt(0.89))),
                   [0.0, 0.02, 0.8]),
    RigidTransform([0.01, -0.02, 0.7]),
    RigidTransform(RotationMatrix(AngleAxis(1e-7, np.array([0.0, 0.6, 0.8]))),
                   [0.0, 0.0, 0.75]),
]
X_CDO_CASES = [RigidTransform([0.0, 0.0, 0.75]), rigid_transform([0.1, -0.2, 0.3], [0.03, 0.01, 0.7])]


def _pose_context(system, X_CO):
    context = system.CreateDefaultContext()
    system.GetInputPort("X_CO").FixValue(context, X_CO)
    return context


def _expected_pose_features(feature, X_CO, X_CdO):
    X_CdC = X_CdO.multiply(X_CO.inverse())
    tu = theta_u(X_CdC.rotation().matrix())
    if feature == "cto":
        return np.concatenate([X_CO.translation(), tu]), np.concatenate(
            [X_CdO.translation(), np.zeros(3)])
    return np.concatenate([X_CdC.translation(), tu]), np.zeros(6)


def test_pose_features_ports():
    system = PoseFeatures(feature="cto", X_CdO=X_CDO_CASES[0])
    assert system.GetInputPort("X_CO").get_data_type() == PortDataType.kAbstractValued
    for name, size in (("features", 6), ("desired_features", 6), ("interaction_matrix", 36),
                       ("interaction_matrix_pinv", 36), ("condition_number", 1)):
        assert system.GetOutputPort(name).size() == size


@pytest.mark.parametrize("feature", ["cto", "cstar_tc"])
@pytest.mark.parametrize("i_co", range(len(X_CO_CASES)))
@pytest.mark.parametrize("i_cdo", range(len(X_CDO_CASES)))
def test_pose_features_definitions(feature, i_co, i_cdo):
    X_CO, X_CdO = X_CO_CASES[i_co], X_CDO_CASES[i_cdo]
    system = PoseFeatures(feature=feature, X_CdO=X_CdO)
    context = _pose_context(system, X_CO)
    s, s_star = _expected_pose_features(feature, X_CO, X_CdO)
    npt.assert_allclose(eval_output(system, context, "features"), s, rtol=0, atol=1e-12)
    npt.assert_allclose(eval_output(system, context, "desired_features"), s_star, rtol=0, atol=1e-15)
    L = eval_output(system, context, "interaction_matrix").reshape(6, 6)
    npt.assert_allclose(eval_output(system, context, "interaction_matrix_pinv").reshape(6, 6),
                        np.linalg.pinv(L), rtol=1e-9, atol=1e-11)
    sv = np.linalg.svd(L, compute_uv=False)
    npt.assert_allclose(eval_output(system, context, "condition_number")[0], sv[0] / sv[-1],
                        rtol=1e-9)


@pytest.mark.parametrize("feature", ["cto", "cstar_tc"])
@pytest.mark.parametrize("i_co", [0, 1])
def test_pose_features_interaction_matrix_is_the_derivative(feature, i_co):
    """ds/dt = L v_c when the camera moves with the body twist v_c = (v, ω):
    X_C'O = exp(dt v̂_c)⁻¹ X_CO. Central differences of the system's own s."""
    X_CO, X_CdO = X_CO_CASES[i_co], X_CDO_CASES[1]
    system = PoseFeatures(feature=feature, X_CdO=X_CdO)
    context = _pose_context(system, X_CO)
    L = eval_output(system, context, "interaction_matrix").reshape(6, 6)
    h = 1e-6
    L_fd = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = 1.0
        s_of = []
        for dt in (h, -h):
            X_CC2 = body_twist_exp(e, dt)
            X_C2O = RigidTransform(np.linalg.inv(X_CC2) @ X_CO.GetAsMatrix4())
            system.GetInputPort("X_CO").FixValue(context, X_C2O)
            s_of.append(eval_output(system, context, "features").copy())
        L_fd[:, j] = (s_of[0] - s_of[1]) / (2 * h)
    npt.assert_allclose(L, L_fd, rtol=0, atol=1e-7)


def test_pose_features_unknown_feature():
    with pytest.raises(ValueError, match="feature"):
        PoseFeatures(feature="ctc", X_CdO=X_CDO_CASES[0])


def test_features_from_pose_wraps_any_feature_function():
    from drake_vs.features.feature_set import FeatureSet
    from drake_vs.features.points import point_interaction_matrix, project_points
    from drake_vs.systems import FeaturesFromPose

    p_OP = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0]])
    s_star = np.array([0.1, 0.0, 0.0, 0.1, -0.1, 0.0])

    def points(X_CO):
        s, Z = project_points(X_CO, p_OP)
        return FeatureSet(s=s, s_star=s_star, L=point_interaction_matrix(s, Z))

    system = FeaturesFromPose(feature_function=points, num_features=6)
    X_CO = X_CO_CASES[1]
    context = _pose_context(system, X_CO)
    s, Z = project_points(X_CO.GetAsMatrix4(), p_OP)
    L = point_interaction_matrix(s, Z)
    npt.assert_allclose(system.GetOutputPort("features").Eval(context), s, atol=1e-15)
    npt.assert_array_equal(system.GetOutputPort("desired_features").Eval(context), s_star)
    npt.assert_allclose(system.GetOutputPort("interaction_matrix").Eval(context),
                        L.ravel(), atol=1e-15)
    npt.assert_allclose(
        system.GetOutputPort("interaction_matrix_pinv").Eval(context).reshape(6, 6),
        np.linalg.inv(L), rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="num_features"):
        FeaturesFromPose(feature_function=points, num_features=0)
    with pytest.raises(TypeError, match="callable"):
        FeaturesFromPose(feature_function=None, num_features=6)


def test_pose_features_unknown_feature_names_the_argument():
    with pytest.raises(ValueError, match=r"^feature: unknown 'ctc'"):
        PoseFeatures(feature="ctc", X_CdO=X_CDO_CASES[0])


@pytest.mark.parametrize("num_features", [0, -6, 6.0, True, "6"])
def test_features_from_pose_num_features_must_be_a_positive_integer(num_features):
    from drake_vs.features.pose import pose_feature
    from drake_vs.systems import FeaturesFromPose

    with pytest.raises(ValueError, match=r"^num_features: must be an integer"):
        FeaturesFromPose(
            feature_function=lambda X_CO: pose_feature("cto", X_CO, np.eye(4)),
            num_features=num_features)


def _vector_features(a, b):
    from drake_vs.features.feature_set import FeatureSet

    s = np.array([a[0] + b[0], a[1] - b[1]])
    L = np.array([[1.0, 0.0, 0.0, 0.0, b[2], 0.0], [0.0, 2.0, 0.0, a[0], 0.0, 0.0]])
    return FeatureSet(s=s, s_star=np.array([0.5, -0.5]), L=L)


def test_features_from_vectors_ports_and_values():
    from drake_vs.systems import FeaturesFromVectors

    system = FeaturesFromVectors(input_sizes=[("a", 2), ("b", np.int64(3))],
                                 feature_function=_vector_features, num_features=2)
    assert [system.get_input_port(i).get_name()
            for i in range(system.num_input_ports())] == ["a", "b"]
    assert [system.get_input_port(i).size() for i in range(system.num_input_ports())] == [2, 3]
    assert {system.get_output_port(i).get_name(): system.get_output_port(i).size()
            for i in range(system.num_output_ports())} == {
        "features": 2, "desired_features": 2, "interaction_matrix": 12,
        "interaction_matrix_pinv": 12, "condition_number": 1}
    context = system.CreateDefaultContext()
    a, b = np.array([0.25, 0.5]), np.array([0.125, 0.75, 3.0])
    system.GetInputPort("a").FixValue(context, a)
    system.GetInputPort("b").FixValue(context, b)
    f = _vector_features(a, b)
    npt.assert_array_equal(eval_output(system, context, "features"), f.s)
    npt.assert_array_equal(eval_output(system, context, "desired_features"), f.s_star)
    npt.assert_array_equal(eval_output(system, context, "interaction_matrix"), f.L.ravel())
    npt.assert_allclose(eval_output(system, context, "interaction_matrix_pinv").reshape(6, 2),
                        np.linalg.pinv(f.L), rtol=1e-12, atol=1e-14)
    sv = np.linalg.svd(f.L, compute_uv=False)
    npt.assert_allclose(eval_output(system, context, "condition_number")[0], sv[0] / sv[-1],
                        rtol=1e-12)


@pytest.mark.parametrize("input_sizes, match", [
    ([], "input_sizes"), ([("a", 0)], "input_sizes"), ([("a", 2.0)], "input_sizes"),
    ([("a", 2), ("b", -1)], "input_sizes")])
def test_features_from_vectors_input_sizes(input_sizes, match):
    from drake_vs.systems import FeaturesFromVectors

    with pytest.raises(ValueError, match=match):
        FeaturesFromVectors(input_sizes=input_sizes, feature_function=_vector_features,
                            num_features=2)
