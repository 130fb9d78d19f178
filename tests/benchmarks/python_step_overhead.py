"""The cost of Python around Controller.step: each step's wall time seen from Python against the
C++ controller's own measure of the same step (ControllerOutput.feedback_latency_s: measurement
to command, the whole solve included with solve-at-measurement), in one run.

    PYTHONPATH=build/python /usr/bin/python3 tests/benchmarks/python_step_overhead.py [SCENARIO.json]
"""
import os
import statistics
import sys
import time

import dockmpc

here = os.path.dirname(os.path.abspath(__file__))
path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "data", "reference.json")
scenario = dockmpc.load_scenario(path)
controller = dockmpc.Controller(scenario)
plant = dockmpc.PlantSimulator(scenario)
plant.reset(scenario.initial_state)
overheads, cpp = [], []
for _ in range(int(scenario.time_limit_s / scenario.sample_period_s)):
    measurement = plant.measure()
    start = time.perf_counter()
    output = controller.step(plant.time, measurement)
    wall = time.perf_counter() - start
    cpp.append(output.feedback_latency_s)
    overheads.append(wall - output.feedback_latency_s)
    now = plant.time
    plant.advance(output.command, (now + scenario.sample_period_s) - now)
print(f"{scenario.name}: {len(cpp)} steps; C++ step median {1e3 * statistics.median(cpp):.3f} ms; "
      f"Python's overhead median {1e6 * statistics.median(overheads):.1f} us, "
      f"p95 {1e6 * sorted(overheads)[int(0.95 * len(overheads))]:.1f} us, "
      f"max {1e6 * max(overheads):.1f} us")
