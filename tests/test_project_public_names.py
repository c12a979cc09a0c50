"""The public surface: every package lists its names in ``__all__`` and each one
imports; no module imports another module's ``_`` names, and a private module
(``_ports``) is imported only inside its own package."""

import ast
import importlib

import pytest

from fixtures_paths import REPO

PACKAGES = sorted(
    ".".join(("drake_vs",) + path.parent.relative_to(REPO / "drake_vs").parts)
    for path in (REPO / "drake_vs").rglob("__init__.py"))
MODULES_WITH_ALL = ["drake_vs.checks"] + [f"drake_vs.loops.{name}" for name in (
    "scheme_configs", "runner", "schemes", "law_configs", "target_configs",
    "scene_checks", "yaml_checks", "stall", "estimated_interaction", "laws",
    "scheme_wiring", "image_feature_schemes", "summary", "tracking",
    "tracking_configs", "target_motion", "arm_settings", "calibration",
    "extrinsic_configs", "probe", "robots", "wheeled_base_settings", "quadrotor_parts",
    "trace_layout", "fault_configs", "faults")] + [
    "drake_vs.batch", "drake_vs.campaigns"]
_NAMEDTUPLE_API = {"_fields", "_replace", "_asdict", "_make"}
SOURCES = sorted(p for folder in ("drake_vs", "diagrams", "benchmarks", "tests")
                 for p in (REPO / folder).rglob("*.py"))


@pytest.mark.parametrize("name", PACKAGES + MODULES_WITH_ALL)
def test_every_listed_name_imports(name):
    module = importlib.import_module(name)
    assert hasattr(module, "__all__"), f"{name} has no __all__"
    assert len(set(module.__all__)) == len(module.__all__)
    for public in module.__all__:
        assert not public.startswith("_") or public.startswith("__"), public
        assert hasattr(module, public), f"{name}.{public} is listed but missing"


def _package_of(path):
    return ".".join(path.relative_to(REPO).with_suffix("").parts[:-1])


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(REPO)))
def test_no_module_imports_private_names_of_another(path):
    tree = ast.parse(path.read_text())
    package = _package_of(path)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            for alias in node.names:
                assert not alias.name.startswith("_"), (
                    f"{path.name} imports {alias.name} from {node.module}")
            parts = node.module.split(".")
            private = [i for i, part in enumerate(parts) if part.startswith("_")]
            if private and parts[0] == "drake_vs":  # systems._ports: in systems.
                owner = ".".join(parts[:private[0]])
                assert package.replace("diagrams", "drake_vs.diagrams") == owner, (
                    f"{path.name} imports the private module {node.module}")
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            if (node.attr.startswith("_") and not node.attr.startswith("__")
                    and node.attr not in _NAMEDTUPLE_API):
                # module._name: only on names bound by an import of drake_vs.
                bound = {a.asname or a.name.split(".")[0]
                         for n in ast.walk(tree) if isinstance(n, ast.Import)
                         for a in n.names if a.name.startswith("drake_vs")}
                bound |= {a.asname or a.name for n in ast.walk(tree)
                          if isinstance(n, ast.ImportFrom) and n.module
                          and n.module.startswith("drake_vs") for a in n.names}
                assert node.value.id not in bound, (
                    f"{path.name} reads {node.value.id}.{node.attr}")
