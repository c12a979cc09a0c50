"""Every scheme adds the ports the laws read: e = s − s*, L̂ with L̂⁺ its
pseudo-inverse and cond(L̂) its conditioning (checked with numpy, not the
library's SVD), and a pose-based scheme on a sensor without a pose estimates it."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from drake_vs.camera_model import PinholeCamera
from drake_vs.features.points import point_interaction_matrix, project_points
from drake_vs.loops import AddPointSensor, Goal, Measurements, ServoSettings, add_scheme
from drake_vs.loops import scheme_configs as sc

SQUARE = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
X_CO = RigidTransform(RollPitchYaw(0.2, -0.15, 0.6), [0.05, -0.03, 0.9])
X_CdO = RigidTransform([0.0, 0.0, 0.75])
LENS = PinholeCamera.FromFovY(640, 480, 60.0)
WITH_L = [sc.IbvsPoints(), sc.IbvsPoints(interaction="mean"),
          sc.IbvsPoints(depth="desired"), sc.PbvsCto(), sc.PbvsCstarTc(),
          sc.Hybrid25d(), sc.Hybrid25dHomography(), sc.HybridTcXg(),
          sc.IbvsPolar(), sc.IbvsSpherical(interaction="desired"), sc.IbvsUvz(),
          sc.IbvsStereo(), sc.IbvsLines(), sc.IbvsMoments(interaction="mean")]


def _scheme(config, with_pose=True):
    builder = DiagramBuilder()
    pose = builder.AddSystem(ConstantValueSource(AbstractValue.Make(RigidTransform())))
    _, measured = AddPointSensor(builder, p_OP=SQUARE, X_WO=X_CO, camera=LENS,
                                 X_WC=pose.get_output_port())
    if not with_pose:
        measured = Measurements(measured.features, measured.depths, measured.visibility)
    settings = ServoSettings(scheme=config)
    ports = add_scheme(builder, config, Goal.FromModel(SQUARE, X_CdO, X_CO), measured,
                       settings)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return diagram, ports, lambda port: np.array(port.Eval(
        port.get_system().GetMyContextFromRoot(context)))


@pytest.mark.parametrize("config", WITH_L, ids=lambda c: f"{c.name}-{c}")
def test_scheme_ports_carry_e_and_a_consistent_interaction_matrix(config):
    _, ports, value = _scheme(config)
    s, s_star, e = (value(p) for p in (ports.features, ports.desired_features,
                                       ports.error))
    k = s.size
    np.testing.assert_array_equal(e, s - s_star)
    assert np.linalg.norm(e) > 1e-2  # The start is away from the goal.
    L = value(ports.interaction_matrix).reshape(k, 6)
    L_pinv = value(ports.interaction_matrix_pinv).reshape(6, k)
    np.testing.assert_allclose(L_pinv, np.linalg.pinv(L), atol=1e-9)
    sv = np.linalg.svd(L, compute_uv=False)  # min(k, 6) values: all of full rank.
    assert np.linalg.matrix_rank(L) == min(k, 6)
    assert value(ports.condition_number)[0] == pytest.approx(sv[0] / sv[-1], rel=1e-9)
    assert ports.controller is None


def test_ibvs_points_interaction_matrix_is_the_chapter_one():
    _, ports, value = _scheme(sc.IbvsPoints())
    s, Z = project_points(X_CO.GetAsMatrix4(), SQUARE)
    np.testing.assert_allclose(value(ports.features), s, atol=1e-15)
    np.testing.assert_allclose(value(ports.interaction_matrix).reshape(8, 6),
                               point_interaction_matrix(s, Z), atol=1e-12)


@pytest.mark.parametrize("config", [sc.Partitioned(), sc.Switching()],
                         ids=lambda c: c.name)
def test_a_scheme_with_its_own_law_brings_its_controller(config):
    _, ports, value = _scheme(config)
    assert ports.controller is not None and ports.interaction_matrix is None
    np.testing.assert_array_equal(value(ports.error), value(ports.features)
                                  - value(ports.desired_features))


@pytest.mark.parametrize("config", [sc.PbvsCto(), sc.Hybrid25d(), sc.Switching()],
                         ids=lambda c: c.name)
def test_pose_based_schemes_estimate_the_pose_where_the_sensor_measures_none(config):
    measured_diagram, measured, value_m = _scheme(config)
    estimated_diagram, estimated, value_e = _scheme(config, with_pose=False)
    assert not measured_diagram.HasSubsystemNamed("pose_estimator")
    assert estimated_diagram.HasSubsystemNamed("pose_estimator")
    # PnP of the exact image points recovers the pose: the same features.
    np.testing.assert_allclose(value_e(estimated.features), value_m(measured.features),
                               atol=1e-9)
    # PnP's validity gates the law, except for switching, whose own law reads the
    # image points and so the sensor's visibility.
    expected = "visibility" if config.name == "switching" else "valid"
    assert estimated.visibility.get_name() == expected


def test_an_object_that_is_not_a_scheme_config_is_refused():
    with pytest.raises(ValueError, match=r"^scheme: str is not a scheme config"):
        _scheme("ibvs_points")
