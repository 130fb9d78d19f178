#!/usr/bin/env bash
# `dockmpc sensitivity` as a user runs it: the JSON object it promises, and clear errors.
set -euo pipefail
dockmpc="$1"
source_dir="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$dockmpc" sensitivity "$source_dir/data/reference.json" --json > "$work/out.json"
/usr/bin/python3 - "$work/out.json" <<'PY'
import json, math, sys
out = json.load(open(sys.argv[1]))
assert out["status"] == "ok", out["status"]
assert out["rows"] == ["f1", "f2", "f3", "omega1", "omega2"], out["rows"]
assert out["columns"] == ["x", "y", "psi", "u", "v", "r", "alpha1", "alpha2"], out["columns"]
K = out["K"]
assert len(K) == 5 and all(len(row) == 8 for row in K), K
assert all(math.isfinite(v) for row in K for v in row)
# From the reference start the azimuth thrusts are at zero and the tunnel thrust at its limit:
# the gain vanishes (normalised by the controls' limits and the states' scales).
limits = [1.96e6, 1.96e6, 0.98e6, 0.2094, 0.2094]
scales = [100, 100, 1, 3, 3, 0.02, 1, 1]
assert max(abs(K[i][j]) * scales[j] / limits[i] for i in range(5) for j in range(8)) < 1e-6, K
for key in ("kkt_factor_time_s", "kkt_solve_time_s", "feedback_latency_s"):
    assert out[key] > 0.0, (key, out[key])
assert out["feedback_latency_samples"] == 10, out["feedback_latency_samples"]
assert out["kkt_dimension"] == 1118 + 3968, out["kkt_dimension"]
PY

# A bad scenario: exit 2, the file and the field named on stderr, nothing on stdout.
printf '{"name": "bad", "region": 5}\n' > "$work/bad.json"
if "$dockmpc" sensitivity "$work/bad.json" --json > "$work/bad.out" 2> "$work/bad.err"; then
  echo "a bad scenario was accepted"; exit 1
else
  test $? -eq 2
fi
grep -q "bad.json" "$work/bad.err"
grep -q "region" "$work/bad.err"
test ! -s "$work/bad.out"
if "$dockmpc" sensitivity > /dev/null 2> "$work/usage.err"; then echo "no scenario was accepted"; exit 1; fi
grep -q "sensitivity needs a scenario file" "$work/usage.err"
echo "cli ok"
