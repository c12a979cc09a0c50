"""The free camera writes a Meshcat recording too: opened in headless Chromium,
the scene holds the target points and outline, the camera's path and its frustum,
and the recording moves the frustum over the whole run."""

import json

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.reporting.browser import find_chromium, meshcat_scene_report
from fixtures_outputs import read_run_outputs
from fixtures_paths import DIAGRAMS


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("free_camera_run")
    assert main(["run", str(DIAGRAMS / "free_camera_tutorial.yaml"), "--out",
                 str(out)]) == 0
    return out


def test_run_writes_every_output(run_dir):
    summary = read_run_outputs(run_dir)
    assert summary["status"] == "converged" and summary["steps"] == 648


def test_recording_shows_the_target_and_the_camera_path(run_dir):
    if find_chromium() is None:
        pytest.skip("headless Chromium not found: `apt-get install -y chromium` "
                    "(Debian) to run this test; .ci/run installs it")
    summary = json.loads((run_dir / "summary.json").read_text())
    report = meshcat_scene_report(run_dir / "meshcat.html", timeout_s=300)
    nodes = report["nodes"]
    for i in range(4):
        assert f"/target/point{i}" in nodes
    assert nodes["/target/outline"]["objects"] == ["Line"]
    assert nodes["/camera/trajectory"]["objects"] == ["Line"]
    assert nodes["/camera/frustum"]["objects"] == ["LineSegments"]
    roots = {clip["root"]: clip for clip in report["animation"]}
    assert roots["frustum"]["duration"] == pytest.approx(summary["final_time"], abs=0.05)
    frustum = {k["name"]: k for k in roots["frustum"]["tracks"]}
    positions = np.reshape(frustum[".position"]["values"], (-1, 3))
    assert len(positions) > 0.9 * summary["steps"]
    # The tutorial camera ends 0.75 m in front of the target, having moved
    # ~0.3 m from its start (the world frame is the initial camera frame).
    np.testing.assert_allclose(positions[0], [0.0, 0.0, 0.0], atol=1e-9)
    assert np.linalg.norm(positions[-1] - positions[0]) > 0.1
