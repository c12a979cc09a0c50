"""Layer-3 tests of the PointProjector system on its own: inputs fixed, outputs
evaluated.

Expected values are computed here independently (projection with Drake's
RigidTransform, CameraInfo's intrinsics), never copied from the code under test.
"""

import math

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.math import RigidTransform
from pydrake.systems.framework import PortDataType
from pydrake.systems.sensors import CameraInfo

from drake_vs.camera_model import PinholeCamera
from drake_vs.systems import PointProjector
from fixtures_geometry import eval_output, rigid_transform

P_OP = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.02], [0.1, 0.1, -0.03], [-0.1, 0.1, 0.0],
                 [0.0, 0.05, 0.1]])
X_WO_DEFAULT = rigid_transform([0.1, 0.2, -0.3], [0.05, 0.1, 1.2])
X_WC_PROJ = rigid_transform([-0.05, 0.1, 0.2], [0.02, -0.04, 0.1])


def _project(X_CO, p_OP):
    """Independent projection with Drake's RigidTransform: p_C = X_CO p_O."""
    p_C = np.array([X_CO.multiply(np.asarray(p, float)) for p in p_OP])
    return (p_C[:, :2] / p_C[:, 2:3]).ravel(), p_C[:, 2]


def _projector_context(projector, X_WC, X_WO=None):
    context = projector.CreateDefaultContext()
    projector.GetInputPort("X_WC").FixValue(context, X_WC)
    if X_WO is not None:
        projector.GetInputPort("X_WO").FixValue(context, X_WO)
    return context


def test_projector_ports():
    projector = PointProjector(p_OP=P_OP)
    n = len(P_OP)
    assert projector.GetInputPort("X_WC").get_data_type() == PortDataType.kAbstractValued
    assert projector.GetInputPort("X_WO").get_data_type() == PortDataType.kAbstractValued
    assert projector.GetOutputPort("features").size() == 2 * n
    assert projector.GetOutputPort("depths").size() == n
    assert projector.GetOutputPort("visibility").size() == n
    assert projector.GetOutputPort("X_CO").get_data_type() == PortDataType.kAbstractValued


def test_projector_default_target_pose():
    projector = PointProjector(p_OP=P_OP, X_WO=X_WO_DEFAULT)
    context = _projector_context(projector, X_WC_PROJ)
    X_CO = X_WC_PROJ.inverse().multiply(X_WO_DEFAULT)
    s, Z = _project(X_CO, P_OP)
    assert np.all(Z > 0)
    npt.assert_allclose(eval_output(projector, context, "features"), s, rtol=0, atol=1e-14)
    npt.assert_allclose(eval_output(projector, context, "depths"), Z, rtol=0, atol=1e-14)
    npt.assert_array_equal(eval_output(projector, context, "visibility"), np.ones(len(P_OP)))
    npt.assert_allclose(eval_output(projector, context, "X_CO").GetAsMatrix4(),
                        X_CO.GetAsMatrix4(), rtol=0, atol=1e-14)


def test_projector_uses_connected_target_pose():
    projector = PointProjector(p_OP=P_OP, X_WO=X_WO_DEFAULT)
    X_WO = rigid_transform([-0.2, 0.05, 0.4], [-0.1, 0.08, 0.9])
    context = _projector_context(projector, X_WC_PROJ, X_WO)
    X_CO = X_WC_PROJ.inverse().multiply(X_WO)
    s, Z = _project(X_CO, P_OP)
    s_default, _ = _project(X_WC_PROJ.inverse().multiply(X_WO_DEFAULT), P_OP)
    assert np.max(np.abs(s - s_default)) > 1e-2  # The test can tell them apart.
    npt.assert_allclose(eval_output(projector, context, "features"), s, rtol=0, atol=1e-14)
    npt.assert_allclose(eval_output(projector, context, "depths"), Z, rtol=0, atol=1e-14)
    npt.assert_allclose(eval_output(projector, context, "X_CO").GetAsMatrix4(),
                        X_CO.GetAsMatrix4(), rtol=0, atol=1e-14)


