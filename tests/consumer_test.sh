#!/usr/bin/env bash
# Installs dockmpc into a temporary prefix, builds tests/consumer (the library) and
# tests/model_consumer (the header-only model alone) against it and runs both.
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
# The model alone: its package component must not look for the library's dependencies (they
# are disabled here, so finding one fails the configure), and nothing of them is linked.
cmake -S "$source_dir/tests/model_consumer" -B "$work/model_build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON -DCMAKE_DISABLE_FIND_PACKAGE_PROJ=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON > "$work/model_configure.log"
cmake --build "$work/model_build" -j2 > "$work/model_build.log"
if ldd "$work/model_build/model_consumer" | grep -E "ipopt|umfpack|proj|dockmpc"; then
  echo "the model consumer links a library it should not need"; exit 1
fi
"$work/model_build/model_consumer" | tee "$work/model_consumer.log"
grep -q "model consumer ok" "$work/model_consumer.log"
test -x "$work/prefix/bin/dockmpc" || { echo "the CLI was not installed"; exit 1; }
"$work/prefix/bin/dockmpc" --help > /dev/null
echo "consumer, model consumer and install ok"
