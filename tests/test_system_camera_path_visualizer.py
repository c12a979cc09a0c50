"""CameraPathVisualizer: the path in the context, the Meshcat scene it draws, and a
recording seen in headless Chromium (skipped without Chromium).

What Meshcat holds is read back from its packed (msgpack) messages with the small
decoders below, so the drawn geometry is checked, not only the system's state.
"""

import math
import struct

import cv2
import numpy as np
import numpy.testing as npt
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem, PortDataType
from pydrake.systems.primitives import ConstantValueSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_vs.camera_model import PinholeCamera
from drake_vs.reporting.browser import find_chromium, meshcat_scene_report, screenshot_html
from drake_vs.reporting.meshcat_geometry import frustum_corners, tube_mesh
from drake_vs.systems.camera_path_visualizer import CameraPathVisualizer

# Off-centre principal point and f_x ≠ f_y, so a swapped axis would show.
CAMERA = PinholeCamera(width=320, height=240, focal_x=300.0, focal_y=280.0,
                       center_x=150.0, center_y=130.0)
LOOK_DOWN = RollPitchYaw(np.pi, 0, 0)


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat(MeshcatParams(host="localhost"))


# ------------------------------------------------------------------ msgpack readers


def _packed_matrix(meshcat, path):
    """The 4×4 matrix of Meshcat's last set_transform at ``path``."""
    packed = meshcat._GetPackedTransform(path)
    key = b"\xa6matrix\xdc\x00\x10"  # "matrix": an array of 16
    start = packed.index(key) + len(key)
    values = []
    for i in range(16):
        item = packed[start + 9 * i: start + 9 * (i + 1)]
        assert item[0] == 0xCB  # a float64
        values.append(struct.unpack(">d", item[1:])[0])
    return np.array(values).reshape(4, 4).T  # three.js matrices are column-major


def _packed_positions(meshcat, path):
    """The vertices (3×N) of the geometry Meshcat holds at ``path``."""
    packed = meshcat._GetPackedObject(path)
    i = packed.index(b"\xa5array", packed.index(b"\xa8position")) + 6
    header = {0xC7: 1, 0xC8: 2, 0xC9: 4}[packed[i]]  # ext 8/16/32
    size = int.from_bytes(packed[i + 1: i + 1 + header], "big")
    assert packed[i + 1 + header] == 0x17  # Meshcat's Float32Array extension
    data = packed[i + 2 + header: i + 2 + header + size]
    return np.frombuffer(data, dtype="<f4").reshape(-1, 3).T.astype(float)


# ------------------------------------------------------------------ (a) state and scene


def test_ports_and_path_of_three_poses(meshcat):
    vis = CameraPathVisualizer(meshcat, CAMERA, period=0.1, path="/test_a/camera")
    assert (vis.num_input_ports(), vis.num_output_ports()) == (1, 0)
    port = vis.get_input_port()
    assert port.get_name() == "X_WC"
    assert port.get_data_type() == PortDataType.kAbstractValued
    assert vis.trajectory_path == "/test_a/camera/trajectory"
    assert vis.frustum_path == "/test_a/camera/frustum"
    assert meshcat.HasPath(vis.frustum_path)

    poses = [RigidTransform(RollPitchYaw(0.1 * k, -0.2, 0.3 * k), [0.1 * k, -0.05, 0.5 + k])
             for k in range(3)]
    context = vis.CreateDefaultContext()
    for k, X_WC in enumerate(poses):
        context.SetTime(0.1 * k)
        port.FixValue(context, X_WC)
        vis.ExecuteForcedEvents(context)
    vis.ExecuteForcedEvents(context)  # the same sample again adds nothing

    expected = np.array([X.translation() for X in poses]).T
    stored = context.get_abstract_state(0).get_value()
    npt.assert_array_equal(stored[0], [0.0, 0.1, 0.2])
    npt.assert_array_equal(stored[1:], expected)
    times, p_WC = vis.GetPath(context)
    npt.assert_array_equal(times, [0.0, 0.1, 0.2])
    npt.assert_array_equal(p_WC, expected)

    assert meshcat.HasPath(vis.trajectory_path)
    npt.assert_allclose(_packed_positions(meshcat, vis.trajectory_path), expected, atol=1e-6)
    npt.assert_allclose(_packed_matrix(meshcat, vis.frustum_path),
                        poses[-1].GetAsMatrix4(), atol=1e-15)

    # A second context has its own (empty) path: only its current pose is drawn.
    other = vis.CreateDefaultContext()
    port.FixValue(other, poses[0])
    assert other.get_abstract_state(0).get_value().shape == (4, 0)
    npt.assert_array_equal(vis.GetPath(other)[1], expected[:, :1])
    assert context.get_abstract_state(0).get_value().shape == (4, 3)

    vis.DrawPath(expected[:, ::-1])
    npt.assert_allclose(_packed_positions(meshcat, vis.trajectory_path),
                        expected[:, ::-1], atol=1e-6)
    meshcat.Delete("/test_a")
    assert not meshcat.HasPath(vis.frustum_path)


