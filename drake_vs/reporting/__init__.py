"""Run outputs: the trace table, the summary and the plots."""

from drake_vs.reporting.plots import plot_servo_run
from drake_vs.reporting.trace import Trace, write_summary

__all__ = [
    "Trace",
    "plot_servo_run",
    "write_summary",
]
