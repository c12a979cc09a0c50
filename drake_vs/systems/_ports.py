"""Small helpers shared by the systems: RigidTransform values and splitting a
packed output (the argument checks are in ``drake_vs.checks``)."""

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform


def rigid_transform_value():
    return AbstractValue.Make(RigidTransform())


def to_matrix(X):
    """RigidTransform → 4×4 numpy array (the layer-1 pose representation)."""
    return X.GetAsMatrix4()


class PackedLayout:
    """Named vectors of fixed sizes packed, in order, into one vector output.

    The one place where (name, size) pairs become offsets: a system writes its
    parts by name (``write``) and ``export_split`` exports them by name, so no
    system writes an offset by hand.

    Args:
        named_sizes: [(name, size), ...] in packing order, sizes ≥ 1.
    """

    def __init__(self, named_sizes):
        self.named_sizes = tuple((str(name), int(size)) for name, size in named_sizes)
        self._slices = []  # (name, slice, size): built once, used by every write.
        start = 0
        for name, size in self.named_sizes:
            if size < 1:
                raise ValueError(f"PackedLayout: part {name!r} has size {size}")
            self._slices.append((name, slice(start, start + size), size))
            start += size
        if len({name for name, _ in self.named_sizes}) != len(self._slices):
            raise ValueError(f"PackedLayout: repeated part names in {self.named_sizes}")
        self.size = start
        self._names = {name: None for name, _ in self.named_sizes}.keys()

    def write(self, output, /, **parts):
        """Writes every part (name=1-D sequence of its size) into the BasicVector
        ``output`` of size ``self.size``."""
        if parts.keys() != self._names:
            raise ValueError(f"PackedLayout.write: parts {sorted(parts)}, expected "
                             f"{[name for name, _ in self.named_sizes]}")
        packed = output.get_mutable_value()
        for name, part, size in self._slices:
            value = parts[name]
            if len(value) != size:  # A scalar would be broadcast silently.
                raise ValueError(f"PackedLayout.write: part {name!r} has {len(value)} "
                                 f"entries, expected {size}")
            packed[part] = value


def export_split(builder, port, layout):
    """Splits a packed vector output into named, exported outputs.

    A Python output callback costs microseconds while a C++ Demultiplexer's costs a
    fraction of one, so a system that computes several vectors at once packs them
    into one output and its enclosing Diagram exports the parts under their names.

    Args:
        builder: the enclosing Diagram's DiagramBuilder.
        port: the packed vector output port, of size ``layout.size``.
        layout: a PackedLayout, or its [(name, size), ...].
    """
    from pydrake.systems.primitives import Demultiplexer

    if not isinstance(layout, PackedLayout):
        layout = PackedLayout(layout)
    if port.size() != layout.size:
        raise ValueError(f"export_split: port {port.get_name()!r} has size "
                         f"{port.size()}, the layout {layout.size}")
    demux = builder.AddNamedSystem(
        f"{port.get_name()}_split", Demultiplexer([size for _, size in layout.named_sizes]))
    builder.Connect(port, demux.get_input_port())
    for i, (name, _) in enumerate(layout.named_sizes):
        builder.ExportOutput(demux.get_output_port(i), name)
