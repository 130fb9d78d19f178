#!/usr/bin/python3
"""Figures of a Monte-Carlo docking campaign from the report's merged results.

usage: plot_campaign.py MERGED.jsonl CAMPAIGN_DIR OUTPUT_DIR

Writes OUTPUT_DIR/<name>_starts.png (the harbour and every start, coloured by outcome),
_time_to_dock.png, _clearance.png (histograms) and _solve_time.png (solve time against run),
and prints their paths. The harbour is drawn from the first run's scenario file.
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plot_docking import draw_harbour, hull_and_limits, outline, save  # noqa: E402

OUTCOMES = [  # (label, colour, test)
    ("docked and settled", "tab:green", lambda r: r.get("success", False)),
    ("held (berth out of reach)", "tab:orange", lambda r: not r.get("success") and r.get("held", False)),
    # A run that docked and settled but let S_b (or the hull) out is a failure of its own kind,
    # not one that failed to settle.
    ("S_b or the hull out", "tab:purple",
     lambda r: not r.get("success") and not r.get("held")
     and min(r.get("boundary_clearance_m", 0.0), r.get("hull_clearance_m", 0.0)) < 0.0),
    ("docked, not settled", "tab:olive", lambda r: not r.get("success") and not r.get("held") and r.get("docked", False)),
    ("not docked", "tab:red", lambda r: not r.get("success") and not r.get("held") and not r.get("docked", False)),
]


def outcome(run):
    for label, colour, test in OUTCOMES:
        if test(run):
            return label, colour
    return OUTCOMES[-1][0], OUTCOMES[-1][1]


def starts_figure(name, scenario, runs, path):
    fig, ax = plt.subplots(figsize=(8, 7))
    draw_harbour(ax, scenario)
    hull, scale, _ = hull_and_limits(scenario)
    seen = set()
    for run in runs:
        inputs = run.get("inputs") or {}
        if "x_m" not in inputs:
            continue
        label, colour = outcome(run)
        ex, ey = outline(hull, scale, inputs["x_m"], inputs["y_m"], math.radians(inputs["heading_deg"]))
        ax.plot(ex, ey, "-", color=colour, lw=0.6, alpha=0.6)
        ax.plot(inputs["y_m"], inputs["x_m"], "o", ms=2.5, color=colour, label=None if label in seen else label)
        seen.add(label)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{name}: {len(runs)} starts (safety boundary at each), by outcome")
    save(fig, path)


def histogram(values, xlabel, title, path, marker=None, marker_label="region boundary"):
    fig, ax = plt.subplots(figsize=(7, 4))
    if values:
        ax.hist(values, bins=min(40, max(5, len(values) // 5)), color="tab:blue", alpha=0.8)
    if marker is not None:
        ax.axvline(marker, color="tab:red", ls="--", lw=1.2, label=marker_label)
        ax.legend(fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("runs")
    ax.set_title(title)
    save(fig, path)


def solve_time_figure(name, runs, sample_period, path):
    fig, ax = plt.subplots(figsize=(8, 4))
    done = [r for r in runs if "solve_time_median_s" in r]
    index = [r["run"] for r in done]
    for key, label, style in [("solve_time_max_s", "max", "v"), ("solve_time_p95_s", "p95", "^"),
                              ("solve_time_median_s", "median", "o")]:
        ax.semilogy(index, [max(r[key], 1e-5) for r in done], style, ms=3, label=label)
    ax.axhline(sample_period, color="tab:red", ls="--", lw=1.2, label="sample period (budget)")
    ax.set_xlabel("run")
    ax.set_ylabel("solve time per step [s]")
    ax.set_title(f"{name}: solve time per run")
    ax.legend(fontsize=8)
    save(fig, path)


def main(argv):
    if len(argv) != 4:
        raise SystemExit(__doc__)
    merged, folder, out = argv[1], argv[2], argv[3]
    with open(merged) as f:
        runs = [json.loads(line) for line in f if line.strip()]
    with open(os.path.join(folder, "campaign.json")) as f:
        campaign = json.load(f)
    name = campaign.get("name", "campaign")
    scenario_file = next((r["scenario"] for r in runs if r.get("scenario")), None)
    with open(os.path.join(folder, scenario_file)) as f:
        scenario = json.load(f)
    sample_period = scenario.get("closed_loop", {}).get("sample_period_s", 1.0)
    os.makedirs(out, exist_ok=True)
    paths = {k: os.path.join(out, f"{name}_{k}.png") for k in ["starts", "time_to_dock", "clearance", "solve_time"]}
    starts_figure(name, scenario, runs, paths["starts"])
    docked = [r["time_to_dock_s"] for r in runs if r.get("docked") and r.get("time_to_dock_s") is not None]
    histogram(docked, "time to dock [s]", f"{name}: time to dock ({len(docked)} of {len(runs)} docked)",
              paths["time_to_dock"])
    clearance = [r["hull_clearance_m"] for r in runs if "hull_clearance_m" in r]
    # Regions other than the given one are drawn from the land, and the clearance is measured to it
    # (closed_loop.cpp: from_land).
    from_land = scenario.get("regions", {}).get("source", "given") != "given"
    boundary = "the land" if from_land else "the region's boundary"
    histogram(clearance, f"smallest distance of the hull $S_v$ to {boundary} [m]",
              f"{name}: clearance of the hull over each run", paths["clearance"], marker=0.0,
              marker_label="land" if from_land else "region boundary")
    solve_time_figure(name, runs, sample_period, paths["solve_time"])
    for path in paths.values():
        print(path)


if __name__ == "__main__":
    main(sys.argv)
