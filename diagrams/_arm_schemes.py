"""The arm loop's schemes: how each one turns the detected disks into the
controller's inputs. Each is ``add(builder, scenario, r, taught, detector)`` →
SchemePorts, registered in ``ARM_SCHEMES``; arm_ibvs.build wires the rest."""

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource

from drake_vs.diagrams._schemes import (
    SchemePorts,
    add_hybrid_25d_from_homography,
    feature_system_ports,
)
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.systems import InteractionMatrixEstimator, PoseEstimator, PoseFeatures


def add_ibvs_points(builder, scenario, r, taught, detector):
    """IBVS on the four disks (34.12): L̂ of ``interaction``, Z from the depth
    image or Z* (``depth``)."""
    s_star, Z_star = taught["s_star"], taught["Z_star"]
    estimator = builder.AddNamedSystem("interaction", InteractionMatrixEstimator(
        mode=scenario.interaction, desired_features=s_star, desired_depths=Z_star))
    builder.Connect(detector.GetOutputPort("features"), estimator.GetInputPort("features"))
    if scenario.depth == "measured":
        depths = detector.GetOutputPort("depths")
    else:
        depths = builder.AddNamedSystem(
            "desired_depths", ConstantVectorSource(Z_star)).get_output_port()
    builder.Connect(depths, estimator.GetInputPort("depths"))
    desired = builder.AddNamedSystem("desired_features", ConstantVectorSource(s_star))
    return SchemePorts(
        features=detector.GetOutputPort("features"),
        desired_features=desired.get_output_port(),
        interaction_matrix_pinv=estimator.GetOutputPort("interaction_matrix_pinv"),
        condition_number=estimator.GetOutputPort("condition_number"))


def _pbvs(feature):
    def add(builder, scenario, r, taught, detector):
        # X_CO by PnP from the detected disks and the plate's model; the desired
        # pose is X_CO_desired (the model) or, taught, PnP of the taught image.
        estimator = builder.AddNamedSystem("pose_estimator",
                                           PoseEstimator(p_OP=TARGET_POINTS_O))
        for name in ("features", "visibility"):
            builder.Connect(detector.GetOutputPort(name), estimator.GetInputPort(name))
        X_CdO = taught["X_CdO_estimated"] if scenario.desired_features == "taught" \
            else r.X_CdO
        features = builder.AddNamedSystem(
            "pose_features", PoseFeatures(feature=feature, X_CdO=X_CdO))
        builder.Connect(estimator.GetOutputPort("X_CO"), features.GetInputPort("X_CO"))
        return feature_system_ports(features, estimator.GetOutputPort("valid"))
    add.__doc__ = f"PBVS with the pose features {feature!r} (34.3), X_CO by PnP."
    return add


def add_hybrid_25d(builder, scenario, r, taught, detector):
    """2.5-D servoing (34.4.1) from images alone: ᶜ*R_c and ρ_Z from the homography
    between the current and the taught disks. Z* of the reference point is the
    taught depths' mean (exact for a plate facing the camera)."""
    return add_hybrid_25d_from_homography(
        builder, features=detector.GetOutputPort("features"),
        visibility=detector.GetOutputPort("visibility"), s_star=taught["s_star"],
        Z_star=float(np.mean(taught["Z_star"])),
        n_star=r.X_CdO.rotation().matrix()[:, 2])  # The plate's normal in C*.


ARM_SCHEMES = {
    "ibvs_points": add_ibvs_points,
    "pbvs_cto": _pbvs("cto"),
    "pbvs_cstar_tc": _pbvs("cstar_tc"),
    "hybrid_25d": add_hybrid_25d,
}
