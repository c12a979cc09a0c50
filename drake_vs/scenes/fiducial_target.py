"""A fiducial marker plate in the scene: a textured plane whose texture the project
generates (no download).

The marker's PNG, an .obj plane with uv coordinates, its .mtl (``map_Kd``, which
RenderEngineVtk reads) and an SDF that names the mesh are written at run time
into a cache folder (``$DRAKE_VS_CACHE`` or the system's temporary folder),
one set of files per dictionary, id and size; nothing is committed.

FRAME O (the plate's link frame): origin at the centre of the marker, X_O and
Y_O in its face, +Z_O the face's outward normal (toward the viewer); the marker
lies in z = 0 of O, upright when seen from +Z_O with +Y_O up. Its black square
is ``marker_size`` metres wide, inside a white quiet zone of ``border_cells``
cells. ``marker_corners_O`` gives its four outer corners in OpenCV's order
(top-left, top-right, bottom-right, bottom-left as printed), which is also the
object-point order ``cv2.SOLVEPNP_IPPE_SQUARE`` expects. The facing camera pose
X_CO = RollPitchYaw(π, 0, 0) at depth Z sees the marker upright (the
target_plate.sdf convention).
"""

import os
import pathlib
import tempfile

import cv2
import numpy as np

from drake_vs.checks import check_integer, check_positive
from drake_vs.estimation.square_pnp import square_marker_corners
from drake_vs.models import AddWeldedModel, ConfigureParser
from drake_vs.vision.fiducials import check_marker_id, marker_cells, marker_image

CACHE_ENV = "DRAKE_VS_CACHE"
# Texture pixels per marker cell: edges on texel boundaries, so the renderer's
# bilinear filtering crosses 50 % grey exactly on the marker's edges.
TEXELS_PER_CELL = 16
TAG_PLATE_LINK = "tag_plate"
_MODEL_FORMAT = 1
_TAG_MASS = 0.05  # kg; a free plate needs an inertia, welded it has none to use.


def cache_dir():
    """The folder generated models go to: ``$DRAKE_VS_CACHE``, else a drake_vs
    folder in the system's temporary folder (created if missing)."""
    root = os.environ.get(CACHE_ENV) or os.path.join(tempfile.gettempdir(),
                                                     "drake_vs_cache")
    path = pathlib.Path(root) / "fiducials"
    path.mkdir(parents=True, exist_ok=True)
    return path


def marker_corners_O(marker_size):
    """(4, 3) outer corners of the black square in O: top-left, top-right,
    bottom-right, bottom-left of the marker as printed (the estimator's
    ``square_marker_corners``)."""
    return square_marker_corners(marker_size)


def _obj_text(half_side, mtl_name):
    # uv (0, 0) is the image's bottom-left (OBJ's convention): the texture's top
    # row goes to +Y_O, its left column to −X_O.
    h = f"{half_side:.9g}"
    return (f"mtllib {mtl_name}\n"
            f"v -{h} -{h} 0\nv {h} -{h} 0\nv {h} {h} 0\nv -{h} {h} 0\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "vn 0 0 1\n"
            "usemtl marker\n"
            "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n")


def _mtl_text(png_name):
    return ("newmtl marker\n"
            "Ka 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\n"
            f"map_Kd {png_name}\n")


def _sdf_text(obj_name, model_name):
    inertia = _TAG_MASS * 1e-3
    return f"""<?xml version="1.0"?>
<sdf version="1.9">
  <model name="{model_name}">
    <link name="{TAG_PLATE_LINK}">
      <inertial>
        <mass>{_TAG_MASS}</mass>
        <inertia><ixx>{inertia}</ixx><iyy>{inertia}</iyy><izz>{inertia}</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="marker_visual">
        <geometry><mesh><uri>{obj_name}</uri></mesh></geometry>
      </visual>
    </link>
  </model>
</sdf>
"""


def write_fiducial_model(dictionary, marker_id, marker_size, *, border_cells=1):
    """Writes (once) the textured plate of marker ``marker_id`` of ``dictionary``
    (``drake_vs.vision.fiducials.FIDUCIAL_DICTIONARIES``), its black square
    ``marker_size`` m wide, and returns the path of its SDF.

    Raises:
        ValueError: naming the argument, for an unknown dictionary or id, a
            non-positive size or a negative ``border_cells``.
    """
    marker_id = check_marker_id(dictionary, marker_id)
    marker_size = check_positive("marker_size", marker_size)
    border_cells = check_integer("border_cells", border_cells, minimum=0)
    cells = marker_cells(dictionary)
    # Every input of the files is in the name, so a cached model is never stale
    # (_MODEL_FORMAT changes with the text the files are written from).
    stem = (f"{dictionary}_{marker_id}_{marker_size:.6g}m_{border_cells}cells_"
            f"{TEXELS_PER_CELL}texels_v{_MODEL_FORMAT}")
    folder = cache_dir() / stem
    sdf = folder / "tag.sdf"
    if sdf.exists():
        return str(sdf)
    folder.mkdir(parents=True, exist_ok=True)
    image = marker_image(dictionary, marker_id, cells * TEXELS_PER_CELL,
                         border_cells * TEXELS_PER_CELL)
    half_side = 0.5 * marker_size * (cells + 2 * border_cells) / cells
    # Written to temporary names, then renamed, so that a parallel writer never
    # sees a half-written model.
    files = {"tag.png": None, "tag.mtl": _mtl_text("tag.png"),
             "tag.obj": _obj_text(half_side, "tag.mtl"),
             "tag.sdf": _sdf_text("tag.obj", f"fiducial_{dictionary}_{marker_id}")}
    for name, text in files.items():
        partial = folder / f".{name}.{os.getpid()}.partial"
        if text is None:
            if not cv2.imwrite(str(partial) + ".png", image):
                raise OSError(f"could not write the marker texture in {folder}")
            os.replace(str(partial) + ".png", folder / name)
        else:
            partial.write_text(text)
            os.replace(partial, folder / name)
    return str(sdf)


