#!/usr/bin/env python3
"""The speed tables of docs/benchmarks.md in one run, both backends side by side.

Runs the Google Benchmark binary (cold solves at N = 15, 30, 60, 120, the warm step, the
sensitivity, the advanced step's feedback) and the CLI's closed loops (reference, Trondheim,
Lundevagen, each with the Riccati and the Ipopt backend converged and with the Riccati backend's
real-time iterations), one after the other, and prints the
tables as Markdown with the machine they ran on. Ratios are taken within this run only.

    scripts/benchmarks.py [--build DIR | --cli PATH --benchmarks PATH] [--repetitions R] [--out FILE] [--smoke]

--smoke runs every table once, small (N = 15 only, one repetition, closed loops cut to 15 s),
so that CI knows the command builds and runs; its figures are not benchmarks, and nothing is
asserted of them. Fails (exit 1) when a benchmark or a docking fails to run.
"""

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile

SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BACKENDS = {"0": "riccati", "1": "ipopt"}
SCENARIOS = ["reference", "trondheim", "lundevagen"]


def machine():
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    commit = subprocess.run(["git", "-C", SOURCE, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return "%s, %d cores, %s; commit %s; %s" % (model, os.cpu_count() or 0, platform.platform(),
                                               commit.stdout.strip() or "unknown",
                                               datetime.datetime.now().strftime("%Y-%m-%d %H:%M"))


def run_google_benchmark(binary, repetitions, smoke):
    if not os.access(binary, os.X_OK):
        sys.exit("benchmarks.py: %s: no such program (build the project with its tests first)" % binary)
    if smoke:
        name_filter = "ColdSolveReference/[01]/15/|WarmStep|SensitivityReference|AdvancedStep"
    else:
        name_filter = "ColdSolveReference|WarmStep|SensitivityReference|AdvancedStep"
    command = [binary, "--benchmark_format=json", "--benchmark_filter=" + name_filter,
               "--benchmark_repetitions=%d" % repetitions]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("benchmarks.py: %s failed (exit %d):\n%s" % (binary, done.returncode, done.stderr[-2000:]))
    runs = json.loads(done.stdout)["benchmarks"]
    errors = [r["name"] + ": " + r.get("error_message", "") for r in runs if r.get("error_occurred")]
    if errors:
        sys.exit("benchmarks.py: benchmarks failed: " + "; ".join(errors))
    # The median of the repetitions of each benchmark, every field (time and counters).
    by_name = {}
    for r in runs:
        if r.get("run_type", "iteration") != "iteration":
            continue
        by_name.setdefault(r["run_name"] if "run_name" in r else r["name"], []).append(r)
    medians = {}
    for name, reps in by_name.items():
        fields = {}
        for key, value in reps[0].items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                fields[key] = statistics.median(rep[key] for rep in reps)
        fields["time_unit"] = reps[0].get("time_unit", "ns")
        fields["label"] = reps[0].get("label", "")
        medians[name] = fields
    return medians


def milliseconds(fields):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[fields["time_unit"]]
    return fields["real_time"] * scale


def cold_table(medians):
    rows, per_iteration = [], {}
    cold = [n for n in medians if n.startswith("BM_ColdSolveReference/")]
    for name in sorted(cold, key=lambda n: (int(n.split("/")[2]), n.split("/")[1])):
        _, backend, intervals = name.split("/")[:3]
        fields = medians[name]
        per_iteration[(backend, intervals)] = fields["ms_per_iteration"]
        rows.append((BACKENDS[backend], intervals, milliseconds(fields), fields["iterations"],
                     fields["ms_per_iteration"], fields.get("handed_over", 0)))
    lines = ["| backend | N | time [ms] | iterations | ms / iteration | Ipopt / Riccati per iteration | handed over |",
             "|---|---|---|---|---|---|---|"]
    for backend, intervals, time, iterations, ms, handed in rows:
        ratio = ""
        if backend == "riccati" and ("1", intervals) in per_iteration and ms > 0:
            ratio = "%.1fx" % (per_iteration[("1", intervals)] / ms)
        lines.append("| %s | %s | %.1f | %d | %.3f | %s | %s |" % (backend, intervals, time, iterations, ms, ratio,
                                                                    "yes" if handed else "no"))
    # The same case with the path margin and the fault envelope (Trondheim's configuration).
    for name in (n for n in medians if n.startswith("BM_ColdSolveReferencePathEnvelope")):
        fields = medians[name]
        lines.append("| riccati, path margin + fault envelope | 30 | %.1f | %d | %.3f | | |" %
                     (milliseconds(fields), fields["iterations"], fields["ms_per_iteration"]))
    return lines


def small_table(medians):
    lines = ["| benchmark | backend | time [ms] | figures |", "|---|---|---|---|"]
    for name in sorted(medians):
        if name.startswith("BM_ColdSolveReference"):
            continue
        fields = medians[name]
        backend = fields["label"] or "riccati"  # each benchmark labels its backend; the feedback's is the default
        # "iterations" is the solver's only where the benchmark counts it (the warm step);
        # elsewhere it is Google Benchmark's own repetition count.
        keys = ("iterations",) if name.startswith("BM_WarmStep") else ("factor_ms", "solve_ms", "corrected_share")
        extra = ", ".join("%s %.4g" % (k, fields[k]) for k in keys if k in fields)
        lines.append("| %s | %s | %.4f | %s |" % (name.split("/")[0][3:], backend, milliseconds(fields), extra))
    return lines


# The closed-loop rows: each backend converged, and the Riccati backend's real-time iterations
# (two Newton steps per sample, or one, as the advanced step's preparation, docs/formulation.md).
VARIANTS = [("riccati", "riccati", {}), ("ipopt", "ipopt", {}),
            ("riccati, real-time iterations 2, advanced step", "riccati",
             {"real_time_iterations": 2, "feedback": "advanced_step"}),
            ("riccati, real-time iterations 1, advanced step", "riccati",
             {"real_time_iterations": 1, "feedback": "advanced_step"})]


def closed_loops(cli, smoke, folder):
    if not os.access(cli, os.X_OK):
        sys.exit("benchmarks.py: %s: no such program (build the project first)" % cli)
    lines = ["| scenario | backend | time to dock [s] | solve median / p95 / max [ms] | iterations median / max | fallbacks | steps | feedback latency median [ms] | clearance [m] |",
             "|---|---|---|---|---|---|---|---|---|"]
    medians = {}
    for scenario in SCENARIOS:
        with open(os.path.join(SOURCE, "data", scenario + ".json")) as f:
            base = json.load(f)
        for number, (label, backend, closed_loop) in enumerate(VARIANTS):
            case = json.loads(json.dumps(base))
            case.setdefault("solver", {})["backend"] = backend
            case.setdefault("closed_loop", {}).update(closed_loop)
            if smoke:
                case["closed_loop"]["time_limit_s"] = 15
            path = os.path.join(folder, "%s_%d.json" % (scenario, number))
            with open(path, "w") as f:
                json.dump(case, f)
            done = subprocess.run([cli, "dock", path, "--json"], capture_output=True, text=True)
            if done.returncode not in (0, 1):  # 1: ran, but did not dock (a smoke run is cut short)
                sys.exit("benchmarks.py: dockmpc dock %s failed (exit %d):\n%s" % (path, done.returncode, done.stderr[-2000:]))
            s = json.loads(done.stdout)
            medians[(scenario, label)] = s["solve_time_median_s"]
            docked = "%.1f" % s["time_to_dock_s"] if s.get("time_to_dock_s") is not None else "not docked"
            lines.append("| %s | %s | %s | %.1f / %.1f / %.0f | %g / %d | %d | %d | %.3f | %.2f |" % (
                scenario, label, docked, 1e3 * s["solve_time_median_s"], 1e3 * s["solve_time_p95_s"],
                1e3 * s["solve_time_max_s"], s["iterations_median"], s["iterations_max"], s["fallbacks"], s["steps"],
                1e3 * s["feedback_latency_median_s"], s["min_boundary_distance_m"]))
    ratios = ["%s %.1fx" % (scenario, medians[(scenario, "ipopt")] / medians[(scenario, "riccati")])
              for scenario in SCENARIOS if medians[(scenario, "riccati")] > 0]
    return lines, ratios


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default=os.path.join(SOURCE, "build"), help="the build folder (default: build)")
    parser.add_argument("--cli", help="the dockmpc program (default: BUILD/dockmpc)")
    parser.add_argument("--benchmarks", help="the benchmark program (default: BUILD/tests/benchmarks/dockmpc_benchmarks)")
    parser.add_argument("--repetitions", type=int, default=5, help="Google Benchmark repetitions (default 5)")
    parser.add_argument("--out", help="also write the tables to this file")
    parser.add_argument("--smoke", action="store_true", help="every table once, small: CI's check that it runs")
    args = parser.parse_args()
    repetitions = 1 if args.smoke else args.repetitions
    build = os.path.abspath(args.build)
    out = ["# Speed tables (`scripts/benchmarks.py%s`)" % (" --smoke" if args.smoke else ""), "",
           "Machine: " + machine(), ""]
    if args.smoke:
        out += ["Smoke run: small and once; these figures are not benchmarks.", ""]
    benchmarks = args.benchmarks or os.path.join(build, "tests", "benchmarks", "dockmpc_benchmarks")
    medians = run_google_benchmark(benchmarks, repetitions, args.smoke)
    out += ["## Cold solve of the reference case, trivial guess (median of %d)" % repetitions, ""] + cold_table(medians) + [""]
    out += ["## Warm step, sensitivity, advanced-step feedback (median of %d)" % repetitions, ""] + small_table(medians) + [""]
    with tempfile.TemporaryDirectory() as folder:
        table, ratios = closed_loops(args.cli or os.path.join(build, "dockmpc"), args.smoke, folder)
    out += ["## Closed loop, the CLI's timing summary (`dockmpc dock SCENARIO --json`, default budget)", ""] + table + [""]
    out += ["Warm-step median, Ipopt / Riccati in this run: " + ", ".join(ratios) + ".", ""]
    # A benchmark filter that no longer matches would print empty tables (the closed loops exit
    # above on any failure).
    missing = [what for what, found in (("cold solves", any(n.startswith("BM_ColdSolveReference/") for n in medians)),
                                        ("warm steps", any(n.startswith("BM_WarmStep") for n in medians))) if not found]
    if missing:
        sys.exit("benchmarks.py: no rows for " + ", ".join(missing))
    text = "\n".join(out)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
