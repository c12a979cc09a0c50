"""A campaign's rows: one per run, its columns, the row of a Drake loop's trace
and summary, and rows.csv (appended chunk by chunk, read back to resume,
rewritten sorted by run_id at the end)."""

import csv
import math
import os
import re

import numpy as np

from drake_vs.campaigns.sampling import START_COLUMNS
from drake_vs.spatial import homogeneous, pose_error, rotation_from_theta_u

__all__ = ["COLUMNS", "MEASURED", "TIMING_COLUMNS", "append_rows", "failed_row",
           "read_rows", "row_from_run", "write_sorted"]

# run_id: the row's place (variant-major, then fault level, then start);
# start_id: the start drawn, from SeedSequence([campaign seed, start_id]); seed:
# the noise seed the run used, from the same sequence; the start parameters (NaN
# distance: the desired one); the measured columns; wall_s: the run's time.
MEASURED = ("status", "steps", "e_norm_final", "e_norm_max", "translation_error_m",
            "rotation_error_deg", "max_depth_ratio", "min_singular_value",
            "condition_number_max", "nan_twists")
COLUMNS = (("run_id", "start_id", "seed", "variant", "fault") + START_COLUMNS
           + MEASURED + ("message", "wall_s"))
TIMING_COLUMNS = ("wall_s",)
_INTEGER = {"run_id", "start_id", "seed", "steps", "nan_twists"}
_TEXT = {"variant", "fault", "status", "message"}
_TWIST = ["vx", "vy", "vz", "wx", "wy", "wz"]


def _column_or_none(trace, names):
    return trace[names] if names and all(n in trace.columns for n in names) else None


def _max_depth_ratio(trace, built):
    """The largest depth over the run ÷ the largest initial or desired depth: the
    quantity ``divergence_depth_ratio`` bounds."""
    Z = _column_or_none(trace, trace.columns_with_prefix("Z"))
    goal = built.goal
    reference = max(np.max(goal.Z_initial), np.max(goal.Z_star))
    if Z is None or not Z.size or not reference > 0:
        return math.nan
    return float(np.nanmax(Z) / reference) if np.isfinite(Z).any() else math.nan


def row_from_run(result, built):
    """The measured columns of a Drake loop's RunResult: the final pose error from
    the trace's X_CO (free camera: [x, y, z, θu] against X_CO_desired, 34.12's
    e of PBVS) or the arm summary's final_pose_error_mm/deg, the smallest σ of
    L̂ over the run from its sigma columns, the largest cond(L̂)."""
    trace, summary = result.trace, result.summary
    row = {"status": summary["status"], "steps": int(summary["steps"]),
           "e_norm_final": float(summary["final_error"]),
           "message": (summary.get("message") or "").splitlines()[0][:200]
           if summary.get("message") else ""}
    e = trace["e_norm"] if "e_norm" in trace.columns else np.zeros(0)
    row["e_norm_max"] = float(np.nanmax(e)) if np.isfinite(e).any() else math.nan
    if "final_pose_error_mm" in summary:
        row["translation_error_m"] = 1e-3 * summary["final_pose_error_mm"]
        row["rotation_error_deg"] = summary["final_pose_error_deg"]
    else:
        pose = _column_or_none(trace, [f"X_CO_{c}" for c in
                                       ("x", "y", "z", "tux", "tuy", "tuz")])
        dp = dtheta = math.nan
        if pose is not None and len(pose) and np.all(np.isfinite(pose[-1])):
            X_CO = homogeneous(rotation_from_theta_u(pose[-1, 3:]), pose[-1, :3])
            dp, dtheta = pose_error(X_CO, built.X_CdO.GetAsMatrix4())
        row["translation_error_m"] = float(dp)
        row["rotation_error_deg"] = math.degrees(float(dtheta))
    row["max_depth_ratio"] = _max_depth_ratio(trace, built)
    sigma = _column_or_none(trace, [c for c in trace.columns
                                    if re.fullmatch(r"sigma\d+", c)])
    row["min_singular_value"] = (float(np.nanmin(sigma)) if sigma is not None
                                 and np.isfinite(sigma).any() else math.nan)
    cond = trace["condition_number"] if "condition_number" in trace.columns else None
    row["condition_number_max"] = (float(np.nanmax(cond)) if cond is not None
                                   and np.isfinite(cond).any() else math.nan)
    twist = _column_or_none(trace, _TWIST)
    row["nan_twists"] = int(np.sum(~np.all(np.isfinite(twist), axis=1))) if (
        twist is not None) else 0
    return row


def failed_row(status, error):
    """The measured columns of a run that did not run (``unreachable``,
    ``refused``) or raised (``crashed``): the exception's one-line message."""
    message = str(error).strip().splitlines()[0] if str(error).strip() else type(
        error).__name__
    row = {name: math.nan for name in MEASURED}
    row.update(status=status, steps=0, nan_twists=0, message=message[:200])
    return row


def _text(name, value):
    if name in _TEXT:
        return "" if value is None else str(value)
    if name in _INTEGER:  # Empty where the engine does not report it.
        return "" if value is None or value != value else str(int(value))
    value = float(value) if value is not None else math.nan
    return repr(value)  # Round-trips every double exactly.


def append_rows(path, rows):
    """Appends ``rows`` (dicts by COLUMNS) to the CSV at ``path`` (with the header
    if new), flushed and synced, so that an interrupted campaign keeps them."""
    new = not os.path.exists(path) or os.path.getsize(path) == 0
    with open(path, "a", newline="") as f:
        writer = csv.writer(f)
        if new:
            writer.writerow(COLUMNS)
        for row in rows:
            writer.writerow([_text(name, row.get(name)) for name in COLUMNS])
        f.flush()
        os.fsync(f.fileno())


def _value(name, text):
    if name in _TEXT:
        return text
    if name in _INTEGER:
        return int(text) if text else math.nan
    return float(text)


def read_rows(path):
    """The rows of a rows.csv (dicts by COLUMNS); a last line cut short by an
    interruption is dropped. Raises ValueError if its header is not COLUMNS."""
    if not os.path.exists(path):
        return []
    rows = []
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            return []
        if tuple(header) != COLUMNS:
            raise ValueError(f"{path}: its columns are not a campaign's rows.csv")
        for line in reader:
            if len(line) != len(COLUMNS):
                continue
            try:
                rows.append({n: _value(n, t) for n, t in zip(COLUMNS, line)})
            except ValueError:
                continue
    return rows


def write_sorted(path, rows, fmt="csv"):
    """Rewrites ``path`` with ``rows`` sorted by run_id, one row per run_id;
    with ``fmt`` "parquet" also writes rows.parquet beside it (pyarrow)."""
    by_id = {row["run_id"]: row for row in rows}
    ordered = [by_id[k] for k in sorted(by_id)]
    temporary = f"{path}.tmp"
    if os.path.exists(temporary):
        os.remove(temporary)
    append_rows(temporary, ordered)
    os.replace(temporary, path)
    if fmt == "parquet":
        import pyarrow
        import pyarrow.parquet

        table = pyarrow.table({name: [row[name] for row in ordered] for name in COLUMNS})
        pyarrow.parquet.write_table(table, os.path.splitext(path)[0] + ".parquet")
    return ordered
