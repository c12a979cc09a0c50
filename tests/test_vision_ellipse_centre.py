"""The disk detector's perspective bias and its correction from the ellipse
(drake_vs.vision.ellipse_centre), on rendered frames of the target plate seen from
0.6 m with the optical axis 40° off the plate's normal, aimed at each disk in
turn. The truth is the projection of the centres of the disks' faces (read from
the model) at the pose the frame was rendered from.

The shipped plate's disks are 1 mm thick: at 40° their side walls show too, which
moves a blob's centroid by up to half the wall's image (≈ 0.3 px at 640×480)
beyond the ellipse's bias; that part the ellipse cannot remove. A copy of the
plate whose disks are 10 µm thick with their faces where the shipped disks'
are, made here from the shipped model's text, isolates the perspective bias."""

import re

import numpy as np
import numpy.testing as npt
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET
from drake_vs.features.points import project_points
from drake_vs.models import package_xml
from drake_vs.scenes.arm import TARGET_DISK_RADIUS, TARGET_POINTS_O, AddTarget
from drake_vs.scenes.rgbd_camera import AddRgbdCamera, CameraModelFromConfig
from drake_vs.scenes.world_camera import look_at, world_camera_config
from drake_vs.vision.disks import detect_disks
from drake_vs.vision.ellipse_centre import corrected_disk_centres, disk_ellipse_features

DISTANCE = 0.6
TILT = np.radians(40.0)
DISK = re.compile(r'(<visual name="disk_[^"]*">\s*<pose>)(\S+) (\S+) (\S+)( 0 0 0</pose>'
                  r'\s*<geometry><cylinder><radius>[^<]*</radius><length>)'
                  r'([^<]*)(</length>)')
THIN = 1e-5


def _thin_plate_sdf():
    """The shipped plate with its disks THIN thick, their faces where the shipped
    disks' faces are; and the faces' z in O."""
    with open(package_xml().replace("package.xml", "target_plate.sdf")) as f:
        text = f.read()
    faces = []

    def thin(m):
        faces.append(float(m[4]) + 0.5 * float(m[6]))
        return f"{m[1]}{m[2]} {m[3]} {faces[-1] - THIN / 2!r}{m[5]}{THIN!r}{m[7]}"

    text, disks = DISK.subn(thin, text)
    assert disks == 4 and np.ptp(faces) == 0.0
    return text, faces[0]


def _render(width, height, aim, thin):
    """The frame of a world camera DISTANCE from TARGET_POINTS_O[aim], its optical
    axis TILT off the plate's normal (+z of the world; O is the world frame)."""
    p_W_aim = TARGET_POINTS_O[aim]
    eye = p_W_aim + DISTANCE * np.array([0.0, -np.sin(TILT), np.cos(TILT)])
    X_WC = look_at(eye, p_W_aim, up_W=(0.0, 1.0, 0.0))
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    if thin:
        (instance,) = Parser(plant).AddModelsFromString(_thin_plate_sdf()[0], "sdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("plate", instance))
    else:
        AddTarget(plant, X_WO=RigidTransform())
    plant.Finalize()
    config = world_camera_config(name="tilted", X_WC=X_WC, width=width, height=height,
                                 fov_y_deg=45.0, depth=False)
    sensor = AddRgbdCamera(builder, config)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    rgba = sensor.GetOutputPort("color_image").Eval(
        sensor.GetMyContextFromRoot(context)).data
    return rgba, X_WC.inverse().GetAsMatrix4(), CameraModelFromConfig(config)


def _errors(width, height, thin):
    """Distances [px] of the raw centroids and of the corrected centres from the
    projected centres, for the four disks of the four frames, and the frames'
    predicted bias of the aimed disk."""
    raw, corrected = [], []
    for aim in range(4):
        rgba, X_CO, camera = _render(width, height, aim, thin)
        detections = detect_disks(rgba, second_moments=True)
        assert detections.all_found
        without = detect_disks(rgba)  # The default output is unchanged.
        npt.assert_array_equal(without.uv, detections.uv)
        assert without.second_moments is None
        # The centres of the disks' faces, the thin ones' where the shipped ones' are.
        p_OP = TARGET_POINTS_O + [0.0, 0.0, _thin_plate_sdf()[1]]
        truth = camera.normalized_to_pixel(project_points(
            X_CO, p_OP)[0].reshape(-1, 2)) - RENDERED_PIXEL_OFFSET
        centres = corrected_disk_centres(detections, camera, X_CO[:3, 2])  # +Z_O in C
        raw.append(np.linalg.norm(detections.uv - truth, axis=1))
        corrected.append(np.linalg.norm(centres - truth, axis=1))
        # The ellipses' centres are the centroids the detector gives.
        s = disk_ellipse_features(detections, camera)
        npt.assert_allclose(camera.normalized_to_pixel(s[:, :2]) - RENDERED_PIXEL_OFFSET,
                            detections.uv, atol=1e-9)
    predicted = (camera.focal_y * (TARGET_DISK_RADIUS / DISTANCE) ** 2
                 * np.sin(TILT) * np.cos(TILT))
    return np.concatenate(raw), np.concatenate(corrected), predicted


def _report(label, raw, corrected):
    print(f"\n{label}: raw median {np.median(raw):.3f} max {raw.max():.3f} px; "
          f"corrected median {np.median(corrected):.3f} max {corrected.max():.3f} px")


@pytest.mark.parametrize("width, height", [(320, 240), (640, 480)])
def test_correction_removes_the_perspective_bias_of_thin_disks(width, height):
    raw, corrected, predicted = _errors(width, height, thin=True)
    _report(f"thin disks {width}x{height}", raw, corrected)
    # The bias is there (the aimed disk's prediction, 0.16 px at 320×240 and
    # 0.32 px at 640×480; the others' differ with their depth and tilt) …
    assert np.median(raw) > 0.5 * predicted
    # … and the correction leaves the detector's own error, a fraction of it.
    assert np.median(corrected) < 0.3 * np.median(raw)
    assert np.max(corrected) < np.max(raw)


@pytest.mark.parametrize("width, height", [(320, 240), (640, 480)])
def test_correction_helps_on_the_shipped_plate(width, height):
    raw, corrected, _ = _errors(width, height, thin=False)
    _report(f"shipped plate {width}x{height}", raw, corrected)
    # What is left is mostly the disks' walls (the module docstring).
    assert np.median(corrected) < 0.5 * np.median(raw)
