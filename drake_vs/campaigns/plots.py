"""A campaign's summaries: the converged fraction against the start parameters
(basin.png: 34.2.4's convergence neighbourhood, measured), the status census
per variant (census.csv, local minima among them, Fig. 34.6), and for fault
campaigns the final pose error per fault level (faults.png, faults.md)."""

import collections
import csv
import math

import numpy as np

__all__ = ["basin_fractions", "census", "write_basin", "write_census",
           "write_fault_report"]

CONVERGED = "converged"
LOCAL_MINIMUM = "local_minimum"
# Runs that never started (the arm could not reach the start, the diagram
# refused it: the target not all in view): not in the basin's denominator.
NOT_STARTED = ("refused", "unreachable")
MARKERS = "osD^vP*X"
# The parameters basin.png plots, with their axis labels.
BASIN_AXES = (("roll_deg", "rotation about the optical axis [deg]"),
              ("distance", "distance (factor or depth)"),
              ("tilt_deg", "tilt off the optical axis [deg]"))
BINS = 10


def _groups(rows, key):
    groups = collections.OrderedDict()
    for row in rows:
        groups.setdefault(key(row), []).append(row)
    return groups


def census(rows):
    """[(variant, fault, {status: count})], in the order the rows give them."""
    groups = _groups(rows, lambda row: (row["variant"], row["fault"]))
    return [(variant, fault, collections.Counter(row["status"] for row in group))
            for (variant, fault), group in groups.items()]


def write_census(rows, path):
    """census.csv: one line per variant and fault level, a column per status."""
    table = census(rows)
    # Converged and local minima (Fig. 34.6) always have a column, even at 0.
    statuses = sorted({status for _, _, counts in table for status in counts}
                      | {CONVERGED, LOCAL_MINIMUM})
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["variant", "fault", "runs"] + statuses)
        for variant, fault, counts in table:
            writer.writerow([variant, fault, sum(counts.values())]
                            + [counts.get(status, 0) for status in statuses])
    return table


def _agg():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _group_name(row):
    return row["variant"] + ("" if row["fault"] == "none" else f" / {row['fault']}")


def basin_fractions(rows, name, bins=BINS):
    """(bin centres, {variant: converged fraction per bin}) of start parameter
    ``name`` over ``bins`` equal bins of its range (NaN: a bin without runs),
    among the runs that started (not those NOT_STARTED)."""
    rows = [row for row in rows if row["status"] not in NOT_STARTED]
    if not rows:
        return np.full(bins, math.nan), {}
    values = np.array([row[name] for row in rows])
    edges = np.linspace(np.nanmin(values), np.nanmax(values), bins + 1)
    fractions = {}
    for group, members in _groups(rows, _group_name).items():
        x = np.array([row[name] for row in members])
        ok = np.array([row["status"] == CONVERGED for row in members])
        index = np.clip(np.digitize(x, edges) - 1, 0, bins - 1)
        fractions[group] = [float(ok[index == b].mean()) if np.any(index == b)
                            else math.nan for b in range(bins)]
    return 0.5 * (edges[:-1] + edges[1:]), fractions


def write_basin(rows, path):
    """basin.png: per start parameter that varies, the converged fraction in
    BINS bins of it, one curve per variant (and fault level). Returns the
    parameters plotted (none: no file)."""
    axes = [(name, label) for name, label in BASIN_AXES
            if len({row[name] for row in rows if not math.isnan(row[name])}) > 1]
    if not axes:
        return []
    plt = _agg()
    figure, panels = plt.subplots(1, len(axes), figsize=(5 * len(axes), 4), squeeze=False)
    for panel, (name, label) in zip(panels[0], axes):
        centres, fractions = basin_fractions(rows, name)
        for i, (group, fraction) in enumerate(fractions.items()):
            panel.plot(centres, fraction, marker=MARKERS[i % len(MARKERS)],
                       linestyle="-" if i < 10 else "--", label=group, alpha=0.8)
        panel.set_xlabel(label)
        panel.set_ylabel("converged fraction")
        panel.set_ylim(-0.05, 1.05)
        panel.grid(True, alpha=0.3)
    panels[0][0].legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return [name for name, _ in axes]


def _stats(values):
    finite = np.array([v for v in values if math.isfinite(v)])
    if not finite.size:
        return math.nan, math.nan, math.nan
    return (float(np.median(finite)), float(np.percentile(finite, 90)),
            float(finite.max()))


def write_fault_report(rows, png_path, md_path):
    """faults.png (box plots of the final error [mm] and [deg] per fault level)
    and faults.md (level, runs, converged, median/p90/max error, crashes, NaN
    twists). Returns the table rows (dicts)."""
    groups = _groups(rows, lambda row: row["fault"])
    table = []
    for level, members in groups.items():
        mm = [1e3 * row["translation_error_m"] for row in members]
        deg = [row["rotation_error_deg"] for row in members]
        table.append({
            "level": level, "runs": len(members),
            "converged": sum(row["status"] == CONVERGED for row in members),
            "mm": _stats(mm), "deg": _stats(deg),
            "crashes": sum(row["status"] == "crashed" for row in members),
            "nan_twists": int(sum(row["nan_twists"] for row in members
                                  if math.isfinite(row["nan_twists"]))),
            "_mm": mm, "_deg": deg})
    lines = ["| level | runs | converged | error mm median / p90 / max | "
             "error deg median / p90 / max | crashes | NaN twists |",
             "|---|---|---|---|---|---|---|"]
    for entry in table:
        mm, deg = ("{:.3g} / {:.3g} / {:.3g}".format(*entry[k]) for k in ("mm", "deg"))
        lines.append(f"| {entry['level']} | {entry['runs']} | {entry['converged']} | "
                     f"{mm} | {deg} | {entry['crashes']} | {entry['nan_twists']} |")
    with open(md_path, "w") as f:
        f.write("# Final pose error per fault level\n\n" + "\n".join(lines) + "\n")
    plt = _agg()
    figure, panels = plt.subplots(1, 2, figsize=(max(8, 1.2 * len(table) * 2), 4))
    for panel, key, unit in zip(panels, ("_mm", "_deg"), ("mm", "deg")):
        data = [[v for v in entry[key] if math.isfinite(v)] or [math.nan]
                for entry in table]
        panel.boxplot(data)
        panel.set_xticks(range(1, len(table) + 1),
                         [entry["level"] for entry in table], rotation=45, ha="right")
        panel.set_ylabel(f"final pose error [{unit}]")
        panel.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(png_path, dpi=100)
    plt.close(figure)
    return [{k: v for k, v in entry.items() if not k.startswith("_")} for entry in table]
