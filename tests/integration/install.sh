#!/usr/bin/env bash
# `cmake --install` gives a prefix another CMake project can use with find_package(debias).
# Usage: install.sh DEBIAS SOURCE_DIR DATA_DIR   (DEBIAS is <build>/debias; its folder is installed)
set -euo pipefail
debias=$1 src=$2
build=$(dirname "$debias")
tmp=$(mktemp -d /tmp/debias-install.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
test -x "$tmp/prefix/bin/debias"
"$tmp/prefix/bin/debias" --version
cmake -S "$src/tests/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" ||
  { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/consumer/consumer"
# The whole package from a C++-only project: every dependency found without the C language.
cmake -S "$src/tests/consumer" -B "$tmp/consumer-all" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCONSUMER_ALL=ON \
  > "$tmp/configure-all.log" 2>&1 || { cat "$tmp/configure-all.log"; exit 1; }
cmake --build "$tmp/consumer-all" > "$tmp/build-all.log" || { cat "$tmp/build-all.log"; exit 1; }
"$tmp/consumer-all/consumer"
