"""What a run reports: its summary fields (summary.json), from its trace and
status, and a simulated scenario's result."""

import dataclasses

import numpy as np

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
    }