def test_add_to_builder_connects_the_pose(meshcat):
    X_WC = RigidTransform(LOOK_DOWN, [0.3, 0.2, 0.7])
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantValueSource(AbstractValue.Make(X_WC)))
    vis = CameraPathVisualizer.AddToBuilder(
        builder, meshcat, source.get_output_port(), CAMERA, period=0.05,
        path="/test_b/camera")
    diagram = builder.Build()
    assert diagram.HasSubsystemNamed("camera_path_visualizer")
    context = diagram.CreateDefaultContext()
    diagram.ForcedPublish(context)
    npt.assert_allclose(_packed_matrix(meshcat, vis.frustum_path), X_WC.GetAsMatrix4())
    npt.assert_array_equal(vis.GetPath(vis.GetMyContextFromRoot(context))[1],
                           X_WC.translation()[:, None])
    meshcat.Delete("/test_b")


def test_path_redraw_period_redraws_the_path_every_n_ticks_and_forced(meshcat):
    # A moving camera stepped by a Simulator at period 0.1 with a 0.3 s redraw:
    # the periodic publishes at ticks 0, 3, 6 draw the path; the others only move
    # the frustum; a final ForcedPublish draws all of it.
    builder = DiagramBuilder()
    line = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(
        [0.0, 1.0], np.array([[0.0, 1.0], [0.0, 0.0], [0.5, 0.5]]))))

    class Pose(LeafSystem):
        def __init__(self):
            super().__init__()
            self._p = self.DeclareVectorInputPort("p", 3)
            self.DeclareAbstractOutputPort(
                "X_WC", lambda: AbstractValue.Make(RigidTransform()),
                lambda c, o: o.set_value(RigidTransform(self._p.Eval(c))))

    pose = builder.AddSystem(Pose())
    builder.Connect(line.get_output_port(), pose.get_input_port())
    vis = CameraPathVisualizer.AddToBuilder(
        builder, meshcat, pose.get_output_port(), CAMERA, period=0.1,
        path="/test_r/camera", path_redraw_period=0.3)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.75)  # Publishes at ticks 0 … 7; the last redraw at 6.
    drawn = _packed_positions(meshcat, vis.trajectory_path)
    npt.assert_allclose(drawn[0], [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6], atol=1e-6)
    npt.assert_allclose(_packed_matrix(meshcat, vis.frustum_path)[0, 3], 0.7, atol=1e-12)
    simulator.get_system().ForcedPublish(simulator.get_context())
    npt.assert_allclose(_packed_positions(meshcat, vis.trajectory_path)[0],
                        [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75], atol=1e-6)
    meshcat.Delete("/test_r")


# ------------------------------------------------------------------ (b) frustum geometry


