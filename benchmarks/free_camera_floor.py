"""The floor of a diagram's step, and where a real step's time goes.

``empty_callbacks`` patches the callbacks of every Python LeafSystem of the
free-camera diagrams so that they do nothing (an output keeps its allocated
value, an update leaves the state as it was; a pose output is the identity): a
diagram built inside it has the same systems, ports, state, events,
prerequisites and connections as the real one, so its step costs what Drake's
event dispatch and the Python callback round trips cost, and nothing else.

``pulling_callbacks`` does the same but each callback first evaluates every
input port of its system that has a value (and the camera's update its pose
output, as the real one does), as the real callbacks do: the same data flow
through the same systems, without the math or the writes.

``callback_times`` wraps the same callbacks with timers: each one's time
without the callbacks it triggers (an Eval that makes an upstream system
compute is charged to that system).
"""

import collections
import contextlib
import functools
import time
from unittest import mock

from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram

_IDENTITY = RigidTransform()


def _nothing(self, context, output):
    pass


def _identity_pose(self, context, output):
    output.set_value(_IDENTITY)


# Class name → {callback method name: its empty replacement}: every callback
# each Python LeafSystem of the free-camera diagram declares.
_EMPTY_CALLBACKS = {
    "FreeFlyingCamera": {"_Update": _nothing, "_CalcAppliedTwist": _nothing,
                         "_CalcCommandScale": _nothing, "_CalcPose": _identity_pose},
    "_Projection": {"_CalcMeasurement": _nothing, "_CalcPose": _identity_pose},
    "_Estimate": {"_Calc": _nothing},
    "VisualServoController": {"_Update": _nothing},
    "_Diagnose": {"_Calc": _nothing},
}


def _pull_inputs(system, context):
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if port.HasValue(context):
            port.Eval(context)


def _pulling(empty):
    def callback(self, context, output):
        _pull_inputs(self, context)
        empty(self, context, output)
    return callback


def _pulling_camera_update(self, context, discrete_state):
    self.get_pose_output_port().Eval(context)


def _pulling_callbacks(cls_name, name):
    if (cls_name, name) == ("FreeFlyingCamera", "_Update"):
        return _pulling_camera_update
    return _pulling(_EMPTY_CALLBACKS[cls_name][name])


def python_leaf_classes(diagram):
    """The classes of the Python LeafSystems in ``diagram``, nested ones too."""
    classes = set()
    for system in diagram.GetSystems():
        if isinstance(system, Diagram):
            classes |= python_leaf_classes(system)
        elif not type(system).__module__.startswith("pydrake"):
            classes.add(type(system))
    return classes


def _callbacks(diagram):
    """(class, method name) of every callback of ``diagram``'s Python systems."""
    pairs = []
    for cls in sorted(python_leaf_classes(diagram), key=lambda c: c.__name__):
        if cls.__name__ not in _EMPTY_CALLBACKS:
            raise ValueError(f"free_camera_floor: no empty callbacks for {cls.__name__}")
        for name in _EMPTY_CALLBACKS[cls.__name__]:
            if not hasattr(cls, name):
                raise ValueError(f"free_camera_floor: {cls.__name__} has no {name}")
            pairs.append((cls, name))
    return pairs


@contextlib.contextmanager
def empty_callbacks(diagram):
    """Within it, the Python systems of ``diagram`` (a built diagram, to find
    their classes) get empty callbacks: build the floor's diagram inside it."""
    with contextlib.ExitStack() as stack:
        for cls, name in _callbacks(diagram):
            stack.enter_context(mock.patch.object(
                cls, name, _EMPTY_CALLBACKS[cls.__name__][name]))
        yield


@contextlib.contextmanager
def pulling_callbacks(diagram):
    """As ``empty_callbacks``, but each callback evaluates its system's inputs."""
    with contextlib.ExitStack() as stack:
        for cls, name in _callbacks(diagram):
            stack.enter_context(mock.patch.object(
                cls, name, _pulling_callbacks(cls.__name__, name)))
        yield


@contextlib.contextmanager
def callback_times(diagram):
    """Within it, the Python systems' callbacks of a diagram built inside it are
    timed. Yields a dict "Class.method" → [total seconds, calls], each callback's
    time without the callbacks it triggered."""
    totals = collections.defaultdict(lambda: [0.0, 0])
    children = []  # The time of the callbacks triggered, one entry per open call.

    def timed(key, f):
        @functools.wraps(f)
        def wrapper(*args, **kwargs):
            children.append(0.0)
            start = time.perf_counter()
            try:
                return f(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - start
                total = totals[key]
                total[0] += elapsed - children.pop()
                total[1] += 1
                if children:
                    children[-1] += elapsed
        return wrapper

    with contextlib.ExitStack() as stack:
        for cls, name in _callbacks(diagram):
            stack.enter_context(mock.patch.object(
                cls, name, timed(f"{cls.__name__}.{name}", getattr(cls, name))))
        yield totals
