#!/usr/bin/env python3
"""How far a cold solve's end moves when its start moves by a rounding error.

For each scenario and backend, solves the open-loop problem from the trivial guess (`dockmpc
solve SCENARIO --json`) once as given and then with the start's x and y moved by a few
nanometres (a deterministic pseudo-random offset per run, about 1e-9 m): a change of the size of
the rounding a reordered sum makes. Prints, per scenario and backend, the iterations (as given;
min / median / max over the moved starts), the objective's spread relative to the unmoved
solve's, and how many solves failed or were handed over to Ipopt.

    scripts/cold_solve_spread.py [--build DIR | --cli PATH] [--runs R] [--scenarios a,b,...]
                                 [--backends riccati,ipopt] [--set KEY=JSON ...] [--json]

A scenario name X is data/X.json; "reference_soft" is the reference case with soft spatial
constraints (transcription.spatial_slack_penalty 1e7, the controller's default penalty);
"run85_planned" is tests/data/reference_calm_run85.json planned as the controller plans it (its
default back-off, 0.25 m, and penalty), the start of `MotionMargin.ThePlanKeepsItsBackOffBetweenTheNodes`;
a name ending in "_path" is that case with the path margin (transcription.path_margin) on.
--set puts a value into every scenario by its dotted path (e.g. --set solver.riccati.adaptive_barrier=false).
Where the scenario has a given region, the table also gives the least of the plans' S_b
clearance at the nodes and on their polynomials sampled at 50 points per interval (`dockmpc
solve --json`: plan_clearance_nodes_m, plan_clearance_dense_m) and how many plans put S_b outside
between the nodes.
"""

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile

SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def scenario_text(name):
    if name.endswith("_path"):
        scenario = scenario_text(name[:-len("_path")])
        scenario["transcription"]["path_margin"] = True
        return scenario
    if name == "run85_planned":
        path = os.path.join(SOURCE, "tests", "data", "reference_calm_run85.json")
    else:
        path = os.path.join(SOURCE, "data", ("reference" if name == "reference_soft" else name) + ".json")
    with open(path) as f:
        scenario = json.load(f)
    if name in ("reference_soft", "run85_planned"):
        scenario.setdefault("transcription", {})["spatial_slack_penalty"] = 1e7
    if name == "run85_planned":
        scenario["transcription"]["spatial_backoff_m"] = 0.25
    return scenario


def solve(cli, scenario, directory):
    path = os.path.join(directory, "scenario.json")
    with open(path, "w") as f:
        json.dump(scenario, f, indent=1)
    done = subprocess.run([cli, "solve", path, "--json"], capture_output=True, text=True)
    if done.returncode not in (0, 1) or not done.stdout.strip().startswith("{"):
        sys.exit("cold_solve_spread.py: %s solve failed (exit %d):\n%s" % (cli, done.returncode, done.stderr[-2000:]))
    return json.loads(done.stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", default=os.path.join(SOURCE, "build"))
    parser.add_argument("--cli")
    parser.add_argument("--runs", type=int, default=12, help="solves per scenario and backend, the unmoved one included")
    parser.add_argument("--scenarios", default="reference,reference_soft,trondheim,lundevagen")
    parser.add_argument("--backends", default="riccati,ipopt")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=JSON",
                        help="a scenario field by its dotted path, set in every scenario (repeatable)")
    parser.add_argument("--json", action="store_true", help="every solve's figures as JSON instead of the table")
    args = parser.parse_args()
    cli = args.cli or os.path.join(args.build, "dockmpc")
    if not os.access(cli, os.X_OK):
        sys.exit("cold_solve_spread.py: %s: no such program (build the project first)" % cli)
    records = []
    print("| scenario | backend | iterations as given | moved: min / median / max | objective spread (relative) | failed | handed over | S_b clearance, least: nodes / dense [m] | plans with S_b outside between the nodes |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as directory:
        for name in args.scenarios.split(","):
            for backend in args.backends.split(","):
                scenario = scenario_text(name)
                for setting in args.set:
                    key, _, value = setting.partition("=")
                    place = scenario
                    for part in key.split(".")[:-1]:
                        place = place.setdefault(part, {})
                    try:
                        place[key.split(".")[-1]] = json.loads(value)
                    except json.JSONDecodeError as error:
                        sys.exit("cold_solve_spread.py: --set %s: the value is not JSON (%s)" % (setting, error))
                scenario.setdefault("solver", {})["backend"] = backend
                pose = scenario["start"]["pose"]
                x, y = pose["x"], pose["y"]
                noise = random.Random(1)
                runs = []
                for run in range(args.runs):
                    pose["x"] = x + (noise.gauss(0.0, 1e-9) if run > 0 else 0.0)
                    pose["y"] = y + (noise.gauss(0.0, 1e-9) if run > 0 else 0.0)
                    result = solve(cli, scenario, directory)
                    runs.append(result)
                    records.append({"scenario": name, "backend": backend, "run": run, "x": pose["x"], "y": pose["y"],
                                    "status": result["status"], "iterations": result["iterations"],
                                    "objective": result["objective"], "handed_over": result.get("handed_over", False),
                                    "plan_clearance_nodes_m": result.get("plan_clearance_nodes_m"),
                                    "plan_clearance_dense_m": result.get("plan_clearance_dense_m")})
                given = runs[0]
                moved = runs[1:]
                solved = [r for r in runs if r["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")]
                objectives = [r["objective"] for r in solved]
                spread = (max(objectives) - min(objectives)) / abs(given["objective"]) if objectives else float("nan")
                iterations = [r["iterations"] for r in moved]
                judged = [r for r in solved if "plan_clearance_dense_m" in r]
                if judged:
                    clearance = "%.3f / %.3f" % (min(r["plan_clearance_nodes_m"] for r in judged),
                                                 min(r["plan_clearance_dense_m"] for r in judged))
                    outside = str(sum(1 for r in judged if r["plan_clearance_dense_m"] < 0.0))
                else:
                    clearance = outside = "-"
                print("| %s | %s | %d | %s | %.1e | %d | %d | %s | %s |" % (
                    name, backend, given["iterations"],
                    "%d / %g / %d" % (min(iterations), statistics.median(iterations), max(iterations)) if iterations else "-",
                    spread, len(runs) - len(solved), sum(1 for r in runs if r.get("handed_over")), clearance, outside))
                sys.stdout.flush()
    if args.json:
        print(json.dumps(records, indent=1))


if __name__ == "__main__":
    main()
