"""``drake-vs run diagrams/arm_ibvs.yaml --out DIR`` writes DIR/meshcat.html, a
Meshcat recording that plays offline: opened in headless Chromium, the scene
(arm, plate, camera path and frustum) loads and the recording animates the arm.
The screenshot goes to outputs/tests/arm_meshcat.png: look at it."""

import json
import shutil

import numpy as np
import pytest

from drake_vs.cli import main
from drake_vs.reporting.browser import find_chromium, meshcat_scene_report, screenshot_html
from fixtures_outputs import read_run_outputs
from fixtures_paths import DIAGRAMS, REPO

SCREENSHOT = REPO / "outputs" / "tests" / "arm_meshcat.png"
ARM_BODIES = ("base_link", "link1", "link2", "link3", "link4", "link5", "link6")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """One kinematic run of the demo scenario through the command line."""
    out = tmp_path_factory.mktemp("arm_run")
    scenario = out / "scenario.yaml"
    text = (DIAGRAMS / "arm_ibvs.yaml").read_text().replace(
        "dynamics: dynamic", "dynamics: kinematic")
    assert "dynamics: kinematic" in text
    scenario.write_text(text)
    assert main(["run", str(scenario), "--out", str(out)]) == 0
    return out


def test_run_writes_every_output(run_dir):
    summary = read_run_outputs(run_dir)
    for key in ("status", "steps", "final_error", "final_pixel_error_rms",
                "final_pose_error_mm", "final_pose_error_deg", "min_depth", "max_depth"):
        assert key in summary
    assert summary["status"] == "converged"
    assert (summary["scheme"], summary["interaction"]) == ("ibvs_points", "current")
    assert summary["dynamics"] == "kinematic"
    header = (run_dir / "trace.csv").read_text().splitlines()[0].split(",")
    assert {"pixel_error_rms", "q1", "q6"} <= set(header)


def _colour_fraction(rgb, predicate):
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return float(np.mean(predicate(r, g, b)))


def test_recording_loads_in_headless_chromium(run_dir):
    if find_chromium() is None:
        pytest.skip("headless Chromium not found: `apt-get install -y chromium` "
                    "(Debian) to run this test; .ci/run installs it")
    summary = json.loads((run_dir / "summary.json").read_text())
    # Generous timeouts: software WebGL on 2 busy cores can take a while (CI once
    # spent over 180 s on a 1024×768 screenshot with 8 s of virtual time).
    report = meshcat_scene_report(run_dir / "meshcat.html", timeout_s=300)
    assert report["webgl"].startswith("WebGL")
    nodes = report["nodes"]
    for body in ARM_BODIES:
        assert f"/drake/visualizer/viper850/{body}" in nodes
    assert "/drake/visualizer/target_plate/plate" in nodes
    assert nodes["/camera/trajectory"]["objects"] == ["Line"]
    assert nodes["/camera/frustum"]["objects"] == ["LineSegments"]
    # The recording animates the arm and the frustum over the whole run.
    roots = {clip["root"]: clip for clip in report["animation"]}
    for name in ("link6", "frustum"):
        assert roots[name]["duration"] == pytest.approx(summary["final_time"], abs=0.05)
    frustum = {k["name"]: k for k in roots["frustum"]["tracks"]}
    positions = np.reshape(frustum[".position"]["values"], (-1, 3))
    assert len(positions) > 0.9 * summary["steps"]
    assert np.linalg.norm(positions[0] - positions[-1]) > 0.05  # The camera moved.

    # The picture: written to the outputs, and not blank — the arm's orange links,
    # the red disk and the magenta camera path and frustum are all in it.
    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
    screenshot_html(run_dir / "meshcat.html", SCREENSHOT, timeout_s=300)
    shutil.copy(SCREENSHOT, run_dir / "meshcat.png")
    import matplotlib.image

    rgb = (matplotlib.image.imread(SCREENSHOT)[..., :3] * 255).astype(np.uint8)
    assert rgb.std() > 20
    assert _colour_fraction(rgb, lambda r, g, b: (r > 200) & (g > 100) & (g < 180)
                            & (b < 80)) > 0.01                           # orange links
    assert _colour_fraction(rgb, lambda r, g, b: (r > 200) & (g < 80) & (b < 80)) > 1e-4
    assert _colour_fraction(rgb, lambda r, g, b: (r > 150) & (b > 150) & (g < 100)) > 1e-4


def test_live_meshcat_run_prints_its_address(tmp_path, capsys):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text((DIAGRAMS / "arm_ibvs.yaml").read_text().replace(
        "dynamics: dynamic", "dynamics: kinematic").replace(
        "max_steps: 300", "max_steps: 6"))
    assert main(["run", str(scenario), "--out", str(tmp_path), "--meshcat"]) == 0
    printed = capsys.readouterr().out
    assert "Meshcat: http://localhost:" in printed
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["steps"] == 6 and summary["status"] == "max_steps"
    # Paced at real time: 5 periods of 1/30 s take at least their 0.167 s.
    assert summary["wall_time_s"] > 5 / 30
