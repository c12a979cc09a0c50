"""Hand–eye calibration from rendered images (34.9: "an accurate estimation is
possible through classical hand–eye calibration methods"): the arm visits a few
poses, each image is rendered and its disks detected and localised by PnP, and
OpenCV's solvers (``drake_vs.estimation.hand_eye``) return the camera's mount or
extrinsic."""

import math

import numpy as np

from drake_vs.estimation import EstimationStatus, estimate_pose_pnp
from drake_vs.estimation.hand_eye import calibrate_eye_in_hand, calibrate_eye_to_hand

__all__ = ["calibration_configurations", "calibrate_camera_mount",
           "calibrate_world_camera", "law_camera_mount"]


def calibration_configurations(q_center, *, num, spread_deg, seed, lower, upper):
    """``num`` arm configurations, each joint of ``q_center`` turned by a uniform
    draw in ±``spread_deg`` (seeded), clipped into [lower, upper]."""
    rng = np.random.default_rng(seed)
    spread = math.radians(spread_deg)
    q_center = np.asarray(q_center, dtype=float)
    return [np.clip(q_center + rng.uniform(-spread, spread, q_center.size), lower, upper)
            for _ in range(num)]


def _observed_poses(probe, p_OP, configurations, frame):
    """(X_WF(q), X_CO by PnP) at each configuration whose disks are all seen."""
    plant = probe.station.plant
    context = plant.CreateDefaultContext()
    flange, observed = [], []
    for q in configurations:
        seen = probe.detect(q)
        if not np.all(seen["visibility"] == 1):
            continue
        pnp = estimate_pose_pnp(p_OP, seen["features"].reshape(-1, 2))
        if pnp.status != EstimationStatus.OK:
            continue
        plant.SetPositions(context, probe.station.arm, q)
        flange.append(frame.CalcPoseInWorld(context).GetAsMatrix4())
        observed.append(pnp.X_CO)
    return flange, observed


def _enough(field, flange, num):
    if len(flange) < 3:
        raise ValueError(f"{field}.calibration_poses: only {len(flange)} of {num} "
                         f"poses saw every disk; calibration needs 3 (fewer spread, "
                         f"or more poses)")


def calibrate_camera_mount(field, probe, p_OP, configurations):
    """The wrist camera's mount X_NC on the flange (``calibrateHandEye``), from
    the fixed target seen at ``configurations`` (``probe``: a RenderedProbe of
    the eye-in-hand scene, ``p_OP`` the target's disk centres in its frame)."""
    frame = probe.station.plant.GetFrameByName("link6", probe.station.arm)
    flange, observed = _observed_poses(probe, p_OP, configurations, frame)
    _enough(field, flange, len(configurations))
    return calibrate_eye_in_hand(flange, observed)


def calibrate_world_camera(field, probe, p_MP, configurations):
    """The fixed camera's extrinsic X_C0 and the markers' mount X_NM
    (``calibrateRobotWorldHandEye``), from the markers ``p_MP`` (in their frame
    M) seen at ``configurations`` (``probe``: a RenderedProbe of the eye-to-hand
    scene). Returns an EyeToHandCalibration."""
    frame = probe.station.plant.GetFrameByName("link6", probe.station.arm)
    flange, observed = _observed_poses(probe, p_MP, configurations, frame)
    _enough(field, flange, len(configurations))
    return calibrate_eye_to_hand(flange, observed)


def law_camera_mount(field, extrinsics, *, X_NC, make_probe, p_OP, q_center, lower,
                     upper):
    """The wrist camera's mount X̂_NC (4×4) the law uses for ``extrinsics`` (an
    Extrinsics config named ``field``): the true ``X_NC`` or one calibrated from
    a RenderedProbe (``make_probe()``) at poses around ``q_center``, then moved
    by ``extrinsics.error`` in the camera frame (X̂_NC · E)."""
    if extrinsics.source == "calibrated":
        configurations = calibration_configurations(
            q_center, num=extrinsics.calibration_poses,
            spread_deg=extrinsics.calibration_spread_deg, seed=extrinsics.seed,
            lower=lower, upper=upper)
        X_NC = calibrate_camera_mount(field, make_probe(), p_OP, configurations)
    return X_NC @ extrinsics.error.GetDeterministicValue().GetAsMatrix4()
