#!/usr/bin/env bash
# Build geodesia._core with AddressSanitizer + UndefinedBehaviorSanitizer into the active Python
# environment and run the test suite (or the pytest arguments given) under it.
#
#   tools/sanitize.sh                      # whole suite
#   tools/sanitize.sh tests/invalid -x     # a subset
#
# Any sanitizer report fails the run: UBSan is built non-recovering, ASan aborts on its first
# error, and the log directory must stay empty. Leak checking is off (CPython keeps its arenas).
# The normal build is replaced; reinstall it afterwards (`pip install .` or the editable command).
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g"
build_dir="${SANITIZE_BUILD_DIR:-build-sanitize}"
python -m pip install --quiet --force-reinstall --no-deps . \
  -Cbuild-dir="$build_dir" \
  "-Ccmake.define.CMAKE_CXX_FLAGS=$flags" \
  "-Ccmake.define.CMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined" \
  -Ccmake.build-type=RelWithDebInfo
logs="$(mktemp -d)"
preload="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so) $(gcc -print-file-name=libstdc++.so)"
set +e
PYTHONMALLOC=malloc LD_PRELOAD="$preload" \
  ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:log_path=$logs/asan" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$logs/ubsan" \
  python -m pytest -q -p no:cacheprovider "${@:-tests}"
status=$?
set -e
if compgen -G "$logs/*" > /dev/null; then
  echo "sanitizer reports:" >&2
  cat "$logs"/* >&2
  exit 1
fi
exit $status
