#!/usr/bin/env bash
# pcl_ipd_reconstruct from the outside: exit codes, messages and the JSON report.
# Arguments: the program, the test data directory, a scratch directory, pcl_ipd_check_mesh.
set -uo pipefail
prog="$1"
data="$2"
tmp="$3"
checker="$4"
rm -rf "$tmp" && mkdir -p "$tmp"
fail=0
expect() { # expect CODE PATTERN -- command...
  local want="$1" pattern="$2"
  shift 3
  local out code
  out=$("$@" 2>&1)
  code=$?
  if [ "$code" -ne "$want" ] || ! grep -qi -- "$pattern" <<<"$out"; then
    echo "FAIL: '$*' gave exit $code (want $want), output lacks '$pattern':"
    echo "$out" | head -5
    fail=1
  else
    echo "ok: $* -> $code"
  fi
}

expect 0 "Usage" -- "$prog" -h
expect 1 "cannot read" -- "$prog" "$tmp/missing.pcd" "$tmp/out.ply"
expect 2 "-k" -- "$prog" "$data/bun0.pcd" "$tmp/out.ply" -k 2
expect 2 "theta" -- "$prog" "$data/bun0.pcd" "$tmp/out.ply" -theta 95
expect 2 "" -- "$prog" "$data/bun0.pcd"
expect 2 "" -- "$prog" "$data/bun0.pcd" "$tmp/out.stl"

# A cloud without an x field, and an empty one.
printf 'VERSION .7\nFIELDS a y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n' > "$tmp/nox.pcd"
expect 1 "x" -- "$prog" "$tmp/nox.pcd" "$tmp/out.ply"
printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n' > "$tmp/empty.pcd"
expect 1 "" -- "$prog" "$tmp/empty.pcd" "$tmp/out.ply"

# A real run: every output format, and a JSON report that parses and adds up.
for ext in ply obj vtk; do
  expect 0 "Triangles" -- "$prog" "$data/bun0.pcd" "$tmp/bun0.$ext" -q
  [ -s "$tmp/bun0.$ext" ] || { echo "FAIL: no $ext written"; fail=1; }
done
# Options combine: a reconstruction option must neither swallow nor switch on the others.
expect 0 "ASCII PLY" -- "$prog" "$data/bun0.pcd" "$tmp/ascii.ply" -k 20 -theta 40 -ascii -q
head -c 20 "$tmp/ascii.ply" | grep -q "format ascii" || { echo "FAIL: -ascii ignored"; fail=1; }
expect 0 "binary PLY" -- "$prog" "$data/bun0.pcd" "$tmp/binary.ply" -k 20 -q
head -c 40 "$tmp/binary.ply" | grep -q "format binary" || { echo "FAIL: binary expected"; fail=1; }

if ! "$prog" "$data/bun0.pcd" "$tmp/bun0.ply" -q -json | python3 -c '
import json, sys
r = json.load(sys.stdin)
assert r["triangles"] > 600, r["triangles"]
assert 0 < r["points_used"] <= r["points_usable"] <= r["points_total"] == 397, r
assert r["components"] >= 1 and not r["cancelled"], r
print("ok: json report", r["triangles"], "triangles")'; then
  fail=1
fi
# Sequences: a scan added with its pose, and a cloud meshed slice by slice; each step keeps the
# mesh so far, and the report lists every step.
printf '1 0 0 0.001\n0 1 0 0\n0 0 1 0\n0 0 0 1\n' > "$tmp/pose.txt"
printf '1 0 0 0\n0 1 0 0\n' > "$tmp/short.txt"
expect 0 "Step" -- "$prog" "$data/bunny.pcd" "$tmp/seq.ply" -add "$data/milk.pcd,$tmp/pose.txt" -q
expect 1 "fields differ" -- "$prog" "$data/bun0.pcd" "$tmp/seq.ply" -add "$data/milk.pcd" -q
expect 1 "16 numbers" -- "$prog" "$data/bun0.pcd" "$tmp/seq.ply" -add "$data/bun0.pcd,$tmp/short.txt" -q
expect 1 "not a number" -- "$prog" "$data/bun0.pcd" "$tmp/seq.ply" -add "$data/bun0.pcd,$data/bun0.pcd" -q
expect 1 "cannot read" -- "$prog" "$data/bun0.pcd" "$tmp/seq.ply" -add "$tmp/missing.pcd" -q
expect 2 "do not mix" -- "$prog" "$data/bun0.pcd" "$tmp/seq.ply" -add "$data/bun0.pcd" -slices 2
expect 2 "-slices" -- "$prog" "$data/bun0.pcd" "$tmp/seq.ply" -slices 1
expect 2 "sequence" -- "$prog" "$data/bun0.pcd" "$tmp/seq.ply" -compare
if ! "$prog" "$data/bunny.pcd" "$tmp/slices.ply" -slices 3 -compare -q -json | python3 -c '
import json, sys
r = json.load(sys.stdin)
steps = r["sequence"]
assert len(steps) == 3, steps
assert sum(s["added"] for s in steps) == steps[-1]["points"] == r["points_total"], steps
assert all(a["triangles"] < b["triangles"] for a, b in zip(steps, steps[1:])), steps
assert steps[-1]["triangles"] == r["triangles"] and all("one_run" in s for s in steps), steps
print("ok: sequence report", [s["triangles"] for s in steps])'; then
  fail=1
