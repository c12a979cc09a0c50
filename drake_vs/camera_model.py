"""Pinhole camera model: pixel ↔ normalised image coordinates (34.7).

Drake's camera frame C has +X right, +Y down and +Z along the optical axis, the
chapter's frame, so x = X/Z = (u − c_u)/f_x and y = Y/Z = (v − c_v)/f_y.
"""

import dataclasses

import numpy as np

from drake_vs.checks import check_finite, check_integer, check_positive

# Drake documents pixel (0, 0)'s centre at (u, v) = (0, 0), but RenderEngineVtk draws
# pixel (i, j) where the model puts (i + 0.5, j + 0.5) (measured in
# tests/test_scene_rgbd_camera.py; Drake PR #10190 discusses the misalignment).
# Add this to a rendered image's pixel indices before pixel_to_normalized.
RENDERED_PIXEL_OFFSET = 0.5


@dataclasses.dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics of an undistorted pinhole camera, in pixels.

    Attributes:
        width, height: image size in pixels.
        focal_x, focal_y: focal lengths f_x, f_y in pixels.
        center_x, center_y: the principal point (c_u, c_v) in pixels.
    """

    width: int
    height: int
    focal_x: float
    focal_y: float
    center_x: float
    center_y: float

    def __post_init__(self):
        # Stored converted (plain int / float); frozen, hence object.__setattr__.
        for name in ("width", "height"):
            object.__setattr__(self, name, check_integer(
                f"PinholeCamera.{name}", getattr(self, name), minimum=1))
        for name in ("focal_x", "focal_y"):
            object.__setattr__(self, name, check_positive(
                f"PinholeCamera.{name}", getattr(self, name)))
        for name in ("center_x", "center_y"):
            object.__setattr__(self, name, check_finite(
                f"PinholeCamera.{name}", getattr(self, name)))

    @staticmethod
    def FromCameraInfo(info):
        """Builds the model from a ``pydrake.systems.sensors.CameraInfo``."""
        return PinholeCamera(
            width=info.width(), height=info.height(),
            focal_x=info.focal_x(), focal_y=info.focal_y(),
            center_x=info.center_x(), center_y=info.center_y(),
        )

    @staticmethod
    def FromFovY(width, height, fov_y_deg):
        """Builds the model the way Drake's ``CameraInfo(width, height, fov_y)`` does."""
        from pydrake.systems.sensors import CameraInfo

        width = check_integer("width", width, minimum=1)
        height = check_integer("height", height, minimum=1)
        fov_y_deg = check_finite("fov_y_deg", fov_y_deg)
        if not 0.0 < fov_y_deg < 180.0:
            raise ValueError(f"fov_y_deg: must be in (0, 180) degrees, got {fov_y_deg!r}")
        return PinholeCamera.FromCameraInfo(
            CameraInfo(width, height, np.radians(fov_y_deg)))

    def Miscalibrated(self, intrinsics_error):
        """The intrinsics a miscalibrated detector is given: f_x, f_y, c_u, c_v
        each × (1 + ``intrinsics_error``)."""
        scale = 1.0 + check_finite("intrinsics_error", intrinsics_error)
        return dataclasses.replace(
            self, focal_x=self.focal_x * scale, focal_y=self.focal_y * scale,
            center_x=self.center_x * scale, center_y=self.center_y * scale)

    def ToCameraInfo(self):
        """Returns the equivalent ``pydrake.systems.sensors.CameraInfo``."""
        from pydrake.systems.sensors import CameraInfo

        return CameraInfo(
            width=self.width, height=self.height,
            focal_x=self.focal_x, focal_y=self.focal_y,
            center_x=self.center_x, center_y=self.center_y,
        )

    def pixel_to_normalized(self, uv):
        """Maps pixel coordinates (..., 2) to normalised coordinates (..., 2)."""
        uv = np.asarray(uv, dtype=float)
        return np.stack(
            [(uv[..., 0] - self.center_x) / self.focal_x,
             (uv[..., 1] - self.center_y) / self.focal_y],
            axis=-1,
        )

    def normalized_to_pixel(self, xy):
        """Maps normalised coordinates (..., 2) to pixel coordinates (..., 2)."""
        xy = np.asarray(xy, dtype=float)
        return np.stack(
            [self.center_x + self.focal_x * xy[..., 0],
             self.center_y + self.focal_y * xy[..., 1]],
            axis=-1,
        )

    def contains_normalized(self, xy):
        """True where normalised points (..., 2) fall inside the image.

        Drake puts the centre of pixel (0, 0) at (u, v) = (0, 0), so the image
        covers −0.5 ≤ u ≤ width − 0.5 and −0.5 ≤ v ≤ height − 0.5.
        """
        xy = np.asarray(xy, dtype=float)
        # The borders in normalised coordinates, so that no point needs mapping.
        x_min = (-0.5 - self.center_x) / self.focal_x
        x_max = (self.width - 0.5 - self.center_x) / self.focal_x
        y_min = (-0.5 - self.center_y) / self.focal_y
        y_max = (self.height - 0.5 - self.center_y) / self.focal_y
        if xy.ndim == 2 and len(xy) <= 32:  # A target's points, every period:
            # in floats, which is faster than numpy for so few.
            return np.array([x_min <= x <= x_max and y_min <= y <= y_max
                             for x, y in xy.tolist()], dtype=bool)
        x, y = xy[..., 0], xy[..., 1]
        return (x >= x_min) & (x <= x_max) & (y >= y_min) & (y <= y_max)
