"""The batched free-camera engine: N scenarios of diagrams/free_camera.py that
share all but their start (X_CO_initial, X_WC_initial) and gain, advanced together
on the same layer-2 functions as the Drake loop.

- ``simulate_traces(scenarios)``: one RunResult a scenario, its trace the Drake
  loop's (``free_camera.simulate``), row for row;
- ``simulate_summaries(scenarios, workers=1)``: one dict a scenario with only the
  campaign fields (SUMMARY_KEYS), faster.
"""

from drake_vs.batch.records import SUMMARY_KEYS
from drake_vs.batch.run import simulate_summaries, simulate_traces
from drake_vs.batch.setup import BATCH_SCHEMES, BatchSetup, resolve_batch

__all__ = ["BATCH_SCHEMES", "BatchSetup", "SUMMARY_KEYS", "resolve_batch",
           "simulate_summaries", "simulate_traces"]
