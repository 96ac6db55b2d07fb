#!/usr/bin/env bash
# Build the C++ core with ThreadSanitizer and run the drivers in tools/tsan/ (each runs a
# two-thread entry point — the ring-built Riemannian stencils — and compares it with the
# one-thread path). Any report fails the run. Needs cmake, ninja, nanobind (pip) and g++.
#
#   tools/tsan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${TSAN_BUILD_DIR:-build-tsan}"
cmake -G Ninja -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="-fsanitize=thread -g -O1" \
  -Dnanobind_DIR="$(python -m nanobind --cmake_dir)" > /dev/null
ninja -C "$build_dir" geodesia_core > /dev/null
for driver in tools/tsan/*.cpp; do
  exe="$build_dir/$(basename "$driver" .cpp)"
  g++ -std=c++17 -fsanitize=thread -g -O1 -Isrc/cpp/core "$driver" "$build_dir/libgeodesia_core.a" -o "$exe" -lpthread
  TSAN_OPTIONS="halt_on_error=1 exitcode=66" "$exe"
done