def AddFiducialTarget(plant, parser=None, *, dictionary, marker_id, marker_size,
                      X_WO=None, border_cells=1, weld=True):
    """Adds a plate showing one fiducial marker (frame O, see the module doc) to
    ``plant``, welded to the world at ``X_WO`` (default identity), or left free
    (``weld=False``) to be posed with ``plant.SetFreeBodyPose``.

    Returns:
        The ModelInstanceIndex of the plate (its link is ``TAG_PLATE_LINK``).
    """
    from pydrake.multibody.parsing import Parser

    sdf = write_fiducial_model(dictionary, marker_id, marker_size,
                               border_cells=border_cells)
    if parser is None:
        parser = Parser(plant)
    if not parser.package_map().Contains("drake_vs"):
        ConfigureParser(parser)
    if weld:
        return AddWeldedModel(plant, parser, pathlib.Path(sdf).as_uri(),
                              TAG_PLATE_LINK, X_WO)
    (instance,) = parser.AddModels(sdf)
    return instance


class FiducialCameraScene:
    """A camera at the world origin (Drake's camera axes) and one free marker
    plate, for rendering the marker at chosen poses X_CO without a simulator.

    Attributes:
        camera: the PinholeCamera of the rendered images.
        corners_O: (4, 3) the marker's corners in O (``marker_corners_O``).
    """

    def __init__(self, *, image_size, fov_y_deg=60.0, dictionary="apriltag_36h11",
                 marker_id=0, marker_size=0.1, border_cells=1):
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
        from pydrake.systems.framework import DiagramBuilder

        from drake_vs.scenes.rgbd_camera import (
            AddRgbdCamera, CameraModelFromConfig, frame_camera_config)

        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
        AddFiducialTarget(plant, dictionary=dictionary, marker_id=marker_id,
                          marker_size=marker_size, border_cells=border_cells,
                          weld=False)
        plant.Finalize()
        config = frame_camera_config(name="fiducial_camera", image_size=image_size,
                                     fov_y_deg=fov_y_deg, base_frame="world",
                                     z_far=5.0)
        self._sensor = AddRgbdCamera(builder, config)
        self.camera = CameraModelFromConfig(config)
        self.corners_O = marker_corners_O(marker_size)
        self._plant = plant
        self._body = plant.GetBodyByName(TAG_PLATE_LINK)
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._plant_context = plant.GetMyContextFromRoot(self._context)
        self._sensor_context = self._sensor.GetMyContextFromRoot(self._context)

    def render(self, X_CO):
        """The (H, W, 4) RGBA image of the marker at pose ``X_CO`` (a
        RigidTransform or a (4, 4) array) in the camera frame."""
        from pydrake.math import RigidTransform

        if not isinstance(X_CO, RigidTransform):
            X_CO = RigidTransform(np.asarray(X_CO, dtype=float))
        self._plant.SetFreeBodyPose(self._plant_context, self._body, X_CO)
        return self._sensor.GetOutputPort("color_image").Eval(self._sensor_context).data


def sample_marker_poses(count, *, seed=3, depth_range=(0.3, 0.8), max_tilt_deg=30.0,
                        max_off_axis_deg=8.0):
    """``count`` RigidTransform poses X_CO of a marker facing the camera: depth in
    ``depth_range`` [m], tilted out of plane up to ``max_tilt_deg`` about X_O and
    Y_O, its centre up to ``max_off_axis_deg`` off the optical axis, any roll."""
    from pydrake.math import RigidTransform, RollPitchYaw

    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(check_integer("count", count, minimum=1)):
        Z = rng.uniform(*depth_range)
        tilt = np.radians(rng.uniform(-max_tilt_deg, max_tilt_deg, 2))
        rpy = RollPitchYaw(np.pi + tilt[0], tilt[1], rng.uniform(-np.pi, np.pi))
        offset = np.tan(np.radians(rng.uniform(-max_off_axis_deg, max_off_axis_deg,
                                               2))) * Z
        poses.append(RigidTransform(rpy, [offset[0], offset[1], Z]))
    return poses


def inward_errors(errors, corners):
    """The part of each corner error (..., 4, 2) that points toward the marker's
    centre (positive: the detected square is too small), for projected corners
    ``corners`` (..., 4, 2) in pixels."""
    corners = np.asarray(corners, dtype=float)
    outward = corners - corners.mean(axis=-2, keepdims=True)
    outward /= np.linalg.norm(outward, axis=-1, keepdims=True)
    return -np.sum(np.asarray(errors, dtype=float) * outward, axis=-1)
