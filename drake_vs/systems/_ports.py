"""Small helpers shared by the systems: argument checks, RigidTransform values and
splitting a packed output."""

import math

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform


def check_period(name, period):
    if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
        raise ValueError(f"{name} must be a positive number of seconds, got {period!r}")
    return float(period)


def check_positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return float(value)


def check_non_negative(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be ≥ 0 and finite, got {value!r}")
    return float(value)


def rigid_transform_value():
    return AbstractValue.Make(RigidTransform())


def to_matrix(X):
    """RigidTransform → 4×4 numpy array (the layer-1 pose representation)."""
    return X.GetAsMatrix4()


def export_split(builder, port, named_sizes):
    """Splits a packed vector output into named, exported outputs.

    A Python output callback costs microseconds while a C++ Demultiplexer's costs a
    fraction of one, so a system that computes several vectors at once packs them
    into one output and its enclosing Diagram exports the parts under their names.
    """
    from pydrake.systems.primitives import Demultiplexer

    demux = builder.AddNamedSystem(
        f"{port.get_name()}_split", Demultiplexer([size for _, size in named_sizes]))
    builder.Connect(port, demux.get_input_port())
    for i, (name, _) in enumerate(named_sizes):
        builder.ExportOutput(demux.get_output_port(i), name)
