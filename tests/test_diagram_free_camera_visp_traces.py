"""The free-camera loop reproduces ViSP's traces row by row (tests/data/visp)."""

import numpy as np
import pytest

from drake_vs.diagrams.free_camera import load_scenario, simulate
from fixtures_paths import DIAGRAMS, VISP_DATA

TOLERANCE = 1e-9

# Our trace column → ViSP's column, for the pose X_CO (translation, θu).
POSE_COLUMNS = {
    "X_CO_x": "cMo_tx", "X_CO_y": "cMo_ty", "X_CO_z": "cMo_tz",
    "X_CO_tux": "cMo_tux", "X_CO_tuy": "cMo_tuy", "X_CO_tuz": "cMo_tuz",
}
TWIST_COLUMNS = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _read_visp(name):
    return np.genfromtxt(VISP_DATA / name, delimiter=",", names=True)


@pytest.fixture(scope="module")
def ibvs_run():
    """(trace, summary) of the tutorial scenario."""
    result = simulate(load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml"))
    return result.trace, result.summary


@pytest.fixture(scope="module")
def pbvs_run():
    """(trace, summary) of the PBVS (ᶜt_o, θu) scenario."""
    result = simulate(load_scenario(filename=DIAGRAMS / "free_camera_pbvs_cto.yaml"))
    return result.trace, result.summary


def _compare(trace, visp, feature_columns):
    assert len(trace) == visp.shape[0]
    np.testing.assert_array_equal(trace["k"], visp["k"])
    twist = trace[TWIST_COLUMNS]
    visp_twist = np.column_stack([visp[c] for c in TWIST_COLUMNS])
    assert np.abs(twist - visp_twist).max() <= TOLERANCE
    pose = trace[list(POSE_COLUMNS)]
    visp_pose = np.column_stack([visp[c] for c in POSE_COLUMNS.values()])
    assert np.abs(pose - visp_pose).max() <= TOLERANCE
    features = trace[[f"s{i}" for i in range(len(feature_columns))]]
    visp_features = np.column_stack([visp[c] for c in feature_columns])
    assert np.abs(features - visp_features).max() <= TOLERANCE
    assert np.abs(trace["e_norm"] - visp["e_norm"]).max() <= TOLERANCE
    np.testing.assert_allclose(trace["t"], visp["t"], rtol=0, atol=1e-12)


def test_ibvs_current_reproduces_visp(ibvs_run):
    trace, summary = ibvs_run
    visp = _read_visp("ibvs4_tutorial_current.csv")
    _compare(trace, visp, [f"{c}{i}" for i in range(1, 5) for c in ("x", "y")])
    assert summary["status"] == "converged"
    assert summary["scheme"] == "ibvs_points" and summary["interaction"] == "current"
    assert summary["steps"] == visp.shape[0]
    assert summary["final_error"] < 1e-6


def test_pbvs_cto_reproduces_visp(pbvs_run):
    trace, summary = pbvs_run
    visp = _read_visp("pbvs_cto.csv")
    _compare(trace, visp, ["cto_x", "cto_y", "cto_z", "tux", "tuy", "tuz"])
    assert summary["status"] == "converged"
    assert summary["scheme"] == "pbvs_cto" and summary["interaction"] is None


def test_trace_rows_follow_the_visp_row_convention(ibvs_run):
    """Row k+1's pose is row k's pose moved by row k's twist over one period."""
    from drake_vs.spatial import (
        homogeneous, inverse_pose, rotation_from_theta_u, se3_exp)

    trace, _ = ibvs_run
    pose = trace[list(POSE_COLUMNS)]
    twist = trace[TWIST_COLUMNS]
    X_CO = homogeneous(rotation_from_theta_u(pose[:, 3:]), pose[:, :3])
    moved = inverse_pose(se3_exp(twist[:-1], 0.04)) @ X_CO[:-1]
    assert np.abs(moved - X_CO[1:]).max() < 1e-12
