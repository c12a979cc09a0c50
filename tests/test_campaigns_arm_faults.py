"""The small arm fault campaign (campaigns/arm_faults_small.yaml) runs on the
rendered arm: a row for every fault level, no crash, no NaN twist, and a fault
report whose numbers are the rows'."""

import math

import numpy as np

from drake_vs.campaigns import load_campaign, read_rows, sweep
from fixtures_campaigns import CAMPAIGNS

CAMPAIGN = CAMPAIGNS / "arm_faults_small.yaml"


def test_every_level_runs_without_crash_or_nan(tmp_path):
    assert sweep(CAMPAIGN, tmp_path, backend="process", workers=2) == 0
    rows = read_rows(tmp_path / "rows.csv")
    levels = [level.name for level in load_campaign(CAMPAIGN).faults]
    assert [row["fault"] for row in rows] == levels
    assert all(row["status"] not in ("crashed", "refused", "unreachable") for row in rows)
    assert all(row["nan_twists"] == 0 for row in rows)
    assert all(math.isfinite(row["translation_error_m"]) for row in rows)
    by_level = {row["fault"]: row for row in rows}
    # The faults act: the noisy and occluded runs end farther from the goal
    # than the fault-free one.
    clean = by_level["none"]["translation_error_m"]
    assert clean < 1e-3
    assert by_level["noise_1px"]["translation_error_m"] > clean
    assert by_level["occluded_disk_30pct"]["translation_error_m"] > clean
    table = (tmp_path / "faults.md").read_text().splitlines()
    assert len(table) == 4 + len(levels)
    line = next(line for line in table if line.startswith("| none |"))
    assert f"{1e3 * clean:.3g} / " in line
    assert (tmp_path / "faults.png").stat().st_size > 0
    assert np.all([row["steps"] > 0 for row in rows])
