"""Closed-loop properties of the free-camera diagram: the chapter's geometric
interpretation of the L̂ choices (34.2.3), the laws applied row by row for the
schemes without a reference trace here, and the CLI outputs."""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from drake_vs.diagrams.free_camera import load_scenario, simulate
from drake_vs.spatial import homogeneous, inverse_pose, rotation_from_theta_u
from fixtures_geometry import GAIN, SQUARE
from fixtures_paths import DIAGRAMS, REPO
from fixtures_reference_math import L_points

TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]
POSE = ["X_CO_x", "X_CO_y", "X_CO_z", "X_CO_tux", "X_CO_tuy", "X_CO_tuz"]


def _run(name, scheme_changes=None, **changes):
    """Simulates a shipped scenario with some fields (and some of its scheme
    config's, ``scheme_changes``) changed; returns (trace, summary)."""
    scenario = load_scenario(filename=DIAGRAMS / name)
    for key, value in changes.items():
        setattr(scenario, key, value)
    if scheme_changes:
        scenario.scheme = dataclasses.replace(scenario.scheme, **scheme_changes)
    result = simulate(scenario)
    return result.trace, result.summary


def _desired_points():
    p = SQUARE + [0, 0, 0.75]
    return (p[:, :2] / p[:, 2:]).ravel(), p[:, 2]


@pytest.mark.parametrize("mode", ["current", "desired", "mean"])
def test_rotation_90_geometric_interpretation(mode):
    trace, summary = _run(f"free_camera_rot90_{mode}.yaml")
    assert summary["status"] == "converged"
    assert summary["scheme"] == "ibvs_points" and summary["interaction"] == mode
    z = trace["X_CO_z"]
    linear_speed = np.linalg.norm(trace[["vx", "vy", "vz"]], axis=1)
    if mode == "current":  # The camera retreats along the optical axis.
        assert z.max() > z[0] + 0.1
    elif mode == "desired":  # It moves forward.
        assert z.min() < z[0] - 0.1
    else:  # A pure rotation about the optical axis.
        assert linear_speed.max() < 1e-9
        assert np.abs(trace[["wx", "wy"]]).max() < 1e-9
        assert np.abs(z - 0.75).max() < 1e-9


def test_rotation_180_current_induces_no_rotation():
    trace, summary = _run("free_camera_rot180_current.yaml")
    assert summary["status"] in ("diverged", "max_steps")
    assert np.all(np.isfinite(trace.data))
    # No rotation is induced: ω stays 0 and the rotation stays π about the axis.
    assert np.abs(trace[["wx", "wy", "wz"]]).max() < 1e-9
    theta = np.linalg.norm(trace[["X_CO_tux", "X_CO_tuy", "X_CO_tuz"]], axis=1)
    assert np.abs(theta - np.pi).max() < 1e-9
    assert trace["X_CO_z"][-1] > 10 * trace["X_CO_z"][0]  # It only retreats.


@pytest.mark.parametrize("mode", ["desired", "mean"])
def test_tutorial_other_modes_apply_their_law_each_row(mode):
    trace, summary = _run("free_camera_tutorial.yaml",
                          scheme_changes={"interaction": mode})
    assert summary["status"] == "converged"
    s_star, Z_star = _desired_points()
    L_star = L_points(s_star, Z_star)
    for row in range(0, len(trace), 25):
        s = trace[[f"s{i}" for i in range(8)]][row]
        Z = trace[[f"Z{i}" for i in range(4)]][row]
        L = L_star if mode == "desired" else 0.5 * (L_points(s, Z) + L_star)
        v = -GAIN * np.linalg.pinv(L, rcond=1e-6) @ (s - s_star)
        np.testing.assert_allclose(trace[TWIST][row], v, rtol=0, atol=1e-12)


def test_pbvs_cstar_tc_applies_34_25_and_moves_on_a_line():
    trace, summary = _run("free_camera_pbvs_cstar_tc.yaml")
    assert summary["status"] == "converged"
    pose = trace[POSE]
    X_CO = homogeneous(rotation_from_theta_u(pose[:, 3:]), pose[:, :3])
    X_CdO = homogeneous(np.eye(3), [0, 0, 0.75])
    X_CdC = X_CdO @ inverse_pose(X_CO)
    t, R = X_CdC[:, :3, 3], X_CdC[:, :3, :3]
    v = -GAIN * np.einsum("nji,nj->ni", R, t)  # −λ Rᵀ ᶜ*t_c
    np.testing.assert_allclose(trace[["vx", "vy", "vz"]], v, rtol=0, atol=1e-12)
    # The camera origin in C* heads straight to the goal (Fig. 34.10): exactly so in
    # continuous time; with the twist held over each period the path bows off the
    # line, by an amount that is first order in the period.
    def max_off_line(t):
        direction = t[0] / np.linalg.norm(t[0])
        return np.linalg.norm(t - np.outer(t @ direction, direction), axis=1).max()

    deviation = max_off_line(t)
    assert deviation < 2e-3 * np.linalg.norm(t[0])
    fine, _ = _run("free_camera_pbvs_cstar_tc.yaml", period=0.01, max_steps=4000)
    pose = fine[POSE]
    X_CO = homogeneous(rotation_from_theta_u(pose[:, 3:]), pose[:, :3])
    fine_deviation = max_off_line((X_CdO @ inverse_pose(X_CO))[:, :3, 3])
    assert 3.0 < deviation / fine_deviation < 5.0  # Period / 4 → deviation / 4.


def test_cli_writes_trace_summary_and_plots(tmp_path):
    out = tmp_path / "run"
    result = subprocess.run(
        [sys.executable, "-m", "drake_vs", "run",
         str(DIAGRAMS / "free_camera_tutorial.yaml"), "--out", str(out)],
        cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "converged" and summary["steps"] == 648
    assert summary["final_error"] < 1e-6
    header = (out / "trace.csv").read_text().splitlines()[0].split(",")
    expected = ("k,t,vx,vy,vz,wx,wy,wz,e_norm,X_CO_x,X_CO_y,X_CO_z,"
                "X_CO_tux,X_CO_tuy,X_CO_tuz").split(",")
    assert header[:len(expected)] == expected
    assert header[len(expected):len(expected) + 8] == [f"s{i}" for i in range(8)]
    assert (out / "plots.png").stat().st_size > 20_000


@pytest.mark.parametrize("old, new, named", [
    ("scheme: !IbvsPoints {interaction: current}", "scheme: !IbvsBanana {}", "scheme"),
    ("scheme: !IbvsPoints {interaction: current}", "scheme: ibvs_points", "scheme"),
    ("scheme: !IbvsPoints {interaction: current}", "interaction: current", "interaction"),
])
def test_cli_reports_a_bad_scenario_cleanly(tmp_path, old, new, named):
    text = (DIAGRAMS / "free_camera_tutorial.yaml").read_text()
    assert old in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace(old, new))
    result = subprocess.run(
        [sys.executable, "-m", "drake_vs", "run", str(bad), "--out", str(tmp_path / "o")],
        cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert named in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "o").exists()
