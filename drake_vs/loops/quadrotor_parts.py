"""The quadrotor loop's parts (34.10): the goal taught at hover, IBVS with L̂
restricted to the (v, ω_z) an under-actuated vehicle controls, a constant wind,
and the hover error a steady tilt does not enter."""

import dataclasses
import math

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_vs.features.derotation import reduced_interaction_matrix
from drake_vs.features.feature_set import FeatureSet
from drake_vs.features.points import point_interaction_matrix
from drake_vs.loops.ports import Goal
from drake_vs.loops.scheme_wiring import feature_system_ports
from drake_vs.loops.sensors import AddDiskCamera
from drake_vs.scenes.quadrotor import AddQuadrotor
from drake_vs.spatial import inverse_pose
from drake_vs.systems import FeaturesFromVectors

__all__ = ["AddWind", "add_translation_yaw_ibvs", "hover_error", "teach_hover_goal"]


def teach_hover_goal(*, params, camera_tilt, camera_config, camera, X_WO, X_WCd, X_BC,
                     X_CO_initial, p_OP):
    """s*, Z* detected in the image rendered with the vehicle at its goal (34.7:
    the detector's own measurement there, not the model's projection, so that
    the 4 dof the vehicle controls can make e vanish)."""
    builder = DiagramBuilder()
    X_WBd = X_WCd.multiply(X_BC.inverse())
    quadrotor = AddQuadrotor(builder, params=params, X_WB_initial=X_WBd, X_WO=X_WO,
                             camera_tilt=camera_tilt)
    _, detector, _ = AddDiskCamera(builder, config=camera_config,
                                   camera=camera, plant=quadrotor.plant,
                                   scene_graph=quadrotor.scene_graph)
    builder.ExportInput(quadrotor.rotor_command, "rotor_command")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(context, np.zeros(4))
    detector_context = detector.GetMyContextFromRoot(context)
    seen = {name: detector.GetOutputPort(name).Eval(detector_context).copy()
            for name in ("features", "depths", "visibility")}
    if not (np.all(seen["visibility"] == 1) and np.all(seen["depths"] > 0)):
        raise ValueError("hover_height: the camera does not see (and range) every disk "
                         "at the goal")
    model = Goal.FromModel(p_OP, X_WCd.InvertAndCompose(X_WO), X_CO_initial)
    return dataclasses.replace(model, s_star=seen["features"], Z_star=seen["depths"])


def add_translation_yaw_ibvs(builder, goal, measurements):
    """IBVS on the points with L̂ restricted to (v, ω_z): SchemePorts."""
    s_star = goal.s_star

    def features(s, Z):
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(Z)) and np.all(Z > 0)):
            return FeatureSet(np.full(s.size, np.nan), s_star, np.zeros((s.size, 6)))
        return FeatureSet(s, s_star, reduced_interaction_matrix(
            point_interaction_matrix(s, Z)))

    system = builder.AddNamedSystem("scheme_features", FeaturesFromVectors(
        input_sizes=(("features", s_star.size), ("depths", goal.Z_star.size)),
        feature_function=features, num_features=s_star.size))
    builder.Connect(measurements.features, system.GetInputPort("features"))
    builder.Connect(measurements.depths, system.GetInputPort("depths"))
    scheme = feature_system_ports(builder, system, measurements.visibility)
    # Rank 4 by construction: cond(L̂) = ∞ would flag SINGULAR at every sample.
    scheme.condition_number = None
    return scheme


def AddWind(builder, quadrotor, wind_force):
    """A constant force on the body's centre of mass, in the world: the generalized
    force of the RpyFloatingJoint's translation (its velocities are ω_W then v_W;
    the propellers use the spatial-force input)."""
    force = np.concatenate([np.zeros(3), np.asarray(wind_force, dtype=float)])
    source = builder.AddNamedSystem("wind", ConstantVectorSource(force))
    builder.Connect(source.get_output_port(),
                    quadrotor.plant.get_applied_generalized_force_input_port())


def hover_error(X_CO, X_CdO, R_BC):
    """(the camera centre's distance from the goal's [m], the body's yaw error
    [rad]), both in the pad's frame: the vehicle's own error, which a steady
    tilt (wind) does not enter as it enters the camera's pose error."""
    X_OC, X_OCd = inverse_pose(X_CO), inverse_pose(X_CdO)
    R_OB, R_OBd = X_OC[:3, :3] @ R_BC.T, X_OCd[:3, :3] @ R_BC.T
    yaw = math.atan2(R_OB[1, 0], R_OB[0, 0]) - math.atan2(R_OBd[1, 0], R_OBd[0, 0])
    return (float(np.linalg.norm(X_OC[:3, 3] - X_OCd[:3, 3])),
            abs(math.remainder(yaw, 2 * math.pi)))
