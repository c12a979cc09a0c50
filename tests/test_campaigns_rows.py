"""A row from a Drake loop's trace: the final pose error from the X_CO columns,
σ_min and the largest cond(L̂) over the run, the depth ratio, the NaN twists;
rows.csv round-trips every double and drops a line an interruption cut short."""

import math
import types

import numpy as np
import pytest
from pydrake.math import RigidTransform

from drake_vs.campaigns.rows import COLUMNS, append_rows, read_rows, row_from_run
from drake_vs.loops.summary import RunResult
from drake_vs.reporting.trace import Trace

COLUMNS_OF_TRACE = (["k", "vx", "vy", "vz", "wx", "wy", "wz", "e_norm"]
                    + [f"X_CO_{c}" for c in ("x", "y", "z", "tux", "tuy", "tuz")]
                    + ["Z0", "Z1", "condition_number", "sigma1", "sigma2"])


def _result():
    nan = math.nan
    # Three samples; the second's twist is not finite. The final pose is 2 cm and
    # 10° about x from X_CdO = (0, 0, 0.75).
    angle = math.radians(10)
    data = [
        [0, 0.1, 0, 0, 0, 0, 0, 0.5, 0.1, 0, 1.0, 0.3, 0, 0, 1.0, 1.1, 40.0, 0.3, 0.02],
        [1, nan, 0, 0, 0, 0, 0, 0.7, 0.05, 0, 0.9, 0.2, 0, 0, 1.9, 1.2, 90.0, 0.2, 0.01],
        [2, 0.0, 0, 0, 0, 0, 0, 0.1, 0.02, 0, 0.75, angle, 0, 0, 0.8, 0.7, 30.0, 0.4, 0.05],
    ]
    trace = Trace.FromArray(COLUMNS_OF_TRACE, np.array(data))
    summary = {"status": "max_steps", "steps": 3, "final_error": 0.1,
               "message": "first line\nsecond line"}
    built = types.SimpleNamespace(
        X_CdO=RigidTransform([0, 0, 0.75]),
        goal=types.SimpleNamespace(Z_initial=np.array([1.0, 1.1]),
                                   Z_star=np.array([0.75, 0.75])))
    return RunResult(trace, summary), built


def test_row_from_a_trace():
    result, built = _result()
    row = row_from_run(result, built)
    assert row["status"] == "max_steps" and row["steps"] == 3
    assert row["e_norm_final"] == 0.1 and row["e_norm_max"] == 0.7
    assert row["translation_error_m"] == pytest.approx(0.02, abs=1e-15)
    assert row["rotation_error_deg"] == pytest.approx(10.0, abs=1e-12)
    assert row["max_depth_ratio"] == pytest.approx(1.9 / 1.1)
    assert row["min_singular_value"] == 0.01
    assert row["condition_number_max"] == 90.0
    assert row["nan_twists"] == 1
    assert row["message"] == "first line"


def test_arm_rows_take_the_summary_pose_error():
    result, built = _result()
    result.summary.update(final_pose_error_mm=1.5, final_pose_error_deg=0.25)
    row = row_from_run(result, built)
    assert row["translation_error_m"] == pytest.approx(1.5e-3)
    assert row["rotation_error_deg"] == 0.25


def _full_row(run_id, value):
    row = {name: value for name in COLUMNS}
    row.update(run_id=run_id, start_id=run_id, seed=2**63 - 1, steps=7, nan_twists=0,
               variant="mean, adaptive", fault="none", status="converged",
               message='a "quoted", message')
    return row


def test_rows_csv_round_trips_and_drops_a_cut_line(tmp_path):
    path = tmp_path / "rows.csv"
    values = [0.1 + 0.2, 1 / 3, math.nextafter(1.0, 2.0), math.inf, 5e-324]
    append_rows(path, [_full_row(i, v) for i, v in enumerate(values)])
    rows = read_rows(path)
    assert [row["roll_deg"] for row in rows] == values  # Exactly.
    assert rows[0]["message"] == 'a "quoted", message' and rows[0]["seed"] == 2**63 - 1
    with open(path, "a") as f:
        f.write("5,5,3,mean,none,0.1")  # A line an interruption cut short.
    assert len(read_rows(path)) == len(values)
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a campaign's rows.csv"):
        read_rows(tmp_path / "other.csv")
