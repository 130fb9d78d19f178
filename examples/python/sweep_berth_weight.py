"""Tunes one weight from Python: the reference docking at several berth weights, and the time to
dock and the final error against it.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sweep_berth_weight.py [OUTPUT_FOLDER] [WEIGHTS...]
"""
import os
import sys

import matplotlib.pyplot as plt

import dockmpc

here = os.path.dirname(os.path.abspath(__file__))
reference = os.path.join(here, "..", "..", "data", "reference.json")
folder = sys.argv[1] if len(sys.argv) > 1 else "."
weights = [float(w) for w in sys.argv[2:]] or [0.0, 1.0, 3.0, 10.0, 30.0]
times, errors = [], []
for weight in weights:
    scenario = dockmpc.load_scenario(reference, {"weights": {"berth_weight": weight}})
    _, summary = dockmpc.run_closed_loop(scenario)
    times.append(summary["time_to_dock_s"])
    errors.append(summary["final_position_error_m"])
    print(f"berth_weight {weight:6.1f}: docked {summary['docked']}, at {summary['time_to_dock_s']:.1f} s, "
          f"final error {summary['final_position_error_m']:.3f} m")

figure, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
left.plot(weights, times, "o-")
left.set(xlabel="berth_weight", ylabel="time to dock [s]", title="reference case")
right.plot(weights, errors, "o-")
right.set(xlabel="berth_weight", ylabel="final position error [m]", title="reference case")
figure.tight_layout()
path = os.path.join(folder, "berth_weight_sweep.png")
figure.savefig(path, dpi=100)
print(f"figure {path}")