def test_frustum_corners_lie_on_the_image_corner_rays(meshcat):
    depth = 0.2
    # The outer borders of the corner pixels, mapped by hand: x = (u − c_u)/f_x.
    u = np.array([-0.5, 319.5, 319.5, -0.5])
    v = np.array([-0.5, -0.5, 239.5, 239.5])
    normalized = np.stack([(u - 150.0) / 300.0, (v - 130.0) / 280.0])
    npt.assert_allclose(normalized, CAMERA.pixel_to_normalized(np.stack([u, v], -1)).T)

    corners = frustum_corners(CAMERA, depth)
    npt.assert_allclose(corners[2], depth)
    npt.assert_allclose(corners[:2] / corners[2], normalized, atol=1e-15)
    assert corners[0, 0] < 0 < corners[0, 1] and corners[1, 0] < 0 < corners[1, 2]

    # What Meshcat holds: 4 rays from the optical centre, then the rectangle.
    vis = CameraPathVisualizer(meshcat, CAMERA, period=0.1, frustum_depth=depth,
                               path="/test_c/camera")
    vertices = _packed_positions(meshcat, vis.frustum_path)
    assert vertices.shape == (3, 16)
    segments = sorted(tuple(sorted((tuple(np.round(a, 6)), tuple(np.round(b, 6)))))
                      for a, b in zip(vertices[:, 0::2].T, vertices[:, 1::2].T))
    key = [tuple(np.round(c, 6)) for c in corners.T]
    origin = (0.0, 0.0, 0.0)
    expected = [(origin, key[i]) for i in range(4)] + [(key[i], key[(i + 1) % 4])
                                                       for i in range(4)]
    assert segments == sorted(tuple(sorted(pair)) for pair in expected)
    meshcat.Delete("/test_c")


# ------------------------------------------------------------------ (c) a recording


class _Mover(LeafSystem):
    """X_WC(t): looking straight down, moving along a bent path at z = 0.5."""

    def __init__(self):
        super().__init__()
        self.DeclareAbstractOutputPort(
            "X_WC", lambda: AbstractValue.Make(RigidTransform()), self._Calc,
            prerequisites_of_calc={self.time_ticket()})

    @staticmethod
    def pose(t):
        return RigidTransform(LOOK_DOWN, [0.4 * t, 0.1 * np.sin(3 * t), 0.5])

    def _Calc(self, context, output):
        output.set_value(self.pose(context.get_time()))


def _orange(image_rgb):
    """Pixels of the default colour Rgba(1, 0.5, 0) as Chromium draws it (measured:
    about (220, 152, 68) on anti-aliased 1 px lines), never the grey background."""
    r, g, b = (image_rgb[..., i].astype(int) for i in range(3))
    return (r > 170) & (g > 90) & (g < 200) & (b < 120) & (r - b > 90)


