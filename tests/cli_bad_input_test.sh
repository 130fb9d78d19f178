#!/usr/bin/env bash
# The program under bad input: every output path is refused before any work starts (nothing
# flown, nothing written), and a number out of range names the file and the field.
# Usage: cli_bad_input_test.sh CLI SOURCE_DIR
set -euo pipefail
cli=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Runs the CLI expecting exit code 2 and the message $1 on stderr, and no docking flown.
refuses() {
  local message=$1
  shift
  local status=0
  "$cli" "$@" > "$work/out" 2> "$work/err" || status=$?
  [ "$status" -eq 2 ] || { echo "for $*: expected exit code 2, got $status"; exit 1; }
  grep -qF -- "$message" "$work/err" || { echo "for $*: expected '$message', got:"; cat "$work/err"; exit 1; }
  if grep -q "^t  *0.0 s" "$work/err"; then echo "flew the docking before refusing: $*"; exit 1; fi
}

reference=$source_dir/data/reference.json
refuses "--log /nonexistent/x.csv: the folder /nonexistent does not exist" dock "$reference" --log /nonexistent/x.csv
refuses "--log $work: is a folder, not a file" dock "$reference" --log "$work"
touch "$work/file"
refuses "--figures $work/file/figures: cannot be created" dock "$reference" --figures "$work/file/figures"
refuses "--trajectory /nonexistent/t.csv: the folder /nonexistent does not exist" solve "$reference" --trajectory /nonexistent/t.csv
refuses "--out $work/file: cannot be created" campaign "$source_dir/tests/data/small_campaign.json" --out "$work/file"
[ -z "$(ls -A "$work" | grep -v '^file$' | grep -v '^out$' | grep -v '^err$')" ] || { echo "something was written:"; ls -A "$work"; exit 1; }

sed 's/"x": 350/"x": 1e999/' "$reference" > "$work/big.json"
refuses "$work/big.json: start.pose.x: number overflow parsing '1e999'" dock "$work/big.json"
sed 's/"intervals": 30/"intervals": 4294967326/' "$reference" > "$work/wide.json"
refuses "$work/wide.json: transcription.intervals: must be an integer within" solve "$work/wide.json"
sed 's/"intervals": 30/"intervals": 30, "braking_deceleration": 1e-9/' "$reference" > "$work/slow_brake.json"
refuses "$work/slow_brake.json: transcription.braking_deceleration: must be 0 (no envelope) or in [0.001, 10] m/s^2, got 1e-09" solve "$work/slow_brake.json"
sed 's/"spatial": "collocation_points_and_interval_ends"/"spatial": "interval_ends", "path_margin": true/' "$reference" > "$work/path_margin.json"
grep -q path_margin "$work/path_margin.json" || { echo "the test's scenario lacks its path margin"; exit 1; }
refuses "$work/path_margin.json: transcription.path_margin: needs the spatial rows at the collocation points" solve "$work/path_margin.json"
sed 's/"transcription": {/"solver": {"ipopt": {"no_such_option": "yes"}}, "transcription": {/' "$reference" > "$work/ipopt_option.json"
grep -q no_such_option "$work/ipopt_option.json" || { echo "the test's scenario lacks its Ipopt option"; exit 1; }
refuses "$work/ipopt_option.json: solver.ipopt.no_such_option: Ipopt has no such option or refuses the value \"yes\"" solve "$work/ipopt_option.json"
sed 's/"transcription": {/"closed_loop": {"hold_progress_m": -1}, "transcription": {/' "$reference" > "$work/hold.json"
refuses "$work/hold.json: closed_loop.hold_progress_m: must be finite and > 0, got -1" dock "$work/hold.json"
sed 's/"transcription": {/"closed_loop": {"stall": {"berth_heading_deg": -2}}, "transcription": {/' "$reference" > "$work/stall.json"
refuses "$work/stall.json: closed_loop.stall.berth_heading_deg: must be finite and > 0, got -2" dock "$work/stall.json"
sed 's/"transcription": {/"closed_loop": {"real_time_iterations": 101}, "transcription": {/' "$reference" > "$work/rti.json"
refuses "$work/rti.json: closed_loop.real_time_iterations: must lie within [0, 100], got 101" dock "$work/rti.json"
sed 's/"transcription": {/"closed_loop": {"real_time_max_violation": 0}, "transcription": {/' "$reference" > "$work/rti_violation.json"
refuses "$work/rti_violation.json: closed_loop.real_time_max_violation: must be finite and > 0, got 0" dock "$work/rti_violation.json"
sed 's/"transcription": {/"closed_loop": {"real_time_short_step": 1.5}, "transcription": {/' "$reference" > "$work/rti_short.json"
refuses "$work/rti_short.json: closed_loop.real_time_short_step: must lie within [0, 1], got 1.5" dock "$work/rti_short.json"
sed 's/"transcription": {/"closed_loop": {"safe_stop": "coast"}, "transcription": {/' "$reference" > "$work/safe_stop.json"
refuses "$work/safe_stop.json: closed_loop.safe_stop: must be \"brake\" or \"zero_thrust\", got \"coast\"" dock "$work/safe_stop.json"
refuses "unknown option --lgo for dock" dock "$reference" --lgo x.csv
refuses "--shard's I needs an integer from 0 to 1, got \"2\"" campaign spec.json --out d --shard 2/2
refuses "report needs a campaign folder" report
refuses "$work/empty/campaign.json: cannot be opened" report "$work/empty"
[ ! -e "$work/empty" ] || { echo "report created $work/empty for a folder without a campaign"; exit 1; }
echo "cli bad input ok"
