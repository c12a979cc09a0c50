"""The wiring of an ArmFaults (``drake_vs.loops.fault_configs``): the systems
between a disk camera's detector and the scheme, and the static occluder in the
scene.

    detector ──▶ FeatureDropout ──▶ FeatureNoise ──▶ SampleDelay ×3 ──▶ scheme
    (features,    (missed disks:     (features only)   (features, depths,
     depths,       0, not visible)                      visibility)
     visibility)

Noise comes after the dropout (a missed disk's 0 gets noise too, but it is not
visible: no law reads it), and the delay last: the law sees the faulty
measurements of ``latency_frames`` periods earlier.
"""

import dataclasses

import numpy as np

from drake_vs.control.status import ServoStatus
from drake_vs.loops.target_motion import OCCLUDER_STANDOFF
from drake_vs.scenes.moving_target import AddStaticOccluder, partial_occluder_box
from drake_vs.systems.feature_dropout import FeatureDropout
from drake_vs.systems.feature_noise import FeatureNoise
from drake_vs.systems.sample_delay import SampleDelay

__all__ = ["AddArmFaults", "AddFaultOccluder", "AddMeasurementFaults", "fault_summary"]


def AddMeasurementFaults(builder, *, faults, measurements, period, focal_length_px):
    """Adds the measurement faults of ``faults`` (an ArmFaults, validated) after
    ``measurements`` (a disk camera's). Returns (Measurements the scheme reads,
    extra outputs: ``true_image_points``, the detector's features before the
    faults, where there is any, and ``dropped`` with a dropout).

    Args:
        period: the law's sampling period [s] (the draws' and the delay's).
        focal_length_px: f [px] of the detector's camera (σ = σ_px / f, 34.7).
    """
    if not faults.changes_measurements:
        return measurements, {}
    extra = {"true_image_points": measurements.features}
    n = measurements.depths.size()
    if faults.dropout_probability > 0.0:
        dropout = builder.AddNamedSystem("feature_dropout", FeatureDropout(
            num_points=n, probability=faults.dropout_probability, period=period,
            seed=faults.noise_seed))
        for name in ("features", "depths", "visibility"):
            builder.Connect(getattr(measurements, name), dropout.GetInputPort(name))
        measurements = dataclasses.replace(measurements, **{
            name: dropout.GetOutputPort(name)
            for name in ("features", "depths", "visibility")})
        extra["dropped"] = dropout.GetOutputPort("dropped")
    if faults.feature_noise_px > 0.0:
        noise = builder.AddNamedSystem("feature_noise", FeatureNoise.FromPixels(
            num_features=2 * n, std_px=faults.feature_noise_px,
            focal_length_px=focal_length_px, period=period, seed=faults.noise_seed))
        builder.Connect(measurements.features, noise.GetInputPort("features"))
        measurements = dataclasses.replace(
            measurements, features=noise.GetOutputPort("noisy_features"))
    if faults.latency_frames > 0:
        delayed = {}
        for name in ("features", "depths", "visibility"):
            port = getattr(measurements, name)
            delay = builder.AddNamedSystem(f"{name}_delay", SampleDelay(
                size=port.size(), frames=faults.latency_frames, period=period))
            builder.Connect(port, delay.GetInputPort("u"))
            delayed[name] = delay.GetOutputPort("y")
        measurements = dataclasses.replace(measurements, **delayed)
    return measurements, extra


def AddFaultOccluder(builder, *, faults, scene_graph, X_WO, X_CdO, p_OP, radius):
    """Adds the static occluder of ``faults`` (where it has one) to
    ``scene_graph``: a dark box ``OCCLUDER_STANDOFF`` in front of the plate at
    ``X_WO`` (where the tracking occluders stand) that hides ``occluded_fraction``
    of disk ``occluded_disk`` (centred on ``p_OP[i]``, of ``radius`` [m]) from the
    camera at its goal, X_WC* = X_WO · X_CdO⁻¹ (``partial_occluder_box``).
    Returns the MovingBody, or None."""
    if not faults.occludes:
        return None
    X_OB, size = partial_occluder_box(
        p_OD=p_OP[faults.occluded_disk], radius=radius,
        fraction=faults.occluded_fraction,
        p_OC=X_CdO.inverse().translation(), standoff=OCCLUDER_STANDOFF)
    return AddStaticOccluder(builder, scene_graph=scene_graph, X_WB=X_WO.multiply(X_OB),
                             size=size, name="fault_occluder")


def AddArmFaults(builder, *, faults, measurements, period, camera, scene_graph, X_WO,
                 X_CdO, p_OP, radius):
    """AddFaultOccluder, then AddMeasurementFaults (``camera``: the detector's
    PinholeCamera, for f). Returns what AddMeasurementFaults returns."""
    AddFaultOccluder(builder, faults=faults, scene_graph=scene_graph, X_WO=X_WO,
                     X_CdO=X_CdO, p_OP=p_OP, radius=radius)
    return AddMeasurementFaults(builder, faults=faults, measurements=measurements,
                                period=period, focal_length_px=camera.focal_x)


def fault_summary(faults, trace):
    """The summary's fault fields: ``faults`` (the ArmFaults as a mapping) and
    ``lost_samples``, the samples at which the law lost a feature (FEATURES_LOST)."""
    return {"faults": dataclasses.asdict(faults),
            "lost_samples": int(np.sum(trace["status"] == ServoStatus.FEATURES_LOST))}
