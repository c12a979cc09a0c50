"""``drake-vs run``'s refusals before a run: exit code 2, one line on stderr that
names the file or the field, no traceback, and no output folder."""

import pytest

from drake_vs.cli import main
from fixtures_paths import DIAGRAMS

TUTORIAL = (DIAGRAMS / "free_camera_tutorial.yaml").read_text()


def _refused(capsys, argv, out, word):
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drake-vs: error: "), err
    assert word in lines[0], lines[0]
    assert "Traceback" not in err
    assert not out.exists()
    return lines[0]


@pytest.mark.parametrize("text, word", [
    ("diagram: free_camera\ngain: [0.5\n", "scenario.yaml"),       # YAML syntax
    ("diagram: free_camera\n\tgain: 0.5\n", "scenario.yaml"),      # a tab indent
    ("diagram: [free_camera]\n", "diagram"),
    ("diagram: nowhere\n", "diagram"),
    ("gain: 0.5\n", "diagram"),
    (TUTORIAL.replace("gain: 0.5", "gain: -0.5"), "gain"),
    (TUTORIAL.replace("scheme: !IbvsPoints {interaction: current}",
                      "scheme: ibvs_points"), "scheme"),
])
def test_bad_scenario_files(tmp_path, capsys, text, word):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    _refused(capsys, ["run", str(scenario), "--out", str(out)], out, word)


def test_missing_file_and_folder_given_as_the_scenario(tmp_path, capsys):
    out = tmp_path / "out"
    _refused(capsys, ["run", str(tmp_path / "absent.yaml"), "--out", str(out)], out,
             "no such file")
    _refused(capsys, ["run", str(tmp_path), "--out", str(out)], out, "is a folder")


def test_out_at_an_existing_file(tmp_path, capsys):
    out = tmp_path / "a_file"
    out.write_text("")
    assert main(["run", str(DIAGRAMS / "free_camera_tutorial.yaml"), "--out",
                 str(out)]) == 2
    line = capsys.readouterr().err.strip()
    assert line.startswith("drake-vs: error: --out") and "not a folder" in line
    assert out.read_text() == ""
