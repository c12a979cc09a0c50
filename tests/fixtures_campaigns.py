"""Tiny campaigns the campaign tests share (written into a tmp folder)."""

import textwrap

from fixtures_paths import REPO

CAMPAIGNS = REPO / "campaigns"
TIMING = ("wall_s",)

TINY = """\
name: tiny
scenario: free_camera_tutorial.yaml
engine: {engine}
seed: 7
runs: {runs}
chunk_size: {chunk_size}
start: {{roll_deg: [0, 120], tilt_deg: [0, 20], tilt_direction_deg: [0, 360],
         distance: [0.8, 1.5], lateral_m: [0, 0.05], lateral_direction_deg: [0, 360]}}
variants:
  - {{name: current, set: {{scheme.interaction: current, max_steps: {max_steps}}}}}
  - {{name: mean_adaptive, set: {{scheme.interaction: mean, max_steps: {max_steps},
      gain: !Adaptive {{gain_at_zero: 4, gain_at_infinity: 0.4, slope_at_zero: 30}}}}}}
"""


def write_tiny(folder, *, engine="diagram", runs=4, chunk_size=2, name="tiny.yaml",
               max_steps=120):
    path = folder / name
    path.write_text(textwrap.dedent(TINY.format(engine=engine, runs=runs,
                                                chunk_size=chunk_size,
                                                max_steps=max_steps)))
    return path


def without_timing(rows):
    return [{k: v for k, v in row.items() if k not in TIMING} for row in rows]


def csv_without_timing(path):
    """rows.csv's cells as text (the exact doubles), less the timing columns."""
    import csv

    with open(path, newline="") as f:
        lines = list(csv.reader(f))
    keep = [i for i, name in enumerate(lines[0]) if name not in TIMING]
    return [[line[i] for i in keep] for line in lines]
