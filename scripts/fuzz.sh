#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, AddressSanitizer + UBSan) into build-fuzz and runs each for
# a fixed time, starting from its committed seed corpus in test/fuzz/corpus/<target>. Inputs the
# fuzzer finds along the way go to a scratch directory, not into the corpus.
# Usage: scripts/fuzz.sh [seconds per target, default 60]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPCL_IPD_FUZZ=ON \
  > build-fuzz.log 2>&1 || { tail -30 build-fuzz.log; exit 1; }
cmake --build build-fuzz -j"$(nproc)" --target fuzz_readers fuzz_triangulate \
  >> build-fuzz.log 2>&1 || { tail -30 build-fuzz.log; exit 1; }
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for target in readers triangulate; do
  found="$(mktemp -d "${TMPDIR:-/tmp}/pcl_ipd_fuzz_$target.XXXXXX")"
  echo "fuzz: $target for ${seconds} s"
  # -timeout: one input taking longer is a hang; -rss_limit_mb: memory must stay bounded.
  "build-fuzz/test/fuzz/libfuzzer/fuzz_$target" -max_total_time="$seconds" -timeout=20 \
    -rss_limit_mb=2048 -print_final_stats=1 "$found" "test/fuzz/corpus/$target" \
    > "build-fuzz/fuzz_$target.log" 2>&1 || { tail -60 "build-fuzz/fuzz_$target.log"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "build-fuzz/fuzz_$target.log" || true
  rm -rf "$found"
done
echo "fuzz: no crash, hang, leak or sanitizer report"
