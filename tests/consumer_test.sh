#!/usr/bin/env bash
# Installs dockmpc into a temporary prefix, builds tests/consumer against it and runs it.
set -euo pipefail
build_dir="$1"
source_dir="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$source_dir/tests/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log"
"$work/build/consumer" "$work/prefix/share/dockmpc/data/reference.json" | tee "$work/consumer.log"
grep -q "consumer ok" "$work/consumer.log"
test -x "$work/prefix/bin/dockmpc" || { echo "the CLI was not installed"; exit 1; }
"$work/prefix/bin/dockmpc" --help > /dev/null
echo "consumer and install ok"
