"""``drake-vs sweep``: a bad campaign or argument exits 2 with one line on
stderr and nothing run; a tiny campaign runs and writes its outputs."""

import json
import subprocess
import sys

import pytest

from drake_vs.cli import main
from fixtures_campaigns import write_tiny


def _refused(capsys, argv, *words):
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("drake-vs: error: ")
    for word in words:
        assert word in lines[0]


@pytest.mark.parametrize("edit, words", [
    (("engine: diagram", "engine: fast"), ("engine", "fast")),
    (("runs: 2", "runs: -3"), ("runs",)),
    (("runs: 2", "runs: 2.5"), ("runs",)),
    (("seed: 7", "seed: .nan"), ("seed",)),
    (("roll_deg: [0, 120]", "roll_deg: [120, 0]"), ("start.roll_deg",)),
    (("roll_deg: [0, 120]", "roll_deg: [0, .inf]"), ("start.roll_deg[1]",)),
    (("tilt_deg: [0, 20]", "tilt_deg: [0, 95]"), ("start.tilt_deg[1]",)),
    (("scheme.interaction: current", "scheme.interactionn: current"),
     ("variants[0]", "scheme.interactionn")),
    (("scheme.interaction: current", "scheme.interaction: sideways"),
     ("variants[0]", "interaction", "sideways")),
    (("scenario: free_camera_tutorial.yaml", "scenario: nowhere.yaml"), ("scenario",)),
    (("chunk_size: 2", "chunk_size: 0.5"), ("chunk_size",)),
    (("name: tiny", "name: tiny\nrunz: 3"), ("runz", "unknown field")),
    (("tilt_deg: [0, 20]", "tilt_degs: [0, 20]"), ("start.tilt_degs", "unknown field")),
    (("{name: current,", "{name: current, sett: {}, "), ("variants[0].sett",)),
    (("{name: mean_adaptive,", "{name: current,"), ("variants[1].name", "twice")),
    (("variants:", "faults: [{name: f, intrinsics_error: 0.7}]\nvariants:"),
     ("faults[0].intrinsics_error",)),
    (("variants:", "faults: [{name: f, camera_mount_error_mm: -1}]\nvariants:"),
     ("faults[0].camera_mount_error_mm",)),
    (("variants:", "faults: [{name: f, camera_mount_error_deg: .nan}]\nvariants:"),
     ("faults[0].camera_mount_error_deg",)),
    (("variants:", "faults: [{name: f, set: {intrinsics_error: 0.9}}]\nvariants:"),
     ("faults[0]", "intrinsics_error")),
    (("engine: diagram", "engine: batched\nrunz: 1"), ("runz",)),
    (("runs: 2", "runs: 2\ngrid: true"), ("runs", "grid")),
])
def test_a_bad_campaign_exits_2_with_one_line(tmp_path, capsys, edit, words):
    path = write_tiny(tmp_path, runs=2)
    text = path.read_text()
    assert edit[0] in text
    path.write_text(text.replace(edit[0], edit[1], 1))
    _refused(capsys, ["sweep", str(path), "--out", str(tmp_path / "out")], *words)
    assert not (tmp_path / "out" / "rows.csv").exists()


@pytest.mark.parametrize("argv, words", [
    (["--backend", "threads"], ("--backend", "threads")),
    (["--workers", "0"], ("--workers",)),
    (["--format", "parquet"], ("pyarrow",)),
    (["--scheduler", "tcp://127.0.0.1:8786"], ("--scheduler", "--backend dask")),
])
def test_bad_arguments_exit_2(tmp_path, capsys, argv, words):
    path = write_tiny(tmp_path, runs=2)
    if "parquet" in argv:
        import importlib.util

        assert importlib.util.find_spec("pyarrow") is None, "pyarrow is installed here"
    _refused(capsys, ["sweep", str(path), "--out", str(tmp_path / "out"), *argv], *words)


def test_dask_missing_is_refused_naming_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import → ImportError
    path = write_tiny(tmp_path, runs=2)
    _refused(capsys, ["sweep", str(path), "--out", str(tmp_path / "out"), "--backend",
                      "dask"], "pip install drake_vs[distributed]")


def test_a_tiny_campaign_runs_and_writes_its_outputs(tmp_path):
    path = write_tiny(tmp_path, runs=2)
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "drake_vs", "sweep", str(path), "--out",
                           str(out), "--workers", "2"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert "tiny: 4 runs" in done.stdout
    for name in ("rows.csv", "campaign.json", "census.csv", "basin.png"):
        assert (out / name).stat().st_size > 0, name
    info = json.loads((out / "campaign.json").read_text())
    assert info["state"] == "done" and info["seed"] == 7
    assert sum(info["counts"].values()) == 4
    assert set(info["versions"]) >= {"python", "drake", "numpy", "opencv", "matplotlib"}
    census = (out / "census.csv").read_text().splitlines()
    assert census[0].startswith("variant,fault,runs")
    assert [line.split(",")[:3] for line in census[1:]] == [
        ["current", "none", "2"], ["mean_adaptive", "none", "2"]]
