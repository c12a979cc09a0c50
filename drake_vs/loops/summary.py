"""What a run reports: its summary fields (summary.json), from its trace and
status, and a simulated scenario's result."""

import dataclasses
import math

import numpy as np

from drake_vs.control.status import ServoStatus

from drake_vs.reporting.trace import Trace

__all__ = ["RunResult", "summarize_run"]


@dataclasses.dataclass
class RunResult:
    """A simulated scenario: its trace and summary (the summary.json fields)."""

    trace: Trace
    summary: dict


def summarize_run(run, settings=None):
    """The summary fields every loop reports, from a ServoRun; with ``settings``
    (the scenario) also its diagram, scheme and the scheme's L̂ mode. A run that
    recorded no sample reports NaN values; ``message`` says why a run failed or
    was interrupted (None otherwise)."""
    trace = run.trace
    named = {} if settings is None else {
        "diagram": settings.diagram, "scheme": settings.scheme.name,
        "interaction": getattr(settings.scheme, "interaction", None)}

    def last(name, reduce=lambda column: column[-1]):
        column = trace[name]
        return float(reduce(column)) if column.size else float("nan")

    depths = trace.columns_with_prefix("Z")
    return {
        **named,
        "status": str(run.status), "message": run.message, "steps": len(trace),
        "final_time": last("t"),
        "initial_error": last("e_norm", lambda column: column[0]),
        "final_error": last("e_norm"),
        "final_pixel_error_rms": last("pixel_error_rms"),
        "min_depth": last(depths, np.min), "max_depth": last(depths, np.max),
        **({"final_true_pixel_error_rms": last("true_pixel_error_rms")}
           if "true_pixel_error_rms" in trace.columns else {}),
        **({"gain_solves": int(last("gain_solves"))}
           if "gain_solves" in trace.columns and len(trace) else {}),
        **(_steady_fields(trace, settings.steady_window)
           if settings is not None and settings.is_tracking_run else {}),
    }


def _steady_fields(trace, window):
    """A tracking run's error over its final ``window`` [s] (the samples with
    t ≥ t_final − window): the mean and largest ‖e‖ (over the samples with their
    features measured), the RMS of the pixel error (and of the true one, with
    noisy features), and how many samples had lost their features."""
    t = trace["t"]
    lost = int(np.sum(trace["status"] == ServoStatus.FEATURES_LOST))
    if not t.size:
        return {"steady_window": [math.nan, math.nan], "lost_samples": lost}
    rows = t >= t[-1] - window - 1e-9
    e = trace["e_norm"][rows]
    e = e[np.isfinite(e)]

    def rms(name):
        values = trace[name][rows]
        return float(np.sqrt(np.mean(values * values)))

    return {
        "steady_window": [float(t[rows][0]), float(t[-1])],
        "steady_error_mean": float(np.mean(e)) if e.size else math.nan,
        "steady_error_max": float(np.max(e)) if e.size else math.nan,
        "steady_pixel_error_rms": rms("pixel_error_rms"),
        **({"steady_true_pixel_error_rms": rms("true_pixel_error_rms")}
           if "true_pixel_error_rms" in trace.columns else {}),
        "lost_samples": lost,
    }
