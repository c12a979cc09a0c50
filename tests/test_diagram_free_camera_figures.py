"""Figs. 34.2–34.4: the ViSP tutorial start with the three analytic choices of L̂
(34.2.2), each showing what the chapter says of its image and camera paths:
L̂ = L_e gives almost straight image paths (Fig. 34.3), L̂ = L_e* converges but
with curved image paths and the least direct camera path (Fig. 34.2), the mean
has no large velocity oscillations and the straightest camera path (Fig. 34.4)."""

import numpy as np
import pytest

from drake_vs.diagrams.free_camera import load_scenario, simulate
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u
from fixtures_paths import DIAGRAMS

FIGURES = {"current": "free_camera_tutorial.yaml",       # Fig. 34.3
           "desired": "free_camera_fig34_2_desired.yaml",  # Fig. 34.2
           "mean": "free_camera_fig34_4_mean.yaml"}        # Fig. 34.4
POSE = ["X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]
X_CdO = homogeneous(np.eye(3), [0.0, 0.0, 0.75])


def _off_line(path):
    """Largest distance of a path's points from the chord joining its ends,
    relative to the chord's length."""
    chord = path[-1] - path[0]
    d = path - path[0]
    off = d - np.outer(d @ chord / (chord @ chord), chord)
    return np.linalg.norm(off, axis=1).max() / np.linalg.norm(chord)


@pytest.fixture(scope="module")
def runs():
    """mode → (trace, image-path off-line, camera-path off-line)."""
    result = {}
    for mode, name in FIGURES.items():
        scenario = load_scenario(filename=DIAGRAMS / name)
        assert scenario.scheme.interaction == mode
        run = simulate(scenario)
        assert run.summary["status"] == "converged", (mode, run.summary)
        trace = run.trace
        image = max(_off_line(np.column_stack([trace[f"u{i}"], trace[f"v{i}"]]))
                    for i in range(4))
        pose = trace[POSE]
        X_CO = homogeneous(rotation_from_theta_u(pose[:, 3:]), pose[:, :3])
        camera = (X_CdO @ inverse_pose(X_CO))[:, :3, 3]  # Its centre in R_c*.
        result[mode] = (trace, image, _off_line(camera))
    return result


def test_current_gives_almost_straight_image_paths(runs):
    _, image, _ = runs["current"]
    assert image < 0.02
    assert image < runs["desired"][1] / 10 and image < runs["mean"][1] / 10


def test_desired_converges_with_curved_image_paths_and_the_least_direct_camera(runs):
    _, image, camera = runs["desired"]
    assert image > 0.3
    assert camera > max(runs["current"][2], runs["mean"][2])


def test_mean_has_no_large_velocity_oscillations_and_the_straightest_camera(runs):
    trace, image, camera = runs["mean"]
    assert camera < min(runs["current"][2], runs["desired"][2])
    assert runs["current"][1] < image < runs["desired"][1]

    def sign_changes(mode):
        twist = runs[mode][0][TWIST]
        return sum(int(np.count_nonzero(np.diff(np.sign(c[np.abs(c) > 1e-9])))) for c in twist.T)

    # One sign change over the six components (v_y's), where L̂ = L_e and
    # L̂ = L_e* have five each.
    assert sign_changes("mean") <= 1
    assert sign_changes("mean") < min(sign_changes("current"), sign_changes("desired"))
