#!/usr/bin/env bash
# Reproduces the published comparison: installs what is needed, builds pcl_ipd_bench (Release,
# with the CGAL baseline), runs the full matrix and writes docs/benchmarks.md, docs/benchmarks.csv
# and docs/benchmark_times.png. Takes hours on 2 cores; run it on an otherwise idle machine.
#
#   bash scripts/bench.sh            the published run: 10k/100k/1M points, 3 repetitions
#   bash scripts/bench.sh --quick    development: 10k/100k, 1 repetition, into build/bench_quick/
#   bash scripts/bench.sh [--quick] [--out DIR] [-- extra pcl_ipd_bench options]
#
# BUILD_DIR (default: build) is the CMake build directory, as scripts/build.sh uses.
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
out=""
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --out) out="${2:?--out needs a directory}"; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
if [ -z "$out" ]; then
  if [ "$quick" -eq 1 ]; then out="build/bench_quick"; else out="docs"; fi
fi
build="${BUILD_DIR:-build}"

# Benchmark-only extras, kept out of setup.sh's own list: CGAL (GPL) is never a dependency of
# pcl_ipd itself.
bash scripts/setup.sh libcgal-dev gnuplot-nox

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DPCL_IPD_BUILD_BENCH=ON
cmake --build "$build" --target pcl_ipd_bench -j"$(nproc)"

mkdir -p "$out"
read -r load _ < /proc/loadavg
if awk -v l="$load" -v n="$(nproc)" 'BEGIN { exit !(l > 0.25 * n) }'; then
  echo "bench: warning: load average $load on $(nproc) cores; timings will be inflated" >&2
fi

args=(--markdown "$out/benchmarks.md" --csv "$out/benchmarks.csv" --plot benchmark_times.png)
revision=$(git describe --always --dirty 2>/dev/null || true)
note="pcl_ipd ${revision:-(no git revision)}, scripts/bench.sh"
if [ "$quick" -eq 1 ]; then
  args+=(--quick)
  note="$note --quick: a development run, not the published numbers"
fi

status=0
"$build/bench/pcl_ipd_bench" "${args[@]}" --note "$note" "${extra[@]}" || status=$?
# The report exists even when an input file could not be read (status 1); plot what there is.
# One panel per blue-noise shape in the CSV, found by the column names (gnuplot takes the
# families as a space-separated list, so "sphere random" and the like are left out).
shapes=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  $col["kind"] == "sampled" && $col["family"] !~ / / && !seen[$col["family"]]++ { printf "%s ", $col["family"] }' \
  "$out/benchmarks.csv" 2>/dev/null || true)
if [ -n "$shapes" ]; then
  gnuplot -e "csv='$out/benchmarks.csv'; out='$out/benchmark_times.png'; shapes='$shapes'" \
    bench/plot_times.gp
  echo "bench: wrote $out/benchmarks.md, $out/benchmarks.csv and $out/benchmark_times.png"
else
  echo "bench: wrote $out/benchmarks.md and $out/benchmarks.csv (no sampled shapes to plot)"
fi
exit "$status"