def test_recording_animates_the_frustum_in_a_browser(meshcat, tmp_path):
    builder = DiagramBuilder()
    mover = builder.AddSystem(_Mover())
    vis = CameraPathVisualizer.AddToBuilder(builder, meshcat, mover.get_output_port(),
                                            CAMERA, period=0.05, path="/test_d/camera")
    simulator = Simulator(builder.Build())
    meshcat.SetProperty("/Axes", "visible", False)  # its x axis is orange too
    meshcat.SetProperty("/Grid", "visible", False)
    try:
        meshcat.StartRecording()
        simulator.AdvanceTo(1.0)
        meshcat.StopRecording()
        meshcat.PublishRecording()
        times, p_WC = vis.GetPath(vis.GetMyContextFromRoot(simulator.get_context()))
        npt.assert_allclose(times, np.arange(21) * 0.05, atol=1e-12)
        npt.assert_allclose(p_WC[:, -1], _Mover.pose(1.0).translation())
        # The path's vertex at t = 0.5 s goes to the centre of the view.
        target = _Mover.pose(0.5).translation()
        meshcat.SetCameraPose(target + [0.0, -0.6, 0.5], target)
        html = tmp_path / "recording.html"
        html.write_text(meshcat.StaticHtml())
    finally:
        meshcat.StopRecording()
        meshcat.DeleteRecording()
        meshcat.Delete("/test_d")
        meshcat.SetProperty("/Axes", "visible", True)
        meshcat.SetProperty("/Grid", "visible", True)
    assert html.stat().st_size > 1_000_000  # meshcat.js is inlined

    if find_chromium() is None:
        pytest.skip("headless Chromium not found: apt-get install -y chromium to run this test")

    # A full-size window: in a 640×480 one the page's animation frames stopped
    # after the first in one full-suite run (the recording never advanced).
    report = meshcat_scene_report(html, watch=[vis.frustum_path], size=(1024, 768),
                                  virtual_time_ms=6000, timeout_s=300)
    assert report["webgl"].startswith("WebGL")
    assert report["nodes"][vis.trajectory_path]["objects"] == ["Line"]
    assert report["nodes"][vis.frustum_path]["objects"] == ["LineSegments"]
    # The browser holds the recording: one frustum key per publish, at X_WC(t_k),
    # keyed at frame floor(64 t_k) of the recording's 64 frames per second.
    (clip,) = [a for a in report["animation"] if a["root"] == "frustum"]
    tracks = {k["name"]: k for k in clip["tracks"]}
    frames = np.array(tracks[".position"]["times"]) * 64
    npt.assert_array_equal(frames, np.round(frames))
    assert np.all((frames <= times * 64 + 1e-9) & (frames > times * 64 - 1))
    expected = np.array([_Mover.pose(t).translation() for t in times])
    npt.assert_allclose(np.reshape(tracks[".position"]["values"], (-1, 3)), expected,
                        atol=1e-6)
    # ... and played it: the frustum moved (how far by the end depends on the load).
    positions = np.array([row[1] for row in report["samples"] if row[1] is not None])
    assert len(np.unique(np.round(positions[:, 0], 4))) >= 2
    npt.assert_allclose(positions[:, 2], 0.5, atol=1e-6)
    assert np.all((positions[:, 0] > -1e-6) & (positions[:, 0] < 0.4 + 1e-6))

    png = screenshot_html(html, tmp_path / "recording.png", size=(640, 480),
                          virtual_time_ms=4000, timeout_s=300)
    image = cv2.cvtColor(cv2.imread(str(png)), cv2.COLOR_BGR2RGB)
    assert image.shape == (480, 640, 3)
    assert image.std() > 10  # not blank
    orange = _orange(image)
    assert orange.sum() > 100, f"only {orange.sum()} path-coloured pixels"
    # SetCameraPose survived into the page: the target vertex is at the centre.
    assert orange[235:246, 315:326].any()
    ys, xs = np.nonzero(orange)
    assert xs.max() - xs.min() > 150  # the path spans the view, not a dot


def test_tube_mesh_surrounds_the_polyline_at_its_radius():
    # A bent path with a repeated point: every vertex lies at the radius from its
    # own (kept) path point, in the plane normal to the path's direction there, and
    # the faces index valid vertices with consistent rings.
    path = np.array([[0.0, 0.1, 0.1, 0.2, 0.2], [0.0, 0.0, 0.0, 0.1, 0.3],
                     [0.5, 0.5, 0.5, 0.55, 0.6]])
    radius, sides = 0.003, 8
    vertices, faces = tube_mesh(path, radius, sides)
    kept = path[:, [0, 1, 3, 4]].T  # The repeated point is merged.
    assert vertices.shape == (3, sides * len(kept))
    assert faces.shape == (3, 2 * sides * (len(kept) - 1)) and faces.dtype == np.int32
    assert faces.min() == 0 and faces.max() == vertices.shape[1] - 1
    rings = vertices.T.reshape(len(kept), sides, 3)
    npt.assert_allclose(np.linalg.norm(rings - kept[:, None, :], axis=-1), radius,
                        rtol=1e-12)
    direction = (kept[1] - kept[0]) / np.linalg.norm(kept[1] - kept[0])
    npt.assert_allclose((rings[0] - kept[0]) @ direction, 0.0, atol=1e-15)
    empty_vertices, empty_faces = tube_mesh(path[:, :1], radius)
    assert empty_vertices.shape == (3, 0) and empty_faces.shape == (3, 0)


@pytest.mark.parametrize("kwargs, word", [
    (dict(period=0.0), "period"), (dict(period=math.inf), "period"),
    (dict(frustum_depth=-0.1), "frustum_depth"),
    (dict(tube_radius=-1e-3), "tube_radius"), (dict(tube_radius=math.nan), "tube_radius")])
def test_bad_arguments_raise(meshcat, kwargs, word):
    arguments = dict(period=0.1)
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=word):
        CameraPathVisualizer(meshcat, CAMERA, **arguments)
