#!/usr/bin/env bash
# A small campaign run three ways (one process; two shards through GNU parallel; --jobs 2) gives
# the same merged results; an interrupted campaign resumes to the same results; a run replays
# with `dockmpc dock` to the same outcome; a bad spec is named. Usage: campaign_test.sh CLI SOURCE_DIR
set -euo pipefail
cli=$1
source_dir=$2
spec=$source_dir/tests/data/small_campaign.json
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The merged results without what depends on the machine (timings), one run per line.
outcomes() {
  "$cli" report "$1" --json > "$1.report.json"
  /usr/bin/python3 - "$1/merged.jsonl" <<'PY'
import json, sys
for line in open(sys.argv[1]):
    run = json.loads(line)
    for key in ["wall_time_s", "solve_time_median_s", "solve_time_p95_s", "solve_time_max_s", "warm_solve_time_max_s", "budget_misses"]:
        run.pop(key, None)
    print(json.dumps(run, sort_keys=True))
PY
}

"$cli" campaign "$spec" --out "$work/single" --quiet
parallel --will-cite --halt now,fail=1 "$cli" campaign "$spec" --out "$work/sharded" --shard {}/2 --quiet ::: 0 1
"$cli" campaign "$spec" --out "$work/jobs" --jobs 2 2> "$work/jobs.progress"
outcomes "$work/single" > "$work/single.txt"
outcomes "$work/sharded" > "$work/sharded.txt"
outcomes "$work/jobs" > "$work/jobs.txt"
[ "$(wc -l < "$work/single.txt")" -eq 4 ] || { echo "expected 4 runs"; cat "$work/single.txt"; exit 1; }
diff "$work/single.txt" "$work/sharded.txt" || { echo "two shards through GNU parallel differ from one process"; exit 1; }
diff "$work/single.txt" "$work/jobs.txt" || { echo "--jobs 2 differs from one process"; exit 1; }
ls "$work/sharded/results/shard-0-of-2.jsonl" "$work/sharded/results/shard-1-of-2.jsonl" > /dev/null
grep -q "4 of 4 runs done" "$work/jobs.progress" || { echo "no progress on stderr"; cat "$work/jobs.progress"; exit 1; }

# Interrupted: the last run lost and a line cut short; the campaign resumes and completes it.
results=$work/single/results/shard-0-of-1.jsonl
head -n 3 "$results" > "$work/cut" && printf '{"run": 3, "succ' >> "$work/cut" && mv "$work/cut" "$results"
"$cli" campaign "$spec" --out "$work/single" --quiet
outcomes "$work/single" > "$work/resumed.txt"
diff "$work/single.txt" "$work/resumed.txt" || { echo "the resumed campaign differs"; exit 1; }

# Any run replays with dockmpc dock: the same outcome.
"$cli" dock "$work/single/runs/run-000002.json" --json > "$work/replay.json" || true
/usr/bin/python3 - "$work/replay.json" "$work/single/merged.jsonl" <<'PY'
import json, sys
replay = json.load(open(sys.argv[1]))
run = [json.loads(l) for l in open(sys.argv[2])][2]
for mine, theirs in [("success", "success"), ("time_to_dock_s", "time_to_dock_s"), ("faults", "faults"),
                     ("final_position_error_m", "final_position_error_m"), ("min_hull_distance_m", "hull_clearance_m")]:
    if replay[mine] != run[theirs]:
        sys.exit(f"replay of run 2: {mine} {replay[mine]} != campaign's {run[theirs]}")
PY

# The report's figures exist; the summary counts every run.
for figure in starts time_to_dock clearance solve_time; do
  [ -s "$work/single/figures/small_$figure.png" ] || { echo "missing figure $figure"; exit 1; }
done
/usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['runs']==4 and r['missing']==0, r" "$work/single.report.json"

# A folder of another campaign is refused; a bad range names the file and the field.
sed 's/"seed": 4/"seed": 8/' "$spec" > "$work/other.json"
sed -i "s#../../data/reference.json#$source_dir/data/reference.json#" "$work/other.json"
if "$cli" campaign "$work/other.json" --out "$work/single" 2> "$work/err"; then echo "mixed campaigns accepted"; exit 1; fi
grep -q "holds a campaign of another spec" "$work/err" || { cat "$work/err"; exit 1; }
sed 's/"mass_scale": \[0.8, 1.2\]/"mass_scale": [1.2, 0.8]/' "$work/other.json" > "$work/bad.json"
if "$cli" campaign "$work/bad.json" --out "$work/bad" 2> "$work/err"; then echo "bad range accepted"; exit 1; fi
grep -q "bad.json: mass_scale: must be \[low, high\] with low <= high, got \[1.2,0.8\]" "$work/err" || { cat "$work/err"; exit 1; }
echo "campaign ok"
