"""The schemes of 34.3–34.5 on the free-camera diagram: each runs from its YAML,
and each shows the property the chapter states for it (straight lines in the image
or in 3-D, exponential decay, no retreat at 160°, a pure rotation at 90°)."""

import json

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.diagrams.free_camera import load_scenario, simulate
from drake_vs.loops import scheme_configs as sc
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u
from fixtures_paths import DIAGRAMS

POSE = ["X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]
SCENARIOS = sorted(p.name for p in DIAGRAMS.glob("free_camera_*.yaml"))
X_CdO = homogeneous(np.eye(3), [0.0, 0.0, 0.75])
# 34.2.3's 180° turn about the optical axis defeats IBVS on points: L̂ = L_e only
# retreats (until the depth limit), L̂ = L_e* approaches until the points leave
# the image, the mean becomes singular (huge twists, then the depth limit).
ENDS = {"free_camera_rot180_current.yaml": "diverged",
        "free_camera_rot180_desired.yaml": "features_lost",
        "free_camera_rot180_mean.yaml": "diverged",
        # Noisy points: the measured ‖e‖ never falls below the noise, so the run
        # is the 60 s it is judged over (test_diagram_free_camera_lqg).
        "free_camera_lqg.yaml": "max_steps",
        # A moving target: a tracking run lasts its duration (34.8), unless the
        # target leaves the image.
        "free_camera_tracking_constant_velocity.yaml": "tracking",
        "free_camera_tracking_sinusoid.yaml": "tracking",
        "free_camera_tracking_occluded.yaml": "tracking",
        "free_camera_target_leaves_image.yaml": "features_lost",
        # Fig. 34.6: L̂ = L_e attracted to e ≠ 0 with v = 0 (34.2.4).
        "free_camera_fig34_6_local_minimum.yaml": "local_minimum"}


def _run(name, **changes):
    """Simulates a shipped scenario with some fields changed; (trace, summary)."""
    scenario = load_scenario(filename=DIAGRAMS / name)
    for key, value in changes.items():
        setattr(scenario, key, value)
    result = simulate(scenario)
    return result.trace, result.summary


def _poses(trace):
    pose = trace[POSE]
    return homogeneous(rotation_from_theta_u(pose[:, 3:]), pose[:, :3])


def _off_line(path):
    """Largest distance of a path's points from the chord joining its ends,
    relative to the chord's length."""
    start, end = path[0], path[-1]
    chord = end - start
    length = np.linalg.norm(chord)
    d = path - start
    off = d - np.outer(d @ chord / length ** 2, chord)
    return np.linalg.norm(off, axis=1).max() / length


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scheme_runs_from_its_yaml_with_the_cli(name, tmp_path):
    assert main(["run", str(DIAGRAMS / name), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == ENDS.get(name, "converged"), summary
    scheme = load_scenario(filename=DIAGRAMS / name).scheme
    assert summary["scheme"] == scheme.name
    assert summary["interaction"] == getattr(scheme, "interaction", None)
    assert (tmp_path / "plots.png").stat().st_size > 10_000
    assert (tmp_path / "trace.csv").stat().st_size > 0


def test_pbvs_cto_moves_the_object_origin_on_a_straight_image_line():
    # Fig. 34.9: with s = (ᶜt_o, θu) the image of O goes straight to its goal.
    trace, summary = _run("free_camera_pbvs_cto.yaml")
    t = _poses(trace)[:, :3, 3]
    origin_image = t[:, :2] / t[:, 2:]
    assert summary["status"] == "converged"
    assert _off_line(origin_image) < 2e-3  # Measured 4e-4 (the held twist bows it).


def test_hybrid_25d_reference_point_goes_straight_and_e_decays_exponentially():
    trace, summary = _run("free_camera_hybrid_25d.yaml")
    assert summary["status"] == "converged"
    centre = _poses(trace)[:, :3, 3]  # The reference point is the target's centre.
    assert _off_line(centre[:, :2] / centre[:, 2:]) < 2e-3
    # ė = −λe: every component of e shrinks by the same factor each period,
    # about exp(−λ T) (to first order in T).
    e = trace[[f"s{i}" for i in range(6)]].copy()
    e[:, :2] -= centre[-1, :2] / centre[-1, 2]  # s* of (x, y); log ρ and θu: s* = 0.
    ratio = np.linalg.norm(e[1:200], axis=1) / np.linalg.norm(e[:199], axis=1)
    np.testing.assert_allclose(ratio, np.exp(-0.5 * 0.04), rtol=2e-3)


def test_hybrid_tc_xg_moves_the_camera_and_x_g_on_straight_lines():
    # Fig. 34.13: ᶜ*t_c is controlled like in PBVS (a straight 3-D path), x_g like an
    # image point (a straight image path).
    trace, summary = _run("free_camera_hybrid_tc_xg.yaml")
    assert summary["status"] == "converged"
    X_CO = _poses(trace)
    camera_in_desired = (X_CdO @ inverse_pose(X_CO))[:, :3, 3]
    assert _off_line(camera_in_desired) < 5e-3
    centre = X_CO[:, :3, 3]
    assert _off_line(centre[:, :2] / centre[:, 2:]) < 5e-3


@pytest.mark.parametrize("name, depth_range", [
    ("free_camera_rot160_ibvs_points.yaml", (1.0, 6.1)),   # retreats 6×
    ("free_camera_switching.yaml", (1.0, 3.1)),            # IBVS, then PBVS
    ("free_camera_rot160_partitioned.yaml", (0.72, 1.08)),
    ("free_camera_rot160_ibvs_polar.yaml", (1.0, 1.0)),
    ("free_camera_rot160_hybrid_25d.yaml", (1.0, 1.0)),
])
def test_rotation_of_160_deg_about_the_optical_axis(name, depth_range):
    # Fig. 34.14: IBVS on points retreats far along the optical axis (measured
    # Z/Z* up to 6.0); switching cuts the retreat short (3.05), the partitioned
    # law moves a little along the axis, polar and 2.5-D turn in place.
    trace, summary = _run(name)
    assert summary["status"] == "converged"
    low, high = depth_range
    assert summary["min_depth"] / 0.75 >= low - 1e-9
    assert summary["max_depth"] / 0.75 <= high + 1e-9
    if name == "free_camera_rot160_ibvs_points.yaml":
        assert summary["max_depth"] / 0.75 > 5.0
    # The laws of their own (partitioned, switching) have no single L̂ to report.
    condition = trace["condition_number"]
    if name in ("free_camera_switching.yaml", "free_camera_rot160_partitioned.yaml"):
        assert np.all(np.isnan(condition))
    elif name == "free_camera_rot160_ibvs_points.yaml":
        assert np.all(np.isfinite(condition)) and np.all(condition >= 1.0)


def test_switching_reports_its_active_law_and_switches_to_pbvs():
    trace, summary = _run("free_camera_switching.yaml")
    law = trace["active_law"]
    assert law[0] == 0 and law[-1] == 1  # IBVS first, PBVS at the end.
    switches = np.flatnonzero(np.diff(law))
    assert len(switches) == 1
    # It switched when ½‖e_P‖² passed γ_P = 4 (it starts at ½θ² = 3.9).
    assert 10 < switches[0] < 40


def test_planned_trajectory_starts_at_s0_and_is_tracked():
    # 34.5.3: s*(0) = s(0), so e starts at 0 and, with the feed-forward, stays
    # small while s*(t) moves; without a plan e starts at ‖s(0) − s*‖.
    planned, summary = _run("free_camera_planned.yaml")
    direct, _ = _run("free_camera_tutorial.yaml")
    assert planned["e_norm"][0] < 1e-12
    during = planned["t"] <= 4.0
    assert planned["e_norm"][during].max() < 0.02 * direct["e_norm"][0]
    assert summary["status"] == "converged"
    assert planned["t"][-1] > 4.0  # Not "converged" at t = 0, where e = 0.


@pytest.mark.parametrize("mode", ["current", "desired", "mean"])
def test_polar_features_make_a_90_deg_turn_a_pure_rotation(mode):
    # 34.2.6: in (ρ, θ) a rotation about the optical axis changes θ alone, so every
    # L̂ choice commands ω_z only — unlike Cartesian points (34.2.3).
    trace, summary = _run("free_camera_rot90_" + mode + ".yaml",
                          scheme=sc.IbvsPolar(interaction=mode))
    assert summary["status"] == "converged"
    assert summary["scheme"] == "ibvs_polar" and summary["interaction"] == mode
    v = trace[["vx", "vy", "vz", "wx", "wy"]]
    assert np.abs(v).max() < 1e-12
    assert np.abs(trace["wz"]).max() > 0.1


def test_hybrid_25d_from_the_homography_matches_ground_truth():
    # ᶜ*R_c and ρ_Z from the homography of the exact image points are the true
    # ones: the same features, row for row, while the camera is far from the goal.
    # Near it (‖t‖/d* → 0) the decomposition's rotation carries ~1e-5 rad of
    # round-off, which slows the last decade (879 steps to 1e-6 instead of 684).
    truth, _ = _run("free_camera_hybrid_25d.yaml")
    measured, summary = _run("free_camera_hybrid_25d_homography.yaml")
    assert summary["status"] == "converged"
    columns = [f"s{i}" for i in range(6)]
    np.testing.assert_allclose(measured[columns][:300], truth[columns][:300], atol=1e-7)
