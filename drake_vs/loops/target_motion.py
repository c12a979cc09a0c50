"""A loop's moving target (34.8): its trajectory source, and in a rendered scene
the plate posed from it and the occluders that hide some of its points."""

import dataclasses

import numpy as np

from drake_vs.scenes.moving_target import AddMovingTarget, AddOccluder
from drake_vs.spatial import homogeneous, rotation_from_theta_u
from drake_vs.systems import (
    FramePoseFromPositions,
    OccluderPose,
    RelativePose,
    TargetTrajectorySource,
)

__all__ = ["OCCLUDER_SIZE", "OCCLUDER_STANDOFF", "AddTargetMotion", "AddTrueTargetPose",
           "TargetMotionPorts", "final_X_CO"]

# An occluder hides one disk (radius 0.02 m) and no other (0.2 m apart): a 0.06 m
# cube, its centre 0.05 m in front of the plate (toward the camera, +Z_O).
OCCLUDER_SIZE = (0.06, 0.06, 0.06)
OCCLUDER_STANDOFF = 0.05


@dataclasses.dataclass
class TargetMotionPorts:
    """What ``AddTargetMotion`` added: the source and its ports ``X_WO``
    (RigidTransform) and ``V_WO`` (body twist), and ``extra`` outputs for the
    trace (``target_pose``)."""

    source: object
    X_WO: object
    V_WO: object
    extra: dict


def AddTargetMotion(builder, *, target, X_WO_initial, scene_graph=None, occlusion=None,
                    p_OP=None):
    """Adds the TargetTrajectorySource of ``target`` (a target config) from
    ``X_WO_initial``; with ``scene_graph`` also the rendered plate posed from it
    (``AddMovingTarget``) and, for an ``occlusion`` (an Occlusion config) with a
    duration, one occluder in front of each of its points (``p_OP`` the
    target's points in O) over its window."""
    source = builder.AddNamedSystem("target", TargetTrajectorySource(
        target.MakeMotion(), X_WO_initial))
    X_WO = source.GetOutputPort("X_WO")
    if scene_graph is not None:
        AddMovingTarget(builder, scene_graph=scene_graph, X_WO=X_WO)
        if occlusion is not None and occlusion.duration > 0.0:
            for i in occlusion.points:
                p_OB = np.asarray(p_OP[i], dtype=float) + [0.0, 0.0, OCCLUDER_STANDOFF]
                pose = builder.AddNamedSystem(f"occluder{i}_pose", OccluderPose(
                    p_OB=p_OB, start=occlusion.start, duration=occlusion.duration))
                builder.Connect(X_WO, pose.GetInputPort("X_WO"))
                AddOccluder(builder, scene_graph=scene_graph,
                            X_WB=pose.GetOutputPort("X_WB"), size=OCCLUDER_SIZE,
                            name=f"occluder{i}")
    return TargetMotionPorts(source=source, X_WO=X_WO, V_WO=source.GetOutputPort("V_WO"),
                             extra={"target_pose": source.GetOutputPort("target_pose")})


def AddTrueTargetPose(builder, *, X_WC, target=None, station=None):
    """The true X_CO for the trace, as a system named "X_CO": X_WC⁻¹ · X_WO of a
    moving ``target`` (TargetMotionPorts), or for a plate welded in ``station``
    (an ArmStation) from the arm's q. Returns its output port."""
    if target is None:
        pose = builder.AddNamedSystem("X_CO", FramePoseFromPositions(
            plant=station.plant, model_instance=station.arm,
            frame_A=station.camera_frame, frame_B=station.plate_frame,
            output_name="X_CO"))
        builder.Connect(station.position, pose.get_input_port())
        return pose.GetOutputPort("X_CO")
    pose = builder.AddNamedSystem("X_CO", RelativePose(output_name="X_CO"))
    builder.Connect(X_WC, pose.GetInputPort("X_WA"))
    builder.Connect(target.X_WO, pose.GetInputPort("X_WB"))
    return pose.GetOutputPort("X_CO")


def final_X_CO(diagram, trace, q_final):
    """The camera's final pose on the target, 4×4: from q through the "X_CO"
    system of ``diagram`` for a welded plate, the trace's last X_CO for a moving
    one (which q alone does not give)."""
    pose = diagram.GetSubsystemByName("X_CO")
    if isinstance(pose, FramePoseFromPositions):
        return pose.CalcPose(q_final).GetAsMatrix4()
    p = [trace[f"X_CO_{c}"][-1] for c in "xyz"]
    theta_u = [trace[f"X_CO_tu{c}"][-1] for c in "xyz"]
    return homogeneous(rotation_from_theta_u(theta_u), p)
