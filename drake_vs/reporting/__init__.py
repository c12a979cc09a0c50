"""Run outputs: the trace table, the summary and the plots."""

from drake_vs.reporting.trace import Trace, write_summary
