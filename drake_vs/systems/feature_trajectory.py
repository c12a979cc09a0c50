"""A planned desired-feature trajectory s*(t) as a source system (34.5.3)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_vs.control.trajectory import FeatureTrajectory


class FeatureTrajectorySource(LeafSystem):
    """Outputs a planned s*(t) and the feed-forward the controller needs.

    .. pydrake_system::

        name: FeatureTrajectorySource
        input_ports: []
        output_ports:
        - desired_features
        - desired_feature_velocity
        - error_time_derivative

    ``desired_features`` = s*(t), ``desired_feature_velocity`` = ṡ*(t) and
    ``error_time_derivative`` = ∂e/∂t = −ṡ*(t), for VisualServoController's port of
    that name: v = −λ L̂⁺ (s − s*(t)) + L̂⁺ ṡ*(t). Before 0 and after the plan's
    duration s* holds its end values and ṡ* = 0.

    Args:
        trajectory: a ``control.trajectory.FeatureTrajectory``
            (``plan_feature_trajectory(s(0), s*, T)``).
    """

    def __init__(self, *, trajectory):
        super().__init__()
        if not isinstance(trajectory, FeatureTrajectory):
            raise TypeError("trajectory must be a FeatureTrajectory "
                            "(drake_vs.control.plan_feature_trajectory)")
        self._trajectory = trajectory
        k = trajectory.s_final.size
        for name, sign, index in (("desired_features", 1.0, 0),
                                  ("desired_feature_velocity", 1.0, 1),
                                  ("error_time_derivative", -1.0, 1)):
            self.DeclareVectorOutputPort(
                name, k, self._MakeCalc(sign, index),
                prerequisites_of_calc={self.time_ticket()})

    @property
    def trajectory(self):
        return self._trajectory

    def _MakeCalc(self, sign, index):
        def calc(context, output):
            value = self._trajectory.evaluate(context.get_time())[index]
            output.SetFromVector(sign * np.asarray(value).reshape(-1))
        return calc
