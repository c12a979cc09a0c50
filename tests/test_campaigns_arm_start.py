"""An arm campaign's start: q_initial from the camera IK puts the wrist camera at
the drawn start pose (checked by the plant's forward kinematics), and a start
beyond the arm's reach is a row ``unreachable``, not an error."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_vs.campaigns import load_campaign
from drake_vs.campaigns.engines import run_chunk, run_scenario
from drake_vs.campaigns.sampling import RunSpec, start_pose
from drake_vs.scenes.arm import TARGET_POINTS_O
from drake_vs.scenes.arm_station import AddArmStation

CAMPAIGN = """\
name: arm_start
scenario: arm_ibvs.yaml
engine: diagram
seed: 11
runs: 3
start: {{roll_deg: [-30, 30], tilt_deg: [0, 5], tilt_direction_deg: [0, 360],
         distance: [{near}, {far}], lateral_m: [0, 0.03], lateral_direction_deg: [0, 360]}}
variants:
  - {{name: kinematic, set: {{dynamics: kinematic, max_steps: 5}}}}
"""


def _campaign(tmp_path, near, far):
    path = tmp_path / "arm_start.yaml"
    path.write_text(CAMPAIGN.format(near=near, far=far))
    return load_campaign(path)


def test_ik_start_puts_the_camera_at_the_drawn_pose(tmp_path):
    campaign = _campaign(tmp_path, 0.9, 1.2)
    for start_id in range(3):
        scenario, params, _ = run_scenario(campaign, RunSpec(start_id, start_id, 0, 0))
        X_WO = scenario.X_WO.GetDeterministicValue()
        station = AddArmStation(DiagramBuilder(), X_WO=X_WO, q_initial=scenario.q_initial)
        context = station.plant.CreateDefaultContext()
        station.plant.SetPositions(context, station.arm, scenario.q_initial)
        X_CO = station.plant.CalcRelativeTransform(context, station.camera_frame,
                                                   station.plate_frame).GetAsMatrix4()
        X_CdO = scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4()
        expected = start_pose(params, X_CdO, TARGET_POINTS_O)
        np.testing.assert_allclose(X_CO, expected, atol=1e-9)
        assert params["distance"] >= 0.9 and abs(params["roll_deg"]) <= 30


def test_a_start_beyond_reach_is_an_unreachable_row(tmp_path):
    # The camera 20× the desired 0.55 m from the plate: 11 m, beyond the arm.
    campaign = _campaign(tmp_path, 20.0, 20.0)
    rows = run_chunk(campaign, [RunSpec(0, 0, 0, 0)])
    assert [row["status"] for row in rows] == ["unreachable"]
    assert rows[0]["message"] and rows[0]["steps"] == 0
    assert rows[0]["distance"] == pytest.approx(20.0)
