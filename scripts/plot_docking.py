#!/usr/bin/python3
"""Figures of a closed-loop docking run (the paper's figs. 4-11) from its scenario and log.

usage: plot_docking.py SCENARIO.json LOG.csv OUTPUT_DIR [--no-gif] [--regions REGIONS.json]

Writes OUTPUT_DIR/<name>_map.png (harbour, region, path, hull outlines), _pose_velocity.png,
_forces.png, _azimuths.png, _solver.png and _docking.gif. With REGIONS.json (written by
`dockmpc dock` when the regions come from the land) the map draws the corridor's regions and
path, or the sensed regions along the way, and each GIF frame the region the vessel is in.
Uses Debian's python3-matplotlib.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import animation  # noqa: E402

G = 9.8
NORTHERN_CLIPPER_MASS = 6000e3


def mark_faults(fig, scenario):
    """A vertical line at each thruster fault on every time axis of the figure."""
    for ax in fig.axes:
        for i, fault in enumerate(scenario.get("faults", [])):
            ax.axvline(fault["at_s"], color="tab:purple", ls=":", lw=1.2,
                       label=f"{fault['thruster']} {fault.get('mode', 'lost')}" if ax is fig.axes[0] else None)
    if scenario.get("faults"):
        fig.axes[0].legend(fontsize=8)


def save(fig, path, title=None):
    """Titles, lays out, writes (120 dpi) and closes a figure."""
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120, bbox_inches="tight")  # the map's legend lies outside its axes
    plt.close(fig)


TEXT_COLUMNS = ("status", "recovery")  # the log's words; every other column is a number


def load_log(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: the log has no rows")
    columns = {key: [] for key in rows[0]}
    for row in rows:
        for key, value in row.items():
            columns[key].append(value if key in TEXT_COLUMNS else float(value))
    return columns


def hull_and_limits(scenario):
    vessel = scenario.get("vessel", {})
    hull = vessel.get("hull", [[-38.1, -9.0], [-38.1, 9.0], [28.0, 9.0], [38.1, 0.0], [28.0, -9.0]])
    scale = vessel.get("safety_scale", 1.1)
    weight = NORTHERN_CLIPPER_MASS * G
    thrusters = vessel.get("thrusters") or [
        {"kind": "azimuth", "min_force": 0, "max_force": weight / 30, "min_angle_deg": -170, "max_angle_deg": 170},
        {"kind": "azimuth", "min_force": 0, "max_force": weight / 30, "min_angle_deg": -170, "max_angle_deg": 170},
        {"kind": "tunnel", "min_force": -weight / 60, "max_force": weight / 60},
    ]
    return hull, scale, thrusters


def outline(hull, scale, x, y, psi):
    # NED (x north, y east) drawn with east to the right and north up.
    c, s = math.cos(psi), math.sin(psi)
    points = [(x + scale * (c * px - s * py), y + scale * (s * px + c * py)) for px, py in hull]
    points.append(points[0])
    return [p[1] for p in points], [p[0] for p in points]


def closed(polygon):
    return [p[1] for p in polygon] + [polygon[0][1]], [p[0] for p in polygon] + [polygon[0][0]]


def draw_regions(ax, regions):
    """The corridor's regions and coarse path, or a few of the sensed regions along the way."""
    corridor = regions.get("corridor")
    if corridor:
        colours = plt.cm.tab10.colors
        for i, region in enumerate(corridor["regions"]):
            ex, ey = closed(region)
            ax.fill(ex, ey, color=colours[i % 10], alpha=0.08)
            ax.plot(ex, ey, "-", color=colours[i % 10], lw=1.0, label=f"corridor region {i}")
        path = corridor["path"]
        ax.plot([p[1] for p in path], [p[0] for p in path], "--", color="0.4", lw=0.8, label="coarse path")
        route = regions.get("route")
        if route:
            ax.plot([p[1] for p in route], [p[0] for p in route], "-", color="tab:purple", lw=1.6, alpha=0.7,
                    label="route")
        return
    samples = [s for s in regions.get("samples", []) if s["region"]]
    for j, sample in enumerate(samples[:: max(1, len(samples) // 6)]):
        ex, ey = closed(sample["region"])
        ax.plot(ex, ey, "-", color="tab:blue", lw=0.8, alpha=0.6,
                label="sensed region (every %d s)" % max(1, len(samples) // 6) if j == 0 else None)


def draw_harbour(ax, scenario, regions=None):
    for land in scenario.get("land", []):
        poly = land["polygon"] + [land["polygon"][0]]
        ax.fill([p[1] for p in poly], [p[0] for p in poly], color="#d9c9a3", edgecolor="#7a6a4a", lw=0.8,
                label="land and quays (approximate)" if land is scenario["land"][0] else None)
    if regions:
        draw_regions(ax, regions)
    elif "region" in scenario:
        ex, ey = closed(scenario["region"])
        ax.plot(ex, ey, ":", color="tab:blue", lw=1.5, label="operating region $S_s$")
    dock = scenario["dock"]["pose"]
    hull, scale, _ = hull_and_limits(scenario)
    ex, ey = outline(hull, scale, dock["x"], dock["y"], math.radians(dock["heading_deg"]))
    ax.plot(ex, ey, "--", color="tab:green", lw=1.2, label="dock pose")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")


def frame_limits(ax, scenario, log, regions):
    """Land-only scenarios have no region to frame the view: the whole harbour the corridor's
    regions cover (they end at land) and the whole way (the path flown, the coarse path and the
    route, start and berth) with a margin, so that a run that stopped short still shows where it
    should have gone and what water it had."""
    way = []
    if regions.get("corridor"):
        way += regions["corridor"]["path"]
        for region in regions["corridor"]["regions"]:
            way += region
    way += regions.get("route", [])
    xs = log["x"] + [scenario["dock"]["pose"]["x"]] + [p[0] for p in way]
    ys = log["y"] + [scenario["dock"]["pose"]["y"]] + [p[1] for p in way]
    margin = 0.08 * max(max(xs) - min(xs), max(ys) - min(ys), 100.0)
    # A single narrow region (a slip's) would frame the slip alone: at least 0.6 of the longer side
    # across, so the water around it shows too.
    least = 0.6 * max(max(xs) - min(xs), max(ys) - min(ys))
    def widened(low, high):
        grow = max(0.0, least - (high - low)) / 2
        return low - grow - margin, high + grow + margin
    ax.set_xlim(*widened(min(ys), max(ys)))
    ax.set_ylim(*widened(min(xs), max(xs)))


def route_point(route, arc):
    """The point `arc` metres along the drawn route (a polyline)."""
    walked = 0.0
    for a, b in zip(route, route[1:]):
        span = math.hypot(b[0] - a[0], b[1] - a[1])
        if span > 0 and walked + span >= arc:
            t = (arc - walked) / span
            return a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
        walked += span
    return route[-1][0], route[-1][1]


def draw_progress(ax, log, regions):
    """Every minute, the vessel's progress along the route: a dot on the route joined to the vessel."""
    route = (regions or {}).get("route")
    if not route:
        return
    samples = {round(s["time"], 6): s for s in regions.get("samples", [])}
    first = True
    for i, t in enumerate(log["t"]):
        sample = samples.get(round(t, 6))
        if sample is None or sample.get("progress", -1) < 0 or i % 60:
            continue
        px, py = route_point(route, sample["progress"])
        ax.plot([py, log["y"][i]], [px, log["x"][i]], "-", color="tab:purple", lw=0.6)
        ax.plot(py, px, "o", color="tab:purple", ms=3, label="progress along the route (every 60 s)" if first else None)
        first = False


def map_figure(scenario, log, path, regions=None):
    fig, ax = plt.subplots(figsize=(10.5, 7))
    draw_harbour(ax, scenario, regions)
    if regions:
        frame_limits(ax, scenario, log, regions)
    ax.plot(log["y"], log["x"], "-", color="tab:red", lw=1.2, label="path")
    draw_progress(ax, log, regions)
    hull, scale, _ = hull_and_limits(scenario)
    step = max(1, len(log["t"]) // 14)
    for i in list(range(0, len(log["t"]), step)) + [len(log["t"]) - 1]:
        ex, ey = outline(hull, scale, log["x"][i], log["y"][i], log["psi"][i])
        ax.plot(ex, ey, "-", color="k", lw=0.7, alpha=0.8)
    ax.plot([], [], "-", color="k", lw=0.7, label="safety boundary $S_b$ along the path")
    ax.set_title(f"{scenario.get('name', '')}: docking (layout approximate)")
    # Outside the axes: a legend over the harbour hides the path.
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, borderaxespad=0.0)
    save(fig, path)


def pose_velocity_figure(scenario, log, path):
    dock = scenario["dock"]["pose"]
    t = log["t"]
    heading_error = [math.degrees(math.remainder(p - math.radians(dock["heading_deg"]), 2 * math.pi)) for p in log["psi"]]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(t, [x - dock["x"] for x in log["x"]], label="$x - x_d$ [m]")
    axes[0].plot(t, [y - dock["y"] for y in log["y"]], label="$y - y_d$ [m]")
    axes[0].plot(t, heading_error, label=r"$\psi - \psi_d$ [deg]")
    axes[0].set_ylabel("pose error")
    axes[0].legend(fontsize=8)
    axes[0].grid(alpha=0.3)
    axes[1].plot(t, log["u"], label="u [m/s]")
    axes[1].plot(t, log["v"], label="v [m/s]")
    axes[1].plot(t, [math.degrees(r) for r in log["r"]], label="r [deg/s]")
    axes[1].set_ylabel("velocity")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(fontsize=8)
    axes[1].grid(alpha=0.3)
    mark_faults(fig, scenario)
    save(fig, path, f"{scenario.get('name', '')}: pose error and velocity")


def forces_figure(scenario, log, path):
    _, _, thrusters = hull_and_limits(scenario)
    fig, axes = plt.subplots(len(thrusters), 1, figsize=(8, 2.2 * len(thrusters)), sharex=True)
    for i, thruster in enumerate(thrusters):
        ax = axes[i]
        ax.step(log["t"], [f / 1e3 for f in log[f"f{i + 1}"]], where="post", label=f"$f_{i + 1}$")
        for limit in (thruster["min_force"], thruster["max_force"]):
            ax.axhline(limit / 1e3, color="red", lw=1.0)
        ax.set_ylabel(f"$f_{i + 1}$ [kN]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    mark_faults(fig, scenario)
    save(fig, path, f"{scenario.get('name', '')}: thruster forces (limits in red)")


def azimuths_figure(scenario, log, path):
    _, _, thrusters = hull_and_limits(scenario)
    azimuths = [t for t in thrusters if t.get("kind", "azimuth") == "azimuth"]
    fig, axes = plt.subplots(len(azimuths), 1, figsize=(8, 2.6 * len(azimuths)), sharex=True, squeeze=False)
    for a, thruster in enumerate(azimuths):
        ax = axes[a][0]
        ax.plot(log["t"], [math.degrees(x) for x in log[f"alpha{a + 1}"]], label=rf"$\alpha_{a + 1}$")
        for limit in (thruster["min_angle_deg"], thruster["max_angle_deg"]):
            ax.axhline(limit, color="red", lw=1.0)
        ax.set_ylabel(rf"$\alpha_{a + 1}$ [deg]")
        ax.grid(alpha=0.3)
    axes[-1][0].set_xlabel("time [s]")
    mark_faults(fig, scenario)
    save(fig, path, f"{scenario.get('name', '')}: azimuth angles (limits in red)")


def solver_figure(scenario, log, path):
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    solved = [s in ("solved", "solved_acceptably") for s in log["status"]]
    t = log["t"]
    axes[0].plot(t, [1e3 * s for s in log["solve_time_s"]], ".", ms=3, label="solve time")
    bad = [i for i, ok in enumerate(solved) if not ok]
    if bad:
        axes[0].plot([t[i] for i in bad], [1e3 * log["solve_time_s"][i] for i in bad], "rx", ms=5, label="fallback")
    axes[0].set_ylabel("solve time [ms]")
    axes[0].legend(fontsize=8)
    axes[0].grid(alpha=0.3)
    axes[1].plot(t, log["iterations"], ".", ms=3)
    axes[1].set_ylabel("solver iterations")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(alpha=0.3)
    mark_faults(fig, scenario)
    save(fig, path, f"{scenario.get('name', '')}: solve time and iterations per MPC step")


def disturbance_figure(scenario, log, path):
    """The controller's disturbance estimate b against what current and wind put on the hull."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    t = log["t"]
    for ax, key, label, unit in zip(axes, ("bias_north_n", "bias_east_n", "bias_moment_nm"),
                                    ("north force", "east force", "yaw moment"), ("kN", "kN", "MN m")):
        scale = 1e-3 if unit == "kN" else 1e-6
        ax.plot(t, [scale * v for v in log[key]], "-", lw=1.2, label="estimated")
        ax.plot(t, [scale * v for v in log["true_" + key]], "--", lw=1.2, label="true (current and wind at rest)")
        ax.set_ylabel(f"{label} [{unit}]")
        ax.grid(alpha=0.3)
        # At least +-10 kN (+-1 MN m) shown, so that a zero disturbance reads as zero, not as round-off.
        low, high = ax.get_ylim()
        floor = 10.0 if unit == "kN" else 1.0
        ax.set_ylim(min(low, -floor), max(high, floor))
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    mark_faults(fig, scenario)
    save(fig, path, f"{scenario.get('name', '')}: disturbance estimate")


def gif(scenario, log, path, regions=None):
    fig, ax = plt.subplots(figsize=(6, 5.5))
    drawn = {k: regions[k] for k in ("corridor", "route") if k in regions} if regions and regions.get("corridor") else None
    draw_harbour(ax, scenario, drawn)
    if regions:
        frame_limits(ax, scenario, log, regions)
    by_time = {round(s["time"], 6): s for s in regions["samples"]} if regions else {}
    (current,) = ax.plot([], [], "-", color="magenta", lw=2.2, label="region in use")
    hull, scale, _ = hull_and_limits(scenario)
    (trail,) = ax.plot([], [], "-", color="tab:red", lw=1.0)
    (ship,) = ax.plot([], [], "-", color="k", lw=1.2)
    label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9)
    frames = list(range(0, len(log["t"]), max(1, len(log["t"]) // 80))) + [len(log["t"]) - 1]

    def draw(i):
        trail.set_data(log["y"][: i + 1], log["x"][: i + 1])
        ship.set_data(*outline(hull, scale, log["x"][i], log["y"][i], log["psi"][i]))
        sample = by_time.get(round(log["t"][i], 6))
        if sample and sample["region"]:
            current.set_data(*closed(sample["region"]))
            stage = sample["stage"]
            where = "" if stage < 0 else (f", region {stage // 2}" if stage % 2 == 0 else
                                          f", overlap {stage // 2}-{stage // 2 + 1}")
        else:
            where = ""
        label.set_text(f"t = {log['t'][i]:.0f} s{where}")
        return trail, ship, label, current

    movie = animation.FuncAnimation(fig, draw, frames=frames, blit=True)
    movie.save(path, writer=animation.PillowWriter(fps=10))
    plt.close(fig)


def main(argv):
    argv = list(argv)
    regions = None
    if "--regions" in argv:
        at = argv.index("--regions")
        if at + 1 >= len(argv):
            raise SystemExit(__doc__)
        with open(argv[at + 1]) as f:
            regions = json.load(f)
        del argv[at:at + 2]
    arguments = [a for a in argv[1:] if not a.startswith("--")]
    if len(arguments) != 3:
        raise SystemExit(__doc__)
    scenario_path, log_path, output = arguments
    with open(scenario_path) as f:
        scenario = json.load(f)
    log = load_log(log_path)
    os.makedirs(output, exist_ok=True)
    name = scenario.get("name", "docking")
    written = []
    for suffix, draw in (("map", map_figure), ("pose_velocity", pose_velocity_figure), ("forces", forces_figure),
                         ("azimuths", azimuths_figure), ("solver", solver_figure),
                         ("disturbance", disturbance_figure)):
        path = os.path.join(output, f"{name}_{suffix}.png")
        if draw is map_figure:
            draw(scenario, log, path, regions)
        else:
            draw(scenario, log, path)
        written.append(path)
    if "--no-gif" not in argv:
        path = os.path.join(output, f"{name}_docking.gif")
        gif(scenario, log, path, regions)
        written.append(path)
    for path in written:
        print(path)


if __name__ == "__main__":
    main(sys.argv)
