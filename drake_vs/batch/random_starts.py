"""Seeded random starts around a free-camera scenario, for tests, benchmarks and
campaigns: the target at a random distance in front of the camera, rotated
about the optical axis and tilted, every point in the image."""

import dataclasses
import math

import numpy as np
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RollPitchYaw

from drake_vs.features.points import project_points

__all__ = ["random_starts"]


def random_starts(scenario, count, *, seed, max_rotation_deg=90.0, max_tilt_deg=20.0,
                  distance=(0.5, 1.5), max_offset=0.15):
    """``count`` copies of ``scenario`` (a free_camera.Scenario) with random
    X_CO_initial: yaw about the optical axis uniform in ±``max_rotation_deg``,
    roll and pitch in ±``max_tilt_deg``, depth uniform in ``distance`` [m],
    lateral offset in ±``max_offset`` × depth; draws that put a target point
    outside the image are drawn again."""
    camera = scenario.camera.Build()
    p_OP = np.asarray(scenario.target_points, dtype=float)
    rng = np.random.default_rng(seed)
    starts = []
    while len(starts) < count:
        roll, pitch = np.radians(rng.uniform(-max_tilt_deg, max_tilt_deg, 2))
        yaw = math.radians(rng.uniform(-max_rotation_deg, max_rotation_deg))
        depth = rng.uniform(*distance)
        x, y = rng.uniform(-max_offset, max_offset, 2) * depth
        X_CO = RigidTransform(RollPitchYaw(roll, pitch, yaw), [x, y, depth])
        # As the scenario will hold it (a Transform keeps roll-pitch-yaw).
        X_CO = Transform(X_CO)
        s, Z = project_points(X_CO.GetDeterministicValue().GetAsMatrix4(), p_OP)
        if np.all(Z > 0.0) and np.all(camera.contains_normalized(s.reshape(-1, 2))):
            starts.append(dataclasses.replace(scenario, X_CO_initial=X_CO))
    return starts
