#!/usr/bin/env bash
# The CLI's own paths, as a user meets them: the README's first command (`dockmpc dock` without
# arguments, in a fresh folder), `solve --json` and `--trajectory`, `dock --log --figures --json`,
# and `--regions` replacing a scenario's region source. Each checks what it writes, not only that
# it ran. Usage: cli_paths_test.sh CLI SOURCE_DIR
set -euo pipefail
cli=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "$*"; exit 1; }
png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$1 is not a PNG"; }

# The README's first command: the embedded Trondheim docking, its summary and its figures.
mkdir "$work/fresh"
(cd "$work/fresh" && "$cli" dock > summary.txt 2> progress.txt)
grep -q "^scenario  *trondheim" "$work/fresh/summary.txt" || fail "dock without arguments: no Trondheim summary"
grep -q "^success  *yes" "$work/fresh/summary.txt" || fail "dock without arguments did not succeed"
for name in map pose_velocity forces azimuths solver disturbance; do png "$work/fresh/out/trondheim/trondheim_$name.png"; done
[ "$(head -c 3 "$work/fresh/out/trondheim/trondheim_docking.gif")" = "GIF" ] || fail "no animation"
head -1 "$work/fresh/out/trondheim/trondheim_log.csv" | grep -q "^t,x,y,psi,u,v,r" || fail "the log has no header"

# solve --json: the same optimum as the text summary; --trajectory: one row per node.
reference=$source_dir/data/reference.json
"$cli" solve "$reference" --json > "$work/solve.json"
"$cli" solve "$reference" --trajectory "$work/t.csv" > "$work/solve.txt"
python3 - "$work/solve.json" "$work/solve.txt" "$work/t.csv" <<'PY'
import csv, json, sys
result = json.load(open(sys.argv[1]))
assert result["status"] == "Solve_Succeeded", result["status"]
assert result["backend"] == "riccati" and result["handed_over"] is False, (result["backend"], result["handed_over"])
for key in ("backend", "handed_over", "objective", "iterations", "solve_time_s", "variables", "constraints", "jacobian_nonzeros", "hessian_nonzeros"):
    assert key in result, key
# The plan's S_b clearance: its least over the whole path is at most the nodes' (measured: 24.42 m both).
assert 20.0 < result["plan_clearance_dense_m"] <= result["plan_clearance_nodes_m"], result
text = {line.split()[0]: line.split()[1] for line in open(sys.argv[2]) if line.strip()}
assert abs(float(text["objective"]) - result["objective"]) <= 0.01, (text["objective"], result["objective"])
rows = list(csv.DictReader(open(sys.argv[3])))
assert len(rows) == 30 * 4 + 1, len(rows)  # 30 intervals of 3 Legendre points and their start, and the end
assert rows[0]["x"] == "350" and rows[0]["y"] == "-150", rows[0]
assert abs(float(rows[-1]["t"]) - 300.0) < 1e-9 and abs(float(rows[-1]["x"])) < 0.1, rows[-1]
PY

# dock --log --figures --json on a file: the log's rows, the figures, the machine-readable summary.
"$cli" dock "$reference" --log "$work/log.csv" --figures "$work/figures" --json > "$work/dock.json" 2> "$work/dock.err"
python3 - "$work/dock.json" "$work/log.csv" <<'PY'
import csv, json, sys
summary = json.load(open(sys.argv[1]))
assert summary["success"] is True and summary["scenario"] == "reference", summary
assert summary["regions"] == "given", summary["regions"]
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == summary["steps"], (len(rows), summary["steps"])
assert rows[0]["status"] in ("solved", "solved_acceptably"), rows[0]["status"]
PY
png "$work/figures/reference_map.png"

# --regions replaces the scenario's region source.
"$cli" dock "$source_dir/data/trondheim.json" --regions corridor --json > "$work/corridor.json" 2> "$work/corridor.err"
python3 - "$work/corridor.json" <<'PY'
import json, sys
summary = json.load(open(sys.argv[1]))
assert summary["regions"] == "corridor", summary["regions"]
assert summary["success"] is True, summary
assert summary["min_hull_distance_m"] > 0.0, summary["min_hull_distance_m"]
PY
echo "cli paths ok"
