"""A built closed loop: the Diagram and what its runs and reports need."""

import dataclasses

from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram

from drake_vs.camera_model import PinholeCamera
from drake_vs.loops.ports import Goal
from drake_vs.loops.stall import JointLimitStop

__all__ = ["BuiltLoop"]


@dataclasses.dataclass
class BuiltLoop:
    """What a diagram module's ``build`` returns.

    Attributes:
        diagram: the closed loop, with the outputs of ``ExportLoopOutputs``.
        setup: the diagram's resolved scenario (its own dataclass), validated.
        goal: the Goal its scheme servoes to (s*, Z* computed once).
        X_CdO: the true desired target pose in the camera frame (the goal's may be
            estimated), for the plots and the pose error.
        camera: the intrinsics the loop measures with (a PinholeCamera).
        depth_limit: the depth [m] above which a run counts as ``diverged``.
        title: a one-line name for plots (scheme, options).
        view: (camera_in_world, target_in_world) for the Meshcat viewer, or None.
        joint_limit: the JointLimitStop of an arm's loop (its ``limited_joint``
            output), or None.
    """

    diagram: Diagram
    setup: object
    goal: Goal
    X_CdO: RigidTransform
    camera: PinholeCamera
    depth_limit: float
    title: str
    view: tuple = None
    joint_limit: JointLimitStop | None = None
