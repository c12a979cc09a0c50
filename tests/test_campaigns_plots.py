"""The campaign summaries from rows with known outcomes: census counts per
variant (local minima among them), the converged fraction per bin of a start
parameter, the fault table's statistics."""

import csv
import math

import numpy as np
import pytest

from drake_vs.campaigns.plots import (
    basin_fractions,
    write_basin,
    write_census,
    write_fault_report,
)


def _row(variant, roll, status, fault="none", error_mm=1.0, error_deg=0.1):
    return {"variant": variant, "fault": fault, "roll_deg": roll, "distance": 1.0,
            "tilt_deg": 0.0, "status": status, "translation_error_m": 1e-3 * error_mm,
            "rotation_error_deg": error_deg, "nan_twists": 0}


def test_census_counts_each_status_per_variant(tmp_path):
    rows = ([_row("mean", r, "converged") for r in (0, 10, 20)]
            + [_row("mean", 170, "local_minimum")]
            + [_row("desired", r, "converged") for r in (0, 10)]
            + [_row("desired", 170, "features_lost")])
    write_census(rows, tmp_path / "census.csv")
    with open(tmp_path / "census.csv") as f:
        table = {(line["variant"], line["fault"]): line for line in csv.DictReader(f)}
    assert table[("mean", "none")]["runs"] == "4"
    assert table[("mean", "none")]["local_minimum"] == "1"
    assert table[("mean", "none")]["converged"] == "3"
    assert table[("desired", "none")]["local_minimum"] == "0"
    assert table[("desired", "none")]["features_lost"] == "1"


def test_basin_fraction_per_bin():
    # Rolls 0..179: converged below 90°, one of two converged in [90, 126), none above.
    rows = [_row("current", r, "converged" if r < 90 or (r < 126 and r % 2 == 0)
                 else "local_minimum") for r in range(180)]
    centres, fractions = basin_fractions(rows, "roll_deg", bins=5)
    np.testing.assert_allclose(centres, [17.9, 53.7, 89.5, 125.3, 161.1])
    edges = np.linspace(0, 179, 6)
    expected = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = [r for r in range(180) if lo <= r < hi or (hi == 179 and r == 179)]
        expected.append(np.mean([r < 90 or (r < 126 and r % 2 == 0) for r in inside]))
    assert fractions["current"] == pytest.approx(expected)
    # Runs that never started are not in the denominator.
    refused = rows + [_row("current", r, "refused") for r in range(0, 180, 3)]
    assert basin_fractions(refused, "roll_deg", bins=5)[1]["current"] == pytest.approx(
        expected)


def test_basin_png_plots_only_what_varies(tmp_path):
    rows = [_row("current", r, "converged") for r in (0, 90, 180)]
    assert write_basin(rows, tmp_path / "basin.png") == ["roll_deg"]
    assert (tmp_path / "basin.png").stat().st_size > 0
    assert write_basin([_row("current", 0, "converged")], tmp_path / "none.png") == []


def test_fault_table_statistics(tmp_path):
    errors = [0.5, 1.0, 2.0, 4.0, 8.0]
    rows = ([_row("k", 0, "converged", "none", 0.01, 0.001)]
            + [_row("k", 0, "max_steps", "noise", e, e / 10) for e in errors]
            + [_row("k", 0, "crashed", "noise", math.nan, math.nan)])
    table = write_fault_report(rows, tmp_path / "faults.png", tmp_path / "faults.md")
    noise = next(entry for entry in table if entry["level"] == "noise")
    assert noise["runs"] == 6 and noise["converged"] == 0 and noise["crashes"] == 1
    assert noise["mm"] == pytest.approx((2.0, np.percentile(errors, 90), 8.0))
    assert noise["deg"] == pytest.approx((0.2, np.percentile(errors, 90) / 10, 0.8))
    text = (tmp_path / "faults.md").read_text()
    assert "| noise | 6 | 0 | 2 / 6.4 / 8 | 0.2 / 0.64 / 0.8 | 1 | 0 |" in text
    assert (tmp_path / "faults.png").stat().st_size > 0
