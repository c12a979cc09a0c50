"""The camera's renderer: RenderEngineVtk by default, RenderEngineGl where an X
display works, refused at build time (one line naming the field) where none does,
without the process ending; "auto" falls back to vtk. Where a display works, GL
finds the disks where VTK does (each engine in a child process of its own: the
two in one process end it with an X error)."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from drake_vs.diagrams import arm_ibvs
from drake_vs.loops.arm_settings import ArmSettings
from drake_vs.scenes.rgbd_camera import (
    RENDERERS,
    frame_camera_config,
    gl_display_problem,
    resolve_renderer,
)
from fixtures_paths import DIAGRAMS

# A display number nothing listens on (no X socket for it).
SILENT_DISPLAY = next(f":{n}" for n in range(4099, 4199)
                      if not pathlib.Path(f"/tmp/.X11-unix/X{n}").exists())

# Renders the shipped arm scenario's start image with argv[1] and prints the
# detected disk centres (None where not found) as JSON.
_CENTRES = """
import json, sys
import numpy as np
from pydrake.systems.framework import DiagramBuilder
from drake_vs.diagrams import arm_ibvs
from drake_vs.scenes.arm_station import AddArmStation
from drake_vs.scenes.rgbd_camera import AddRgbdCamera
from drake_vs.vision.disks import detect_disks
scenario = arm_ibvs.load_scenario(filename=sys.argv[2])
scenario.renderer = sys.argv[1]
setup = arm_ibvs.resolve(scenario)
builder = DiagramBuilder()
station = AddArmStation(builder, X_WO=setup.X_WO, q_initial=setup.q_initial)
sensor = AddRgbdCamera(builder, setup.camera_config, plant=station.plant,
                       scene_graph=station.scene_graph)
builder.ExportInput(station.velocity_command, "velocity")
diagram = builder.Build()
context = diagram.CreateDefaultContext()
diagram.get_input_port(0).FixValue(context, np.zeros(6))
image = sensor.GetOutputPort("color_image").Eval(sensor.GetMyContextFromRoot(context))
found = detect_disks(image.data)
print(json.dumps({"class": setup.camera_config.renderer_class,
                  "uv": [c.tolist() if f else None for c, f in zip(found.uv, found.found)]}))
"""


def _start_centres(renderer):
    child = subprocess.run(
        [sys.executable, "-c", _CENTRES, renderer, str(DIAGRAMS / "arm_ibvs.yaml")],
        capture_output=True, text=True, timeout=300)
    assert child.returncode == 0, child.stderr[-2000:]
    return json.loads(child.stdout.strip().splitlines()[-1])


def _assert_one_line_naming_renderer(error):
    message = str(error.value)
    assert message.startswith("renderer: ") and "\n" not in message, message


def test_vtk_is_the_default_and_needs_no_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    assert ArmSettings().renderer == "vtk"
    assert arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml").renderer == "vtk"
    config = frame_camera_config(name="c", image_size=(320, 240), fov_y_deg=45.0,
                                 base_frame="viper850::camera_optical", z_far=3.0)
    assert (config.renderer_name, config.renderer_class) == ("vtk", "RenderEngineVtk")
    assert resolve_renderer("renderer", "vtk") == "vtk"


@pytest.mark.parametrize("value", ["opengl", "GL", "", 3, None, ["gl"]])
def test_an_unknown_renderer_is_refused_naming_the_field(value):
    with pytest.raises(ValueError) as error:
        resolve_renderer("renderer", value)
    _assert_one_line_naming_renderer(error)
    assert all(choice in str(error.value) for choice in RENDERERS)


def test_gl_without_a_display_is_refused_and_auto_falls_back_to_vtk(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(ValueError) as error:
        resolve_renderer("renderer", "gl")
    _assert_one_line_naming_renderer(error)
    assert "DISPLAY is not set" in str(error.value)
    assert resolve_renderer("renderer", "auto") == "vtk"
    config = frame_camera_config(name="c", image_size=(320, 240), fov_y_deg=45.0,
                                 base_frame="viper850::camera_optical", z_far=3.0,
                                 renderer="auto")
    assert config.renderer_class == "RenderEngineVtk"
    # A scenario asking for gl is refused by resolve, before teaching or rendering.
    scenario = arm_ibvs.load_scenario(filename=DIAGRAMS / "arm_ibvs.yaml")
    scenario.renderer = "gl"
    with pytest.raises(ValueError) as error:
        arm_ibvs.resolve(scenario)
    _assert_one_line_naming_renderer(error)


def test_gl_on_a_display_nobody_answers_is_refused_and_this_process_lives_on(
        monkeypatch):
    # The probe's child fails (Drake cannot open the display); this process only
    # reads its exit.
    monkeypatch.setenv("DISPLAY", SILENT_DISPLAY)
    problem = gl_display_problem()
    assert problem is not None and f"DISPLAY={SILENT_DISPLAY}" in problem, problem
    with pytest.raises(ValueError) as error:
        resolve_renderer("renderer", "gl")
    _assert_one_line_naming_renderer(error)
    assert resolve_renderer("renderer", "auto") == "vtk"


def test_gl_finds_the_disks_where_vtk_does_or_is_refused_here():
    problem = gl_display_problem()
    if problem is not None:  # No working display (CI): gl must be refused, auto vtk.
        assert os.environ.get("DISPLAY", "") == "" or "DISPLAY=" in problem, problem
        with pytest.raises(ValueError, match="renderer: 'gl' cannot render here"):
            resolve_renderer("renderer", "gl")
        assert resolve_renderer("renderer", "auto") == "vtk"
        return
    assert resolve_renderer("renderer", "auto") == "gl"
    vtk, gl = _start_centres("vtk"), _start_centres("gl")
    assert (vtk["class"], gl["class"]) == ("RenderEngineVtk", "RenderEngineGl")
    assert None not in vtk["uv"] and None not in gl["uv"]
    # The same pixel convention (no half-pixel shift between the engines) and the
    # same sub-pixel centroids, to the anti-aliasing's differences.
    np.testing.assert_allclose(gl["uv"], vtk["uv"], atol=0.25)
