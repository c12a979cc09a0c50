"""The chapter's three panels for a servo run (Figs. 34.2–34.4): image-plane point
trajectories, the camera twist over time, the 3-D camera path."""

import matplotlib

matplotlib.use("Agg")  # Headless: runs write files, never open windows.
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u  # noqa: E402


def camera_path_in_desired_frame(trace, X_CdO):
    """The camera origin in the desired camera frame C*, from the trace's X_CO columns."""
    t = trace[["X_CO_x", "X_CO_y", "X_CO_z"]]
    R = rotation_from_theta_u(trace[["X_CO_tux", "X_CO_tuy", "X_CO_tuz"]])
    X_CdC = np.asarray(X_CdO) @ inverse_pose(homogeneous(R, t))
    return X_CdC[:, :3, 3]


def plot_servo_run(trace, *, desired_pixels, image_size, X_CdO, path, title=""):
    """Writes the three panels to ``path`` (PNG).

    Args:
        trace: a Trace with columns t, vx…wz, X_CO_*, and u0, v0, u1, v1, … (pixels).
        desired_pixels: (N, 2) desired pixel positions of the points.
        image_size: (width, height) of the image in pixels.
        X_CdO: 4×4 desired target pose in the camera frame.
    """
    base = "base_x" in trace.columns  # A wheeled base: its path from above too.
    panels = 4 if base else 3
    fig, axes = plt.subplots(1, panels, figsize=(16 + 5 * (panels - 3), 5))
    fig.suptitle(title)

    ax = axes[0]
    us, vs = trace.columns_with_prefix("u"), trace.columns_with_prefix("v")
    for i, (u_name, v_name) in enumerate(zip(us, vs)):
        u, v = trace[u_name], trace[v_name]
        ax.plot(u, v, "-", color=f"C{i}", lw=1.5)
        if len(u):  # A run that failed before its first sample has no start.
            ax.plot(u[0], v[0], "o", color=f"C{i}", mfc="none", ms=8)
    if len(us) > 1:  # The centre of the points, as Fig. 34.2(a) draws it.
        ax.plot(trace[us].mean(axis=1), trace[vs].mean(axis=1), "--", color="0.5",
                lw=1.0, label="centre (not servoed)")
    desired = np.asarray(desired_pixels)
    ax.plot(desired[:, 0], desired[:, 1], "x", color="r", ms=10, mew=2, label="desired")
    ax.set_xlim(0, image_size[0])
    ax.set_ylim(image_size[1], 0)  # Image rows grow downwards.
    ax.set_aspect("equal")
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.set_title("image-plane trajectories (o start, x desired)")
    ax.legend(loc="lower right")

    ax = axes[1]
    t = trace["t"]
    for name, scale, style in (("vx", 100, "-"), ("vy", 100, "-"), ("vz", 100, "-"),
                               ("wx", 180 / np.pi, "--"), ("wy", 180 / np.pi, "--"),
                               ("wz", 180 / np.pi, "--")):
        unit = "cm/s" if name.startswith("v") else "deg/s"
        ax.plot(t, scale * trace[name], style, label=f"{name} ({unit})")
    ax.set_xlabel("t (s)")
    ax.set_title("camera twist v_c")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)

    fig.delaxes(axes[2])
    ax = fig.add_subplot(1, panels, 3, projection="3d")
    p = 100 * camera_path_in_desired_frame(trace, X_CdO)
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "b-")
    if len(p):
        ax.scatter(*p[0], color="b", marker="o", label="start")
    ax.scatter(0, 0, 0, color="r", marker="x", s=60, label="desired")
    # One scale on all three axes, so that round-off on an axis the camera does not
    # move along is not blown up into a path.
    points = np.vstack([p, np.zeros((1, 3))])
    middle = 0.5 * (points.max(axis=0) + points.min(axis=0))
    half = max(0.5 * np.ptp(points, axis=0).max(), 0.5)
    ax.set_xlim(middle[0] - half, middle[0] + half)
    ax.set_ylim(middle[1] - half, middle[1] + half)
    ax.set_zlim(middle[2] - half, middle[2] + half)
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_zlabel("z (cm)")
    ax.set_title("camera path in the desired camera frame")
    ax.legend()
    if base:
        _plot_base_path(axes[3], trace)

    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_base_path(ax, trace):
    """A ground robot's path from above (the trace's base_x, base_y, base_theta),
    with its heading every second."""
    x, y, theta, t = trace["base_x"], trace["base_y"], trace["base_theta"], trace["t"]
    ax.plot(x, y, "k-", lw=1.5)
    if len(x):
        ax.plot(x[0], y[0], "o", color="k", mfc="none", ms=8, label="start")
        ax.plot(x[-1], y[-1], "s", color="k", ms=6, label="end")
        every = np.flatnonzero(np.diff(np.floor(t), prepend=-1.0) > 0)
        ax.quiver(x[every], y[every], np.cos(theta[every]), np.sin(theta[every]),
                  angles="xy", scale=25, width=0.004, color="C0", label="heading")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("base path (from above)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
