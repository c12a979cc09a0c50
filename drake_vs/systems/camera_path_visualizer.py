"""Draws a camera's path and its viewing frustum in Meshcat."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Rgba
from pydrake.systems.framework import LeafSystem

from drake_vs.camera_model import PinholeCamera
from drake_vs.checks import check_non_negative, check_positive
from drake_vs.reporting.meshcat_geometry import frustum_corners, tube_mesh
from drake_vs.systems._ports import rigid_transform_value

# The path is a 4×N array: the sample times (row 0), then p_WC (rows 1–3).
_EMPTY_PATH = np.zeros((4, 0))


class CameraPathVisualizer(LeafSystem):
    """Draws the path of a camera and its frustum in Meshcat.

    .. pydrake_system::

        name: CameraPathVisualizer
        input_ports:
        - X_WC

    ``X_WC`` is the pose of the camera's optical frame C in the world (+Z the
    optical axis, +X right, +Y down). Every ``period`` (offset 0), and on a forced
    event (``ExecuteForcedEvents``), an unrestricted update appends (t, p_WC) to
    the path held in the context's abstract state, so two contexts keep separate
    paths. The publish at the same instants draws the path so far plus the current
    position as a polyline at ``{path}/trajectory`` and moves the frustum (drawn
    once, in C, at ``{path}/frustum``: the four image-corner rays cut at
    ``frustum_depth`` and the rectangle joining them) to X_WC. With
    ``tube_radius`` > 0 the path is also drawn as a tube at
    ``{path}/trajectory_tube`` (browsers draw lines 1 px wide), and the first
    pose gets a second frustum at ``{path}/start_frustum``, so that the start
    stays visible.

    A sample equal to the last one (same time, same position) is not added twice:
    the Simulator publishes at t_k *before* it applies the update at t_k, a forced
    event the other way round, and both draw the same path. A plain
    ``ForcedPublish`` (whose context is const) draws the current position without
    storing it.

    The frustum's ``SetTransform`` always passes ``time_in_recording=t``, which
    Meshcat ignores unless it is recording (``meshcat.StartRecording()``), so a
    published recording animates the frustum. The polyline is a Meshcat object,
    which animations cannot change: a recording shows the last path drawn, the
    whole trajectory once the run is over. ``DrawPath`` redraws any path.

    Args:
        meshcat: the Meshcat to draw in.
        camera: the PinholeCamera whose image corners shape the frustum.
        period: publishing period in seconds (> 0).
        path: the Meshcat folder for ``trajectory`` and ``frustum``.
        frustum_depth: the frustum's length along +Z, in metres.
        color: the colour of the path and the frustum.
        line_width: the line width in pixels (WebGL may draw 1 px regardless).
        tube_radius: the radius of the tube drawn along the path [m]; 0 for none
            (and no start frustum).
        path_redraw_period: how often the periodic publish redraws the path [s]
            (a multiple of ``period``; None: every period). Each redraw sends the
            whole path, so a long run recorded offline redraws it rarely and gets
            the whole path from a final ``ForcedPublish``, which always draws it.
    """

    def __init__(self, meshcat, camera: PinholeCamera, *, period: float, path="/camera",
                 frustum_depth=0.08, color=Rgba(1, 0.5, 0, 1), line_width=3.0,
                 tube_radius=0.0, path_redraw_period=None):
        super().__init__()
        self._meshcat = meshcat
        self._camera = camera
        self._period = check_positive("CameraPathVisualizer period", period)
        self._frustum_depth = check_positive("CameraPathVisualizer frustum_depth",
                                             frustum_depth)
        self._path = path.rstrip("/")
        self._color = color
        self._line_width = float(line_width)
        self._tube_radius = check_non_negative("CameraPathVisualizer tube_radius",
                                               tube_radius)
        self._redraw_every = 1 if path_redraw_period is None else max(1, round(
            check_positive("CameraPathVisualizer path_redraw_period",
                           path_redraw_period) / self._period))
        self._pose_port = self.DeclareAbstractInputPort("X_WC", rigid_transform_value())
        self._path_index = self.DeclareAbstractState(AbstractValue.Make(_EMPTY_PATH))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._Append)
        self.DeclareForcedUnrestrictedUpdateEvent(self._Append)
        self.DeclarePeriodicPublishEvent(self._period, 0.0, self._PublishPeriodic)
        self.DeclareForcedPublishEvent(self._Publish)

        corners = frustum_corners(camera, self._frustum_depth)
        start = np.hstack([np.zeros((3, 4)), corners])
        end = np.hstack([corners, np.roll(corners, -1, axis=1)])
        meshcat.SetLineSegments(self.frustum_path, start, end, self._line_width, color)
        if self._tube_radius > 0:
            meshcat.SetLineSegments(f"{self._path}/start_frustum", start, end,
                                    self._line_width, color)

    @staticmethod
    def AddToBuilder(builder, meshcat, X_WC_port, camera, *, period,
                     name="camera_path_visualizer", **kwargs):
        """Adds a CameraPathVisualizer to ``builder`` and connects ``X_WC_port``
        (an output port of a system in ``builder``) to its ``X_WC`` input.

        Args:
            kwargs: the other constructor arguments (path, frustum_depth, ...).

        Returns:
            The CameraPathVisualizer.
        """
        visualizer = builder.AddNamedSystem(
            name, CameraPathVisualizer(meshcat, camera, period=period, **kwargs))
        builder.Connect(X_WC_port, visualizer.get_input_port())
        return visualizer

    @property
    def trajectory_path(self):
        """The Meshcat path of the polyline."""
        return f"{self._path}/trajectory"

    @property
    def frustum_path(self):
        """The Meshcat path of the frustum (posed at X_WC)."""
        return f"{self._path}/frustum"

    def _samples(self, context):
        """The stored path plus the current sample unless it is the last one."""
        stored = context.get_abstract_state(self._path_index).get_value()
        sample = np.append(context.get_time(), self._pose_port.Eval(context).translation())
        if stored.shape[1] > 0 and np.array_equal(stored[:, -1], sample):
            return stored
        return np.hstack([stored, sample[:, None]])

    def _Append(self, context, state):
        state.get_mutable_abstract_state(self._path_index).set_value(self._samples(context))

    def _PublishPeriodic(self, context):
        tick = round(context.get_time() / self._period)
        self._Publish(context, draw_path=tick % self._redraw_every == 0)

    def _Publish(self, context, draw_path=True):
        stored = context.get_abstract_state(self._path_index).get_value()
        if self._tube_radius > 0 and stored.shape[1] == 0:
            self._meshcat.SetTransform(f"{self._path}/start_frustum",
                                       self._pose_port.Eval(context))
        if draw_path:
            self.DrawPath(self._samples(context)[1:])
        self._meshcat.SetTransform(self.frustum_path, self._pose_port.Eval(context),
                                   time_in_recording=context.get_time())

    def GetPath(self, context):
        """Returns (times (N,), p_WC (3×N)): the path as drawn at this context."""
        samples = self._samples(context)
        return samples[0].copy(), samples[1:].copy()

    def DrawPath(self, p_WC):
        """Draws the polyline through the positions ``p_WC`` (3×N), e.g. a logged
        trajectory after a run, so that a static page shows all of it."""
        p_WC = np.asarray(p_WC, dtype=float).reshape(3, -1)
        self._meshcat.SetLine(self.trajectory_path, p_WC, self._line_width, self._color)
        if self._tube_radius > 0:
            vertices, faces = tube_mesh(p_WC, self._tube_radius)
            if faces.shape[1]:
                self._meshcat.SetTriangleMesh(f"{self._path}/trajectory_tube",
                                              vertices, faces, self._color)