fi
# Larger than memory: a 40k-point sphere in binary PLY, meshed within 110 MiB in several tiles,
# comes out a clean closed manifold with every point of the file as a vertex.
python3 - "$tmp/sphere40k.ply" <<'PY'
import math, random, struct, sys
random.seed(1)
pts = []
while len(pts) < 40000:
    x, y, z = (random.gauss(0, 1) for _ in range(3))
    r = math.sqrt(x * x + y * y + z * z)
    if r > 1e-9:
        pts.append((x / r, y / r, z / r))
with open(sys.argv[1], "wb") as f:
    f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex %d\n" % len(pts))
    f.write(b"property float x\nproperty float y\nproperty float z\nend_header\n")
    for p in pts:
        f.write(struct.pack("<3f", *p))
PY
expect 2 "binary PLY only" -- "$prog" "$tmp/sphere40k.ply" "$tmp/tiled.obj" -max_memory 110M
expect 2 "size" -- "$prog" "$tmp/sphere40k.ply" "$tmp/tiled.ply" -max_memory lots
expect 2 "do not mix" -- "$prog" "$tmp/sphere40k.ply" "$tmp/tiled.ply" -max_memory 1G -slices 2
expect 1 "too small" -- "$prog" "$tmp/sphere40k.ply" "$tmp/tiled.ply" -max_memory 64M -q
expect 1 "in pieces" -- "$prog" "$data/bun_zipper_res4.ply" "$tmp/tiled.ply" -max_memory 1G -q
[ -e "$tmp/tiled.ply" ] && { echo "FAIL: a failed tiled run left an output"; fail=1; }
if ! "$prog" "$tmp/sphere40k.ply" "$tmp/tiled.ply" --max-memory 110M -q -json | python3 -c '
import json, sys
r = json.load(sys.stdin)
assert len(r["tiles"]) >= 3, r
assert r["max_loaded"] <= r["budget_points"], r
assert r["points_total"] == 40000 and r["points_used"] > 39900, r
assert sum(t["written"] for t in r["tiles"]) == r["triangles"], r
print("ok: tiled report", len(r["tiles"]), "tiles,", r["triangles"], "triangles")'; then
  fail=1
fi
if out=$("$checker" "$tmp/tiled.ply") && grep -q "points=40000 " <<<"$out" && grep -q "loops=0 genus=0" <<<"$out"; then
  echo "ok: tiled mesh clean and closed"
else
  echo "FAIL: tiled mesh: $out"
  fail=1
fi

# Organized clouds: the bundled RGB-D frame on its grid, and a small ASCII depth image (a plane
# with a missing pixel, seen by a pinhole at the origin) for the modes and the viewpoint.
frames="$data/../../data"
if ! "$prog" "$frames/office1.pcd" "$tmp/office.ply" -q -json | python3 -c '
import json, sys
r = json.load(sys.stdin)
assert r["method"] == "grid" and r["projection"] == "pinhole" and r["off_grid"] == 0, r
assert r["triangles"] > 400000 and r["boundary_loops"] < 46, r
print("ok: organized frame on the grid,", r["triangles"], "triangles,", r["boundary_loops"], "loops")'; then
  fail=1
fi
if out=$("$checker" "$tmp/office.ply") && grep -q "clean=1" <<<"$out"; then
  echo "ok: organized mesh clean"
else
  echo "FAIL: organized mesh: $out"
  fail=1
fi
python3 - "$tmp/depth.pcd" <<'PY'
import sys
w, h, f = 40, 30, 35.0
rows = []
for v in range(h):
    for u in range(w):
        z = 2.0 + 0.01 * u + 0.02 * v
        if (u, v) == (20, 15):
            rows.append("nan nan nan")
        else:
            rows.append("%.9g %.9g %.9g" % ((u - 19.5) / f * z, (v - 14.5) / f * z, z))
