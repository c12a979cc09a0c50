"""Campaign configs: every shipped campaign loads and its variants and fault
levels resolve on its base; the start pose has the drawn roll, tilt, depth and
lateral offset (checked from the pose itself); draws depend on the run's seed
only; overrides by dotted path pick the tagged class."""

import math

import numpy as np
import pytest

from drake_vs.campaigns import load_campaign
from drake_vs.campaigns.engines import check_campaign_scenarios, run_scenario
from drake_vs.campaigns.sampling import (
    apply_overrides,
    draw_faults,
    draw_start,
    plan_runs,
    start_pose,
)
from drake_vs.diagrams import free_camera
from drake_vs.loops.law_configs import Adaptive
from drake_vs.spatial import pose_error, theta_u_from_rotation
from fixtures_campaigns import CAMPAIGNS, write_tiny
from fixtures_paths import DIAGRAMS

SHIPPED = sorted(p.name for p in CAMPAIGNS.glob("*.yaml"))


def test_the_campaigns_are_there():
    assert {"free_camera_points.yaml", "free_camera_pbvs.yaml", "free_camera_partitioned.yaml",
            "free_camera_switching.yaml", "free_camera_hybrid_25d.yaml",
            "free_camera_polar.yaml", "arm_faults.yaml", "arm_faults_small.yaml"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_campaign_loads_and_its_scenarios_resolve(name):
    campaign = load_campaign(CAMPAIGNS / name)
    assert campaign.name == name.removesuffix(".yaml")
    check_campaign_scenarios(campaign)
    # The first run of each variant and level is a scenario its diagram accepts
    # (or an arm start beyond reach, which is a row, not an error).
    for spec in {(s.variant, s.fault): s for s in reversed(plan_runs(campaign))}.values():
        scenario, params, seed = run_scenario(campaign, spec)
        assert 0 <= seed < 2**63


def _rotation_angle(R):
    return math.degrees(np.linalg.norm(theta_u_from_rotation(R)))


@pytest.mark.parametrize("roll, tilt, direction, factor, lateral, psi", [
    (0, 0, 0, 1.0, 0.0, 0), (90, 0, 0, 1.0, 0.0, 0), (170, 30, 45, 1.7, 0.2, 200),
    (30, 60, 300, 0.5, 0.1, 10)])
def test_start_pose_has_the_drawn_parameters(roll, tilt, direction, factor, lateral, psi):
    scenario = free_camera.load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    X_CdO = scenario.X_CO_desired.GetDeterministicValue().GetAsMatrix4()
    p_OP = np.array(scenario.target_points)
    params = {"roll_deg": roll, "tilt_deg": tilt, "tilt_direction_deg": direction,
              "distance": factor, "lateral_m": lateral, "lateral_direction_deg": psi}
    X_CsO = start_pose(params, X_CdO, p_OP)
    centre = p_OP.mean(axis=0)
    c_s = X_CsO[:3, :3] @ centre + X_CsO[:3, 3]
    c_d = X_CdO[:3, :3] @ centre + X_CdO[:3, 3]
    # The target centre at the drawn depth and lateral offset.
    assert c_s[2] == pytest.approx(factor * c_d[2], abs=1e-12)
    assert np.hypot(c_s[0], c_s[1]) == pytest.approx(lateral, abs=1e-12)
    if lateral:
        assert math.degrees(math.atan2(c_s[1], c_s[0])) % 360 == pytest.approx(psi % 360)
    R_CdCs = X_CdO[:3, :3] @ X_CsO[:3, :3].T
    # Tilt: the angle between the two optical axes; roll: what is left about z.
    assert math.degrees(math.acos(np.clip(R_CdCs[2, 2], -1, 1))) == pytest.approx(tilt)
    if tilt == 0:
        assert _rotation_angle(R_CdCs) == pytest.approx(roll)
    # The tilt axis lies in the image plane at the drawn direction.
    axis = np.cross([0.0, 0.0, 1.0], R_CdCs[:, 2])
    if tilt:
        axis /= np.linalg.norm(axis)
        assert math.degrees(math.atan2(axis[1], axis[0])) % 360 == pytest.approx(
            direction % 360)


def test_draws_depend_only_on_the_campaign_seed_and_start(tmp_path):
    campaign = load_campaign(write_tiny(tmp_path, runs=50))
    forward = [draw_start(campaign, i) for i in range(50)]
    backward = [draw_start(campaign, i) for i in reversed(range(50))][::-1]
    assert forward == backward
    rolls = np.array([d["roll_deg"] for d in forward])
    assert rolls.min() >= 0 and rolls.max() <= 120 and rolls.std() > 20
    campaign.seed += 1
    assert draw_start(campaign, 0) != forward[0]


def test_generated_faults_have_the_level_sizes(tmp_path):
    campaign = load_campaign(CAMPAIGNS / "arm_faults.yaml")
    levels = {level.name: level for level in campaign.faults}
    for start in range(5):
        faults = draw_faults(campaign.seed, start, levels["hand_eye_3mm_1deg"])
        X = faults["camera_mount.error"].GetDeterministicValue().GetAsMatrix4()
        dp, dtheta = pose_error(np.eye(4), X)
        assert 1e3 * dp == pytest.approx(3.0) and math.degrees(dtheta) == pytest.approx(1.0)
        error = draw_faults(campaign.seed, start, levels["intrinsics_10pct"])
        assert abs(error["intrinsics_error"]) == pytest.approx(0.1)
    signs = {np.sign(draw_faults(campaign.seed, s, levels["intrinsics_10pct"])
                     ["intrinsics_error"]) for s in range(20)}
    assert signs == {-1.0, 1.0}


def test_overrides_by_dotted_path_pick_the_tagged_class(tmp_path):
    campaign = load_campaign(write_tiny(tmp_path))
    base = free_camera.load_scenario(filename=DIAGRAMS / "free_camera_tutorial.yaml")
    scenario = apply_overrides(base, campaign.variants[1].overrides, "variants[1]")
    assert scenario.scheme.interaction == "mean" and scenario.max_steps == 120
    assert scenario.gain == Adaptive(gain_at_zero=4, gain_at_infinity=0.4,
                                     slope_at_zero=30)
    assert base.scheme.interaction == "current" and base.gain == 0.5  # Unchanged.
    with pytest.raises(ValueError, match="variants.1.: scheme.nothing"):
        apply_overrides(base, [("scheme.nothing", "nothing: 1\n")], "variants[1]")


def test_a_grid_has_one_run_per_point(tmp_path):
    path = write_tiny(tmp_path)
    text = path.read_text().replace("runs: 4\n", "grid: true\n")
    start = text[text.index("start:"):text.index("variants:")]
    path.write_text(text.replace(start, "start: {roll_deg: [0, 90, 180], distance: [1.0, 1.5]}\n"))
    campaign = load_campaign(path)
    points = [draw_start(campaign, i) for i in range(6)]
    assert sorted((p["roll_deg"], p["distance"]) for p in points) == sorted(
        (r, d) for r in (0, 90, 180) for d in (1.0, 1.5))
    assert all(p["tilt_deg"] == 0 and p["lateral_m"] == 0 for p in points)
    assert len(plan_runs(campaign)) == 6 * 2  # Two variants.
