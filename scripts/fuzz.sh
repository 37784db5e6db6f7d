#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan in build-fuzz/ (only the
# readers they exercise: a few minutes on 2 cores, ccache when present) and runs each for
# SECONDS from the seed corpus that dg-fuzz-seeds (built by the test build) writes.
#   scripts/fuzz.sh [SECONDS]   default $DG_FUZZ_SECONDS or 15 (the ctest `fuzz`); e.g. scripts/fuzz.sh 600 by hand
# Environment: DG_FUZZ_SEED (libFuzzer's -seed, 1; 0 draws one: for long runs looking for new
# findings), FUZZ_BUILD_DIR (build-fuzz), FUZZ_SEEDS_PROGRAM (the dg-fuzz-seeds to use; else
# it is built in ${BUILD_DIR:-build}), JOBS (2). Exit 77 (ctest: skipped) without clang.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-${DG_FUZZ_SECONDS:-15}}
FUZZ_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "skipped: the fuzz targets need clang++ and libFuzzer (Debian: clang libclang-rt-14-dev libomp-dev)"
  exit 77
fi
SEEDS_PROGRAM=${FUZZ_SEEDS_PROGRAM:-}
if [ -z "$SEEDS_PROGRAM" ]; then
  cmake --build "${BUILD_DIR:-build}" -j "${JOBS:-2}" --target dg-fuzz-seeds >/dev/null
  SEEDS_PROGRAM="${BUILD_DIR:-build}/tests/dg-fuzz-seeds"
fi
if [ ! -f "$FUZZ_DIR/CMakeCache.txt" ]; then
  launcher=()
  if command -v ccache >/dev/null; then launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  # -O1 with line tables: libFuzzer's usual build, and half the compile time of -O2 -g.
  CC=clang CXX=clang++ cmake -S . -B "$FUZZ_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
    "${launcher[@]}" -DDG_FUZZ=ON -DDG_SANITIZE=address,undefined -DDG_BUILD_TESTS=OFF -DDG_NATIVE=OFF >/dev/null
fi
SEEDS=$(cd "$FUZZ_DIR" && pwd)/fuzz/seeds
cmake -S . -B "$FUZZ_DIR" -DDG_FUZZ_SECONDS="$SECONDS_EACH" -DDG_FUZZ_SEED="${DG_FUZZ_SEED:-1}" -DDG_FUZZ_SEEDS="$SEEDS" >/dev/null
cmake --build "$FUZZ_DIR" -j "${JOBS:-2}" --target fuzz_bvh fuzz_npy fuzz_wav fuzz_word_timings fuzz_yaml_config fuzz_h5
"$SEEDS_PROGRAM" "$SEEDS"
cd "$FUZZ_DIR"
status=0
ctest -R '^fuzz:' -V --output-on-failure >fuzz.log 2>&1 || status=$?
# Per target: libFuzzer's final line (executions, coverage, corpus) and its stats, and a note
# when it stopped on a libhdf5 finding (fuzz/README.md).
grep -E "Test +#|DONE|stat::number_of_executed_units|stat::peak_rss_mb|found a problem|inside libhdf5|SUMMARY:|tests passed|tests failed" fuzz.log || true
[ $status -eq 0 ] || echo "fuzz: failures; see $FUZZ_DIR/fuzz.log and the crash-* files in $FUZZ_DIR/fuzz/corpus"
exit $status
