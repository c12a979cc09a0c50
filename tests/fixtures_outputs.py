"""What every run's output folder holds, checked the same way for every loop."""

import json

from drake_vs.loops import OUTPUT_FILES


def read_run_outputs(run_dir):
    """Checks that ``run_dir`` has every output file, non-empty and listed in the
    summary, and that meshcat.html is a self-contained page; returns the summary."""
    summary = json.loads((run_dir / "summary.json").read_text())
    assert set(OUTPUT_FILES) == {"trace.csv", "summary.json", "plots.png", "meshcat.html"}
    for name in OUTPUT_FILES:
        assert (run_dir / name).stat().st_size > 0
        assert summary["outputs"][name] == str(run_dir / name)
    html = (run_dir / "meshcat.html").read_text()
    assert "<html" in html.lower() and len(html) > 1_000_000  # meshcat.js inlined
    return summary
