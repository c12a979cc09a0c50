"""The layout of a run's trace: the ports every loop exports and the runner
records, the optional ones with their columns, and the columns themselves (ViSP's
row layout first). The runner and the batched engine both write this layout."""

import numpy as np

__all__ = ["OPTIONAL_RECORDED", "READ_WITH_MEASUREMENTS", "RECORDED_PORTS",
           "pixel_error_rms", "trace_columns"]

RECORDED_PORTS = ("camera_twist", "status", "error", "features", "X_CO",
                  "image_points", "depths")

# Outputs recorded when a diagram exports them, each with its trace columns: the
# switching scheme's active law, the law's gain λ (and an LQG law's count of
# gain solves), the robot's ``command_scale``
# (1 as commanded, below 1 clipped, 0 not executed), an arm's ``limited_joint``
# (1 + the joint held at a limit, 0 none), a numerical L̂'s ``probing`` flag, a
# tracking law's ‖∂ê/∂t‖ and a moving target's pose (p_WO, θu_WO), the direct
# joint law's margins (34.39/34.40: λ_min of the symmetric part, min Re λ), a
# quadrotor's tilt, and
# the diagnostics of L̂ (34.5.1; ServoDiagnostics): its singular values, the
# motion perceptibility, the positivity margins of (34.14) and (34.13), whether
# those were computed (the true L_e known), and ‖L̂ − L_e‖_F / ‖L_e‖_F.
OPTIONAL_RECORDED = {
    "active_law": ["active_law"],
    "gain": ["gain"],
    "gain_solves": ["gain_solves"],
    "command_scale": ["command_scale"],
    "limited_joint": ["limited_joint"],
    "probing": ["probing"],
    "singular_values": [f"sigma{i}" for i in range(1, 7)],
    "perceptibility": ["perceptibility"],
    "stability_margins": ["margin_34_14", "margin_34_13"],
    "margins_valid": ["margins_valid"],
    "interaction_error": ["interaction_error"],
    "error_rate_norm": ["error_rate_norm"],
    "joint_margins": ["joint_margin_sym", "joint_margin_eig"],
    "tilt_deg": ["tilt_deg"],
    "target_pose": ["X_WO_x", "X_WO_y", "X_WO_z", "X_WO_tux", "X_WO_tuy", "X_WO_tuz"],
    "base_pose": ["base_x", "base_y", "base_theta", "base_pan"],  # A wheeled base's state.
}
# Of these, the ones computed from the measurements at t_k, read with them before
# the controller's update (after it, the robot's new state would make the sensor
# and L̂ be computed again).
READ_WITH_MEASUREMENTS = {"singular_values", "perceptibility", "stability_margins",
                           "margins_valid", "interaction_error", "error_rate_norm"}


def trace_columns(num_features, num_points, num_positions=0, optional=(),
                  true_pixels=False):
    """The trace's columns: ViSP's row layout, then status, conditioning (NaN for
    a law without an L̂), the target points in pixels (u_i, v_i), their depths,
    the RMS pixel error, for an arm its joint positions q1 … qn, and the optional
    scalars present (OPTIONAL_RECORDED), and with ``true_pixels`` the RMS pixel
    error of the exact projection where the measurements are noisy."""
    return (
        ["k", "t", "vx", "vy", "vz", "wx", "wy", "wz", "e_norm",
         "X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
        + [f"s{i}" for i in range(num_features)]
        + ["status", "condition_number"]
        + [f"{c}{i}" for i in range(num_points) for c in ("u", "v")]
        + [f"Z{i}" for i in range(num_points)]
        + ["pixel_error_rms"]
        + [f"q{i + 1}" for i in range(num_positions)]
        + list(optional)
        + (["true_pixel_error_rms"] if true_pixels else [])
    )


def pixel_error_rms(pixels, desired_pixels):
    """√(mean_i ‖p_i − p*_i‖²) over the points (the last-but-one axis) [px]."""
    d = np.asarray(pixels, dtype=float) - np.asarray(desired_pixels, dtype=float)
    return np.sqrt(np.mean(np.sum(d * d, axis=-1), axis=-1))
