"""The models drake_vs ships (``package://drake_vs/...``), found through package.xml."""

import importlib.resources


def package_xml():
    """The path of models/package.xml, in a wheel or an editable install alike."""
    return str(importlib.resources.files("drake_vs.models") / "package.xml")


def ConfigureParser(parser):
    """Registers ``package://drake_vs`` with a ``pydrake.multibody.parsing.Parser``."""
    parser.package_map().AddPackageXml(package_xml())
    return parser
