"""Campaigns over many runs (34.2.4: how large is the convergence neighbourhood,
how often a local minimum): start poses drawn or on a grid, variants and fault
levels, run serially, in spawned processes or on dask, one row per run.
``drake-vs sweep CAMPAIGN.yaml --out DIR``."""

from drake_vs.campaigns.config import Campaign, load_campaign
from drake_vs.campaigns.progress import Progress
from drake_vs.campaigns.rows import COLUMNS, read_rows
from drake_vs.campaigns.sweep import sweep

__all__ = ["COLUMNS", "Campaign", "Progress", "load_campaign", "read_rows", "sweep"]