with open(sys.argv[1], "w") as out:
    out.write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
    out.write("WIDTH %d\nHEIGHT %d\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n" % (w, h, w * h))
    out.write("\n".join(rows) + "\n")
PY
expect 0 "Method: *grid (pinhole" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -q
expect 0 "Boundary loops: *1$" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -q
expect 0 "Method: *growth" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -q -grid never
expect 0 "region growing" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -q -viewpoint 5,0,0
expect 1 "not an image" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -q -viewpoint 5,0,0 -grid always
if ! "$prog" "$data/bun0.pcd" "$tmp/vp.ply" -q -json -viewpoint 0,0,1 | python3 -c '
import json, sys
r = json.load(sys.stdin)
assert r["method"] == "growth" and r["parameters"]["viewpoint"] == [0, 0, 1], r
print("ok: unorganized scan with a viewpoint")'; then
  fail=1
fi
# Scans from opposite sides: each point faces its own sensor, from the points' vp_x, vp_y, vp_z,
# or with -sensor from each scan's VIEWPOINT (moved by its pose).
python3 - "$tmp" <<'PY'
import math, random, sys
d = sys.argv[1]
random.seed(5)
patch = [(random.random(), random.random()) for _ in range(2000)]
patch = [(x, y, 0.02 * math.sin(4 * x)) for x, y in patch]
def pcd(name, rows, fields, viewpoint="0 0 0"):
    n = len(fields.split())
    with open(d + "/" + name, "w") as out:
        out.write("VERSION 0.7\nFIELDS %s\nSIZE%s\nTYPE%s\nCOUNT%s\n" % (fields, " 4" * n, " F" * n, " 1" * n))
        out.write("WIDTH %d\nHEIGHT 1\nVIEWPOINT %s 1 0 0 0\nPOINTS %d\nDATA ascii\n" % (len(rows), viewpoint, len(rows)))
        out.write("\n".join(" ".join("%.9g" % v for v in r) for r in rows) + "\n")
pcd("up.pcd", patch, "x y z", "0.5 0.5 4")
# Turned about x and moved: x + 3, 1 - y, -z, so its sensor is at (3.5, 0.5, -4).
with open(d + "/flip.txt", "w") as out:
    out.write("1 0 0 3\n0 -1 0 1\n0 0 -1 0\n0 0 0 1\n")
both = [p + (0.5, 0.5, 4) for p in patch] + [(x + 3, 1 - y, -z, 3.5, 0.5, -4) for x, y, z in patch]
pcd("vp.pcd", both, "x y z vp_x vp_y vp_z")
PY
facing='
import sys
lines = open(sys.argv[1], "rb").read().decode().split("\n")
end = lines.index("end_header")
nv = nf = 0
for l in lines[:end]:
    if l.startswith("element vertex"): nv = int(l.split()[2])
    if l.startswith("element face"): nf = int(l.split()[2])
v = [list(map(float, l.split()[:3])) for l in lines[end + 1:end + 1 + nv]]
away = 0
for l in lines[end + 1 + nv:end + 1 + nv + nf]:
    a, b, c = (v[int(i)] for i in l.split()[1:4])
    u = [b[i] - a[i] for i in range(3)]; w = [c[i] - a[i] for i in range(3)]
    n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
    s = (0.5, 0.5, 4) if a[0] < 2 else (3.5, 0.5, -4)
    away += sum(n[i] * (s[i] - a[i]) for i in range(3)) <= 0
assert nf > 6000 and away == 0, (nf, away)
print("ok: each point faces its own sensor,", nf, "triangles")'
if ! "$prog" "$tmp/vp.pcd" "$tmp/vp.ply" -q -ascii -json | python3 -c '
import json, sys
r = json.load(sys.stdin)
assert r["viewpoints"] == "each point'"'"'s vp_x, vp_y, vp_z", r' || ! python3 -c "$facing" "$tmp/vp.ply"; then
  fail=1
fi
if ! "$prog" "$tmp/up.pcd" "$tmp/scans.ply" -q -ascii -json -sensor -add "$tmp/up.pcd,$tmp/flip.txt" |
  python3 -c '
import json, sys
r = json.load(sys.stdin)
assert r["viewpoints"] == "each scan'"'"'s VIEWPOINT", r' || ! python3 -c "$facing" "$tmp/scans.ply"; then
  fail=1
fi
expect 2 "auto" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -grid sometimes
expect 2 "depth jump" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -depth_jump 2
expect 2 "max_edge" -- "$prog" "$tmp/depth.pcd" "$tmp/depth.ply" -max_edge 1,2,3,4

[ "$fail" -eq 0 ] && echo "cli: all checks passed"
exit "$fail"
