"""The models drake_vs ships (``package://drake_vs/...``), found through package.xml."""

import importlib.resources


def package_xml():
    """The path of models/package.xml, in a wheel or an editable install alike."""
    return str(importlib.resources.files("drake_vs.models") / "package.xml")


def ConfigureParser(parser):
    """Registers ``package://drake_vs`` with a ``pydrake.multibody.parsing.Parser``."""
    parser.package_map().AddPackageXml(package_xml())
    return parser


def AddWeldedModel(plant, parser, url, frame_name, X_WF=None):
    """Adds the model at ``url`` to ``plant`` with a Parser (``parser``, or a new
    one; ``package://drake_vs`` is registered on it if it is not already) and
    welds its frame ``frame_name`` to the world at ``X_WF`` (default: identity).
    Returns its ModelInstanceIndex."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.parsing import Parser

    if parser is None:
        parser = Parser(plant)
    if not parser.package_map().Contains("drake_vs"):
        ConfigureParser(parser)
    (instance,) = parser.AddModelsFromUrl(url)
    X_WF = RigidTransform() if X_WF is None else RigidTransform(X_WF)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(frame_name, instance), X_WF)
    return instance
