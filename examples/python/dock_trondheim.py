"""Docks at Trondheim from Python and plots the track, the thrust and the solve times.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/dock_trondheim.py [OUTPUT_FOLDER]
"""
import os
import sys

import matplotlib.pyplot as plt
import numpy as np

import dockmpc

here = os.path.dirname(os.path.abspath(__file__))
scenario = dockmpc.load_scenario(os.path.join(here, "..", "..", "data", "trondheim.json"))
log, summary = dockmpc.run_closed_loop(scenario)
verdict = "docked" if summary["docked"] else "not docked"
print(f"{scenario.name}: {verdict} at {summary['time_to_dock_s']:.1f} s, final error "
      f"{summary['final_position_error_m']:.3f} m, {summary['fallbacks']} fallbacks, "
      f"solve median {1e3 * summary['solve_time_median_s']:.1f} ms")

figure, (track, thrust, timing) = plt.subplots(1, 3, figsize=(15, 4.5))
north, east = log["state"][:, 0], log["state"][:, 1]
track.plot(east, north)
track.plot(east[-1], north[-1], "o")
track.set(xlabel="east [m]", ylabel="north [m]", title="track", aspect="equal")
for i in range(log["forces"].shape[1]):
    thrust.plot(log["time"], log["forces"][:, i] / 1e3, label=f"thruster {i + 1}")
thrust.set(xlabel="time [s]", ylabel="force [kN]", title="thrust")
thrust.legend()
timing.semilogy(log["time"], np.maximum(log["solve_time_s"], 1e-5))
timing.set(xlabel="time [s]", ylabel="solve time [s]", title="solves")
figure.tight_layout()
folder = sys.argv[1] if len(sys.argv) > 1 else "."
path = os.path.join(folder, "trondheim_python.png")
figure.savefig(path, dpi=100)
print(f"figure {path}")
sys.exit(0 if summary["docked"] else 1)
