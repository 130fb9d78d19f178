#!/usr/bin/env bash
# Bounded libFuzzer runs of every fuzz target (tests/fuzz): builds build-fuzz with clang, then
# runs each target for SECONDS (default 60) from a scratch copy of its committed corpus. A crash,
# a hang (10 s), a failed expectation or an unexpected exception fails the script and leaves
# the input in build-fuzz/artifacts/; add it to tests/fuzz/corpus/TARGET/ once fixed, where
# ctest replays it. Skipped (with a message) when clang++ is not installed.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if ! command -v clang++ > /dev/null; then
  echo "fuzz: clang++ not found, skipped"
  exit 0
fi
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DDOCKMPC_FUZZ=ON \
  -DDOCKMPC_BUILD_TESTS=OFF -DDOCKMPC_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build build-fuzz -j2 --target scenario_fuzzer region_fuzzer safe_region_fuzzer command_line_fuzzer
mkdir -p build-fuzz/artifacts
for target in scenario region safe_region command_line; do
  corpus=build-fuzz/corpus/$target
  rm -rf "$corpus" && mkdir -p "$corpus" && cp tests/fuzz/corpus/$target/* "$corpus"/
  dictionary=()
  [ -f tests/fuzz/$target.dict ] && dictionary=(-dict=tests/fuzz/$target.dict)
  echo "fuzz: $target for $seconds s"
  log=build-fuzz/artifacts/$target.log
  if ! build-fuzz/tests/fuzz/${target}_fuzzer "${dictionary[@]}" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=4096 -max_len=16384 -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/$target- \
      "$corpus" > "$log" 2>&1; then
    tail -n 40 "$log"
    echo "fuzz: $target found a defect (input in build-fuzz/artifacts/, log $log)"
    exit 1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb|cov:" "$log" | tail -n 3
done
echo "fuzz: no defect found"
