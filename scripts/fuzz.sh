#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan in build-fuzz/ and runs each
# for SECONDS (default 20) from the seed corpus. Exit 77 (ctest: skipped) without clang.
#   scripts/fuzz.sh [SECONDS]        e.g. scripts/fuzz.sh 600 for a long run by hand
#   scripts/fuzz.sh --if-built 20   (the ctest) skip unless the fuzz build exists or DG_FUZZ_CI=1:
#                                    building it is a second, clang build of the library
set -euo pipefail
cd "$(dirname "$0")/.."
IF_BUILT=0
if [ "${1:-}" = "--if-built" ]; then IF_BUILT=1; shift; fi
SECONDS_EACH=${1:-20}
FUZZ_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
if [ $IF_BUILT -eq 1 ] && [ ! -f "$FUZZ_DIR/CMakeCache.txt" ] && [ "${DG_FUZZ_CI:-0}" != 1 ]; then
  echo "skipped: no fuzz build in $FUZZ_DIR; run scripts/fuzz.sh once (or set DG_FUZZ_CI=1) to build it"
  exit 77
fi
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "skipped: the fuzz targets need clang++ and libFuzzer (Debian: clang libclang-rt-14-dev libomp-dev)"
  exit 77
fi
if [ ! -f "$FUZZ_DIR/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$FUZZ_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDG_FUZZ=ON \
    -DDG_SANITIZE=address,undefined -DDG_BUILD_TESTS=OFF -DDG_NATIVE=OFF >/dev/null
fi
cmake -S . -B "$FUZZ_DIR" -DDG_FUZZ_SECONDS="$SECONDS_EACH" >/dev/null
cmake --build "$FUZZ_DIR" -j "${JOBS:-2}" --target dg-fuzz-seeds fuzz_bvh fuzz_npy fuzz_wav fuzz_word_timings \
  fuzz_yaml_config fuzz_h5
cd "$FUZZ_DIR"
status=0
ctest -R '^fuzz:' -V --output-on-failure >fuzz.log 2>&1 || status=$?
# Per target: libFuzzer's final line (executions, coverage, corpus) and its stats.
grep -E "Test +#|DONE|stat::number_of_executed_units|stat::peak_rss_mb|found a problem|SUMMARY:|tests passed|tests failed" fuzz.log || true
[ $status -eq 0 ] || echo "fuzz: failures; see $FUZZ_DIR/fuzz.log and the crash-* files in $FUZZ_DIR/fuzz/corpus"
exit $status
