"""A rendered RGB-D camera mounted on any frame: Drake's RgbdSensor, headless VTK
by default, or RenderEngineGl where an X display works.

RenderEngineGl needs an X display (an Xvfb will do); without one, making the engine
raises. Worse, in one process where RenderEngineVtk (EGL) has rendered, GL's first
glXMakeCurrent ends the process with an X error (BadAccess), and VTK rendering after
GL gives empty images. So the display is probed in a child process, once, and a
loop renders with one engine only: a camera config naming "gl" makes
ApplyCameraConfig add the GL engine beside the station's VTK one, which then never
renders. The probe cannot tell whether this process has already rendered with VTK:
a session that runs a "vtk" loop and then a "gl" one in the same process ends.
GL's images put the disks' centroids where VTK's do (within 0.11 px, < 0.02 px on
average, at 320×240 and 640×480), so the detector's pixel offset is the same.
"""

import copy
import functools
import os
import subprocess
import sys

from pydrake.common.schema import Transform
from pydrake.systems.lcm import ApplyLcmBusConfig
from pydrake.systems.sensors import ApplyCameraConfig, CameraConfig

from drake_vs.camera_model import PinholeCamera
from drake_vs.checks import check_choice
from drake_vs.scenes.arm_station import RENDERER_NAME

# A scenario's choices: "auto" is "gl" where a display works, else "vtk".
RENDERERS = ("vtk", "gl", "auto")
# The engine class ApplyCameraConfig adds for each renderer name.
_RENDERER_CLASSES = {RENDERER_NAME: "RenderEngineVtk", "gl": "RenderEngineGl"}
_GL_PROBE = ("from pydrake.geometry import MakeRenderEngineGl, RenderEngineGlParams;"
             "MakeRenderEngineGl(RenderEngineGlParams())")
_GL_PROBE_TIMEOUT_S = 60.0

# ApplyCameraConfig publishes images over LCM (rendering every 1/fps whether or not
# anyone reads them) unless its bus is opted out; the library never publishes.
_OPT_OUT_BUS = "drake_vs_opt_out"


@functools.cache
def _gl_display_problem(display):
    """Why RenderEngineGl cannot start on ``display`` (one line), or None; tried in a
    child process, which an X error may end without harming this one."""
    if not display:
        return "no X display (DISPLAY is not set)"
    try:
        child = subprocess.run([sys.executable, "-c", _GL_PROBE], capture_output=True,
                               text=True, timeout=_GL_PROBE_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return (f"making RenderEngineGl on DISPLAY={display} took over "
                f"{_GL_PROBE_TIMEOUT_S:g} s")
    if child.returncode == 0:
        return None
    lines = [line for line in child.stderr.splitlines() if line.strip()]
    return (f"RenderEngineGl failed on DISPLAY={display}"
            + (f": {lines[-1].strip()}" if lines else f" (exit {child.returncode})"))


def gl_display_problem():
    """Why RenderEngineGl cannot render here (one line), or None where it can."""
    return _gl_display_problem(os.environ.get("DISPLAY", ""))


def resolve_renderer(name, value):
    """The renderer ("vtk" or "gl") that ``value`` (one of RENDERERS) picks here.

    Raises:
        ValueError: naming ``name``, for a value not in RENDERERS, or "gl" where
            RenderEngineGl cannot start (no working X display).
    """
    if not isinstance(value, str):
        raise ValueError(f"{name}: expected one of {RENDERERS}, got {value!r}")
    check_choice(name, value, RENDERERS)
    if value == RENDERER_NAME:
        return value
    problem = gl_display_problem()
    if value == "auto":
        return RENDERER_NAME if problem else "gl"
    if problem:
        raise ValueError(f"{name}: 'gl' cannot render here: {problem}; use "
                         f"'{RENDERER_NAME}' or 'auto'")
    return value


def renderer_fields(renderer):
    """CameraConfig's ``renderer_name`` and ``renderer_class`` for ``renderer``
    (one of RENDERERS, resolved by ``resolve_renderer``), as keyword arguments."""
    renderer = resolve_renderer("renderer", renderer)
    return {"renderer_name": renderer, "renderer_class": _RENDERER_CLASSES[renderer]}


def frame_camera_config(*, name, image_size, fov_y_deg, base_frame, z_far,
                        renderer=RENDERER_NAME):
    """The ``CameraConfig`` of an RGB-D camera on the frame ``base_frame``
    ("model::frame", Drake's camera axes), ``image_size`` (width, height) [px],
    the vertical ``fov_y_deg``, depth from 0.05 m to ``z_far`` [m], rendered by
    ``renderer``: "vtk" (the RenderEngineVtk every drake_vs SceneGraph has) or
    "gl" (RenderEngineGl, added by ``AddRgbdCamera``), or "auto"
    (``resolve_renderer``, which raises ValueError for "gl" without a display)."""
    width, height = image_size
    return CameraConfig(name=name, width=width, height=height,
                        focal=CameraConfig.FovDegrees(y=fov_y_deg),
                        depth=True, z_near=0.05, z_far=z_far,
                        X_PB=Transform(base_frame=base_frame),
                        **renderer_fields(renderer))


def AddRgbdCamera(builder, config, *, plant=None, scene_graph=None):
    """Adds an ``RgbdSensor`` described by ``config`` and returns it.

    The sensor renders only when one of its image ports is evaluated (a controller
    sampling it once per period), with RenderEngineVtk, which works headless here
    (EGL), or the config's RenderEngineGl (added to the scene graph if it has no
    renderer of that name); no LCM traffic is set up.

    Args:
        builder: a DiagramBuilder that holds the plant and scene graph.
        config: a ``pydrake.systems.sensors.CameraConfig``; ``X_PB.base_frame``
            names the frame it is mounted on (e.g. ``"arm::camera_optical"``). An
            empty ``renderer_class`` becomes ``"RenderEngineVtk"``.
        plant, scene_graph: default to the systems named "plant" and "scene_graph".

    Returns:
        The ``RgbdSensor`` (named ``rgbd_sensor_{config.name}``), with output
        ports ``color_image``, ``depth_image_32f``, ``depth_image_16u``,
        ``label_image``, ``body_pose_in_world``.
    """
    config = copy.copy(config)
    if not config.renderer_class:
        config.renderer_class = "RenderEngineVtk"
    config.lcm_bus = f"{_OPT_OUT_BUS}_{config.name}"  # One (empty) bus per camera.
    lcm_buses = ApplyLcmBusConfig({config.lcm_bus: None}, builder)
    ApplyCameraConfig(config=config, builder=builder, lcm_buses=lcm_buses,
                      plant=plant, scene_graph=scene_graph)
    return builder.GetSubsystemByName(f"rgbd_sensor_{config.name}")


def CameraModelFromConfig(config):
    """The PinholeCamera of a ``CameraConfig``'s color camera."""
    color, _ = config.MakeCameras()
    return PinholeCamera.FromCameraInfo(color.core().intrinsics())
