"""Every shipped scenario (diagrams/*.yaml) loads with the scheme-config schema,
resolves, and is run by some test: a YAML added without one fails here."""

import importlib
import pathlib

import pytest
from pydrake.common.yaml import yaml_load_file

from drake_vs.diagrams import DIAGRAMS as DIAGRAM_MODULES
from drake_vs.loops import scheme_configs as sc
from fixtures_paths import DIAGRAMS

SHIPPED = sorted(p.name for p in DIAGRAMS.glob("*.yaml"))
# test_diagram_free_camera_schemes runs every free_camera_*.yaml through the CLI (a glob).
RUN_BY_GLOB = {"free_camera_": "test_diagram_free_camera_schemes.py"}


def _module(name):
    return importlib.import_module(
        DIAGRAM_MODULES[yaml_load_file(str(DIAGRAMS / name))["diagram"]])


def test_the_scenarios_are_there():
    assert "free_camera_tutorial.yaml" in SHIPPED
    assert {"arm_ibvs.yaml", "arm_pbvs_cto.yaml", "arm_hybrid_25d.yaml"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_loads_and_resolves(name):
    module = _module(name)
    scenario = module.load_scenario(filename=DIAGRAMS / name)
    assert isinstance(scenario.scheme, sc.SCHEME_CONFIGS)
    module.resolve(scenario)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_is_run_by_a_test(name):
    here = pathlib.Path(__file__)
    for prefix, test_file in RUN_BY_GLOB.items():
        if name.startswith(prefix):
            text = (here.parent / test_file).read_text()
            assert f'glob("{prefix}*.yaml")' in text
            return
    naming = [p.name for p in sorted(here.parent.glob("test_*.py"))
              if p != here and name in p.read_text()]
    assert naming, f"no test runs diagrams/{name}"
