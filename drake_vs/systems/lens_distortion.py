"""A lens after Drake's pinhole renderer: distorts its images (layer 3)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageDepth32F, ImageRgba8U

from drake_vs.camera_model import RENDERED_PIXEL_OFFSET, PinholeCamera
from drake_vs.systems.point_detection import check_image_size
from drake_vs.vision.distortion import LensDistortion, distortion_maps, remap_image

__all__ = ["LensDistortionStage"]

# Opaque black where the lens shows a point outside the ideal image; there the
# depth is unknown, and Drake's "too far" (+inf) is what a detector skips.
_COLOR_BORDER = (0, 0, 0, 255)
_DEPTH_BORDER = np.inf


class LensDistortionStage(LeafSystem):
    """Distorts the ideal images of a camera as a lens with ``distortion`` would.

    .. pydrake_system::

        name: LensDistortionStage
        input_ports:
        - color_image
        - depth_image_32f (optional)
        output_ports:
        - color_image
        - depth_image_32f

    ``color_image`` (ImageRgba8U) is resampled bilinearly, ``depth_image_32f``
    (ImageDepth32F) at the nearest pixel (a blend of two surfaces' depths is
    neither); pixels whose ideal point is outside the rendered image are opaque
    black and +inf deep. The depth output is an empty image when its input is
    not connected. The maps are built once, here.

    Args:
        camera: the PinholeCamera of the images (their size and intrinsics).
        distortion: the LensDistortion; refused (ValueError) if it is not
            invertible over ``camera``'s image.
        pixel_offset: the images' pixel index + this is the camera model's
            coordinate; ``RENDERED_PIXEL_OFFSET`` for Drake's renderers.
    """

    def __init__(self, camera: PinholeCamera, distortion: LensDistortion,
                 pixel_offset: float = RENDERED_PIXEL_OFFSET):
        super().__init__()
        if not isinstance(distortion, LensDistortion):
            raise TypeError(f"LensDistortionStage distortion must be a "
                            f"LensDistortion, got {type(distortion).__name__}")
        distortion.Validate("LensDistortionStage distortion", camera)
        self._camera = camera
        self._distortion = distortion
        self._maps = distortion_maps(camera, distortion, float(pixel_offset))
        self._color_in = self.DeclareAbstractInputPort(
            "color_image", AbstractValue.Make(ImageRgba8U()))
        self._depth_in = self.DeclareAbstractInputPort(
            "depth_image_32f", AbstractValue.Make(ImageDepth32F()))
        self.DeclareAbstractOutputPort(
            "color_image", lambda: AbstractValue.Make(ImageRgba8U()),
            self._CalcColor, prerequisites_of_calc={self._color_in.ticket()})
        self.DeclareAbstractOutputPort(
            "depth_image_32f", lambda: AbstractValue.Make(ImageDepth32F()),
            self._CalcDepth, prerequisites_of_calc={self._depth_in.ticket()})

    @property
    def camera(self):
        return self._camera

    @property
    def distortion(self):
        return self._distortion

    def _CalcColor(self, context, output):
        image = self._color_in.Eval(context)
        check_image_size("LensDistortionStage", "color_image", image, self._camera)
        distorted = output.get_mutable_value()
        distorted.resize(image.width(), image.height())
        distorted.mutable_data[:] = remap_image(image.data, self._maps,
                                                border_value=_COLOR_BORDER)

    def _CalcDepth(self, context, output):
        distorted = output.get_mutable_value()
        if not self._depth_in.HasValue(context):
            distorted.resize(0, 0)
            return
        image = self._depth_in.Eval(context)
        check_image_size("LensDistortionStage", "depth_image_32f", image, self._camera)
        distorted.resize(image.width(), image.height())
        distorted.mutable_data[:] = remap_image(image.data, self._maps, nearest=True,
                                                border_value=_DEPTH_BORDER)
