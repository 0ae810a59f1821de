#!/usr/bin/env bash
# pcl_ipd_bench in a tiny configuration, so that the published comparison cannot rot unnoticed:
# the CSV has its rows and columns, ImprovedIPD's sphere is a clean closed manifold, a timeout is
# reported instead of hanging, and bad options and files give the documented exit codes.
# Arguments: the program, a scratch directory.
set -uo pipefail
prog="$1"
tmp="$2"
rm -rf "$tmp" && mkdir -p "$tmp"
fail=0

"$prog" --shapes sphere --sizes 2000 --noise 0 --sampling blue --repeat 1 --methods ipd,gp3 --files none \
  --csv "$tmp/bench.csv" --markdown "$tmp/bench.md" 2>"$tmp/stderr.txt"
code=$?
if [ "$code" -ne 0 ]; then
  echo "FAIL: tiny run exited with $code:"
  tail -5 "$tmp/stderr.txt"
  fail=1
fi

python3 - "$tmp/bench.csv" "$tmp/bench.md" <<'PY' || fail=1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
md = open(sys.argv[2]).read()
need = ["input", "family", "points", "noise_sigma", "method", "status", "runs_ok", "total_s",
        "neighbours_s", "growth_s", "normals_s", "mesh_s", "peak_bytes", "peak_bytes_per_point",
        "triangles", "points_used_pct", "components", "boundary_loops", "boundary_edges",
        "non_manifold_edges", "non_manifold_vertices", "inconsistent_edges",
        "self_intersecting_pairs", "degenerate_triangles", "duplicate_triangles",
        "below_10deg_pct", "outward_pct", "dist_mean_spacings", "dist_max_spacings",
        "clean_manifold"]
missing = [c for c in need if c not in rows[0]] if rows else need
assert not missing, "CSV lacks columns %s" % missing
assert [(r["family"], r["method"]) for r in rows] == [("sphere", "ipd"), ("sphere", "gp3")], \
    [(r["family"], r["method"]) for r in rows]
for r in rows:
    assert r["status"] == "ok" and r["runs_ok"] == "1", r
    assert 1800 <= int(r["points"]) <= 2200, r["points"]
    assert float(r["total_s"]) > 0 and int(r["peak_bytes"]) > 0, r
    assert int(r["triangles"]) > 3000, r["triangles"]
ipd = rows[0]
# A clean sphere must come out watertight, oriented and close to the truth.
assert ipd["clean_manifold"] == "yes", ipd
for c in ["boundary_edges", "non_manifold_edges", "non_manifold_vertices", "inconsistent_edges",
          "self_intersecting_pairs", "degenerate_triangles", "duplicate_triangles"]:
    assert ipd[c] == "0", (c, ipd[c])
assert ipd["components"] == "1" and ipd["euler"] == "2", ipd
assert float(ipd["points_used_pct"]) > 99.9 and float(ipd["outward_pct"]) > 99.9, ipd
assert 0 < float(ipd["dist_mean_spacings"]) < 0.1, ipd["dist_mean_spacings"]
stages = sum(float(ipd[s + "_s"]) for s in ["neighbours", "preparation", "growth", "holes", "output"])
assert stages <= float(ipd["total_s"]) * 1.01 + 1e-3, (stages, ipd["total_s"])
assert rows[1]["neighbours_s"] == "" and float(rows[1]["normals_s"]) > 0, rows[1]
for text in ["## Machine", "## Methods", "## Overview", "## Topology", "## CSV columns", "| sphere 2k |"]:
    assert text.lower() in md.lower(), "markdown lacks " + text
print("ok: CSV rows, columns and ImprovedIPD's clean sphere")
PY

# A run that overstays its time is killed and reported; the bench itself finishes.
"$prog" --shapes sphere --sizes 2000 --noise 0 --methods ipd --files none --timeout 0.001 \
  --csv "$tmp/timeout.csv" --markdown "$tmp/timeout.md" 2>/dev/null
code=$?
if [ "$code" -ne 0 ] || ! grep -q ",ipd,timeout (> 0.001 s)," "$tmp/timeout.csv"; then
  echo "FAIL: timeout run (exit $code) did not report the timeout:"
  cat "$tmp/timeout.csv"
  fail=1
else
  echo "ok: timeout reported"
fi

# A scan seen from its sensor: ipd-sensor runs on the Kinect frame only, and makes no back face.
"$prog" --shapes sphere --sizes 2000 --noise 0 --sampling blue --repeat 1 --methods ipd,ipd-sensor \
  --files milk.pcd --csv "$tmp/scan.csv" --markdown "$tmp/scan.md" 2>"$tmp/scan.txt"
if ! python3 - "$tmp/scan.csv" <<'PY'; then
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
got = [(r["family"], r["method"]) for r in rows]
assert got == [("sphere", "ipd"), ("milk.pcd", "ipd"), ("milk.pcd", "ipd-sensor")], got
assert rows[0]["back_faces_pct"] == "", rows[0]
assert float(rows[2]["back_faces_pct"]) == 0 and rows[2]["clean_manifold"] == "yes", rows[2]
assert float(rows[2]["folded_pct"]) == 0, rows[2]
print("ok: ipd-sensor on the scan; without the sensor %s %% folded" % rows[1]["folded_pct"])
PY
  tail -5 "$tmp/scan.txt"
  fail=1
fi

expect_exit() { # expect_exit CODE PATTERN args...
  local want="$1" pattern="$2"
  shift 2
  local out code
  out=$("$prog" "$@" 2>&1)
  code=$?
  if [ "$code" -ne "$want" ] || ! grep -qi -- "$pattern" <<<"$out"; then
    echo "FAIL: '$*' gave exit $code (want $want) without '$pattern':"
    echo "$out" | head -5
    fail=1
  else
    echo "ok: $* -> $code"
  fi
}
expect_exit 0 "Usage" --help
expect_exit 2 "unknown method" --methods ipd,nope
expect_exit 2 "unknown shape" --shapes blob
expect_exit 2 "sizes" --sizes 12x
expect_exit 1 "skipped" --shapes none --methods ipd --files "$tmp/missing.ply" \
  --markdown "$tmp/missing.md"

[ "$fail" -eq 0 ] && echo "bench: all checks passed"
exit "$fail"
