#!/usr/bin/env python3
"""Two builds' Google Benchmark binaries compared interleaved: on a machine whose speed wanders
between runs, only binaries alternated in one run compare. Each round runs the old binary, then
the new, each with --benchmark_repetitions=REPS; per benchmark it prints each binary's minimum and
median over all its repetitions and their ratios (new / old; below 1 is faster).

  scripts/benchmark_ab.py OLD_BINARY NEW_BINARY --filter 'BM_ColdSolveReference/0/30/' [--rounds 4] [--repetitions 10]
"""
import argparse
import collections
import json
import statistics
import subprocess
import sys

UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def run(binary, benchmark_filter, repetitions):
    try:
        completed = subprocess.run([binary, f"--benchmark_filter={benchmark_filter}",
                                    f"--benchmark_repetitions={repetitions}", "--benchmark_format=json"],
                                   capture_output=True, text=True)
    except OSError as error:
        sys.exit(f"{binary}: {error.strerror}")
    if completed.returncode != 0:
        sys.exit(f"{binary}: exit {completed.returncode}: {completed.stderr.strip()}")
    if not completed.stdout.strip():  # Google Benchmark prints nothing when the filter matches none
        return []
    return [(r["run_name"], r["real_time"] * UNIT_MS[r["time_unit"]])
            for r in json.loads(completed.stdout)["benchmarks"] if r.get("run_type") == "iteration"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--filter", required=True)
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--repetitions", type=int, default=10)
    args = parser.parse_args()
    times = collections.defaultdict(list)
    for _ in range(args.rounds):
        for tag, binary in (("old", args.old), ("new", args.new)):
            for name, ms in run(binary, args.filter, args.repetitions):
                times[(name, tag)].append(ms)
    names = sorted({name for name, _ in times})
    if not names:
        sys.exit(f"no benchmark matches --filter {args.filter}")
    print("| benchmark | old, min / median [ms] | new, min / median [ms] | new / old, min / median |")
    print("|---|---|---|---|")
    for name in names:
        old, new = times[(name, "old")], times[(name, "new")]
        print(f"| {name} | {min(old):.3f} / {statistics.median(old):.3f} | {min(new):.3f} / {statistics.median(new):.3f} | "
              f"{min(new) / min(old):.3f} / {statistics.median(new) / statistics.median(old):.3f} |")


if __name__ == "__main__":
    main()