def test_projector_identity_default_target_pose():
    p_OP = np.array([[0.1, -0.2, 1.0], [0.3, 0.1, 2.0]])
    projector = PointProjector(p_OP=p_OP)
    context = _projector_context(projector, RigidTransform())
    npt.assert_allclose(eval_output(projector, context, "features"), [0.1, -0.2, 0.15, 0.05],
                        rtol=0, atol=1e-15)
    npt.assert_allclose(eval_output(projector, context, "depths"), [1.0, 2.0], rtol=0, atol=1e-15)


def test_projector_visibility_with_camera():
    camera = PinholeCamera.FromFovY(640, 480, 60)
    info = CameraInfo(640, 480, math.radians(60))
    # Points given directly in C (X_WO = X_WC = identity).
    p_OP = np.array([
        [0.1, -0.05, 1.0],   # inside
        [0.0, 0.0, -1.0],    # behind the camera
        [1.0, 0.0, 1.0],     # right of the image: u = c_u + f_x > 640
        [0.0, -0.9, 1.0],    # above the image: v < 0
        [-0.3, 0.2, 2.0],    # inside
        [0.2, 0.1, 0.0],     # in the camera plane (Z = 0)
    ])
    projector = PointProjector(p_OP=p_OP, camera=camera)
    context = _projector_context(projector, RigidTransform())
    u = info.center_x() + info.focal_x() * p_OP[:, 0] / np.where(p_OP[:, 2] > 0, p_OP[:, 2], 1)
    v = info.center_y() + info.focal_y() * p_OP[:, 1] / np.where(p_OP[:, 2] > 0, p_OP[:, 2], 1)
    inside = ((p_OP[:, 2] > 0) & (u >= -0.5) & (u <= 639.5) & (v >= -0.5) & (v <= 479.5))
    npt.assert_array_equal(inside, [True, False, False, False, True, False])
    npt.assert_array_equal(eval_output(projector, context, "visibility"), inside.astype(float))
    s = eval_output(projector, context, "features")
    assert np.all(np.isfinite(s))
    npt.assert_array_equal(s[2:4], [0.0, 0.0])  # Documented: zeros behind the camera.
    npt.assert_array_equal(s[10:12], [0.0, 0.0])
    npt.assert_allclose(s[[0, 1, 4, 5]], [0.1, -0.05, 1.0, 0.0], rtol=0, atol=1e-15)
    npt.assert_allclose(eval_output(projector, context, "depths"), p_OP[:, 2], rtol=0, atol=1e-15)


def test_projector_without_camera_visibility_is_depth_sign():
    p_OP = np.array([[5.0, 0.0, 1.0], [0.0, 0.0, -2.0]])  # far outside any image
    projector = PointProjector(p_OP=p_OP)
    context = _projector_context(projector, RigidTransform())
    npt.assert_array_equal(eval_output(projector, context, "visibility"), [1.0, 0.0])
    s = eval_output(projector, context, "features")
    assert np.all(np.isfinite(s))
    npt.assert_allclose(s[:2], [5.0, 0.0], rtol=0, atol=1e-15)


def test_projector_point_behind_after_camera_moves():
    # The camera is put past the target, looking away: every point is behind.
    projector = PointProjector(p_OP=P_OP, X_WO=X_WO_DEFAULT,
                               camera=PinholeCamera.FromFovY(640, 480, 60))
    X_WC = RigidTransform(X_WO_DEFAULT.translation() + [0.0, 0.0, 0.5])
    context = _projector_context(projector, X_WC)
    _, Z = _project(X_WC.inverse().multiply(X_WO_DEFAULT), P_OP)
    assert np.all(Z < 0)
    npt.assert_allclose(eval_output(projector, context, "depths"), Z, rtol=0, atol=1e-14)
    npt.assert_array_equal(eval_output(projector, context, "visibility"), np.zeros(len(P_OP)))
    assert np.all(np.isfinite(eval_output(projector, context, "features")))


@pytest.mark.parametrize("p_OP", [
    np.zeros((4, 2)), np.zeros((0, 3)), np.zeros(3),
    [[0.0, 0.0, 1.0], [np.nan, 0.0, 1.0]], [[0.0, np.inf, 1.0]]])
def test_projector_bad_points(p_OP):
    with pytest.raises(ValueError, match="p_OP"):
        PointProjector(p_OP=p_OP)
