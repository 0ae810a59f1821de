#!/usr/bin/env bash
# Test cases of pcl_ipd_viewer, one per ctest test (see CMakeLists.txt):
#   viewer_tests.sh CASE VIEWER RECONSTRUCT PYTHON DATA_DIR WORK_DIR
# Each case works in its own WORK_DIR, so the cases can run in parallel (ctest -j).
set -uo pipefail

case_name=$1 viewer=$2 reconstruct=$3 python=$4 data=$5 work=$6
here=$(cd "$(dirname "$0")" && pwd)
check_png() { "$python" "$here/png_check.py" "$@"; }
cloud="$data/bun0.pcd"

rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1

fail() {
  echo "FAIL: $*"
  exit 1
}

# expect_exit CODE REGEX CMD...: runs CMD, wants exit status CODE (so never a crash) and REGEX
# in its output.
expect_exit() {
  local code=$1 regex=$2
  shift 2
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  echo "\$ $* -> exit $rc"
  echo "$out" | sed 's/^/  | /'
  [ "$rc" -eq "$code" ] || fail "exit status $rc, expected $code"
  echo "$out" | grep -Eq -- "$regex" || fail "output does not match /$regex/"
}

# The number after LABEL in the viewer's report, e.g. value "triangles added" < report.
value() { grep -Eo "[0-9]+ $1" | head -1 | grep -Eo '^[0-9]+'; }

case "$case_name" in
help)
  expect_exit 0 'Keys' "$viewer" -h
  expect_exit 0 '--offscreen' "$viewer" --help
  ;;

screenshot)
  # No display at all: --offscreen has to start its own Xvfb.
  env -u DISPLAY -u WAYLAND_DISPLAY "$viewer" "$cloud" --offscreen --screenshot shot.png \
    --size 320x240 --color component | tee report.txt
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "viewer failed"
  # Component 0 is drawn in (31, 119, 180): hue 205.
  check_png shot.png --size 320x240 --not-blank --hue 205:15:0.05 || fail "bad image"
  ;;

frames)
  every=100
  env -u DISPLAY "$viewer" "$cloud" --offscreen --frames frames --every $every --size 200x150 \
    --color component | tee report.txt
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "viewer failed"
  added=$(value "triangles added" <report.txt)
  [ -n "$added" ] || fail "no triangle count in the report"
  expected=$(((added + every - 1) / every))
  count=$(find frames -name 'frame_*.png' | wc -l)
  echo "triangles added: $added, frames: $count, expected: $expected"
  [ "$count" -eq "$expected" ] || fail "$count frames, expected $expected"
  first=frames/frame_00001.png
  last=$(printf 'frames/frame_%05d.png' "$expected")
  for f in "$first" "$last"; do check_png "$f" --size 200x150 --not-blank || fail "bad $f"; done
  check_png "$last" --differs "$first" --more-hue-than "$first:205:15" --hue 205:15:0.05 ||
    fail "the frames do not show the mesh growing"
  ;;

until)
  # A partial state shows the front (yellow, hue 53) and the final one does not.
  env -u DISPLAY "$viewer" "$cloud" --offscreen --screenshot part.png --until 200 \
    --size 240x180 -q || fail "viewer failed"
  env -u DISPLAY "$viewer" "$cloud" --offscreen --screenshot done.png --size 240x180 -q ||
    fail "viewer failed"
  check_png part.png --size 240x180 --not-blank --hue 53:6:0.003 || fail "no front drawn"
  check_png part.png --differs done.png --more-hue-than done.png:53:6 || fail "no growth state"
  ;;

mesh_file)
  # A PLY with faces is shown as that mesh; its boundary loops are computed from the faces and
  # must agree with the library's count for the same mesh.
  "$reconstruct" "$cloud" mesh.ply -q | tee cli.txt
  loops=$(grep -E '^Boundary loops:' cli.txt | grep -Eo '[0-9]+' | head -1)
  [ -n "$loops" ] || fail "no loop count from pcl_ipd_reconstruct"
  env -u DISPLAY "$viewer" mesh.ply --offscreen --screenshot mesh.png --size 240x180 |
    tee report.txt
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "viewer failed"
  grep -Eq "^Boundary loops: +$loops " report.txt || fail "loop count differs from $loops"
  grep -Eq '^Mesh: ' report.txt || fail "not shown as a mesh"
  # The loops are highlighted in magenta (hue 303) ...
  check_png mesh.png --size 240x180 --not-blank --hue 303:12:0.002 || fail "no loops drawn"
  # ... and not without the overlay.
  env -u DISPLAY "$viewer" mesh.ply --offscreen --screenshot plain.png --size 240x180 \
    --no-front -q || fail "viewer failed"
  check_png mesh.png --more-hue-than plain.png:303:12 || fail "loops not highlighted"
  # --grow triangulates the mesh's vertices instead; reconstruction options around it must not
  # swallow it (they once did).
  env -u DISPLAY "$viewer" mesh.ply -k 20 --grow -theta 40 --offscreen --screenshot grown.png \
    --size 240x180 | tee grown.txt
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "viewer --grow failed"
  grep -Eq '^Mesh: ' grown.txt && fail "--grow ignored: shown as a mesh"
  check_png grown.png --size 240x180 --not-blank || fail "--grow drew nothing"
  ;;

xvfb_run)
  # Under xvfb-run the display exists: images are rendered off screen on it, and the window
  # itself works, driven by scripted keys (step, screenshot, end, screenshot, quit).
  command -v xvfb-run >/dev/null || fail "xvfb-run not found (Debian package xvfb)"
  xvfb-run -a -s "-screen 0 1024x768x24" "$viewer" "$cloud" --screenshot shot.png \
    --size 256x192 -q || fail "viewer failed under xvfb-run"
  check_png shot.png --size 256x192 --not-blank || fail "bad image"
  timeout 60 xvfb-run -a -s "-screen 0 1024x768x24" "$viewer" "$cloud" --size 256x192 \
    --paused --keys "n n n s e s c s q" | tee report.txt
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "interactive viewer failed"
  for n in 1 2 3; do
    grep -q "saved pcl_ipd_viewer_00$n.png" report.txt || fail "screenshot key: no file $n"
    check_png pcl_ipd_viewer_00$n.png --size 256x192 --not-blank || fail "bad screenshot $n"
  done
  check_png pcl_ipd_viewer_002.png --differs pcl_ipd_viewer_001.png || fail "e did not jump"
  check_png pcl_ipd_viewer_003.png --differs pcl_ipd_viewer_002.png || fail "c did not recolour"
  ;;

missing_file)
  expect_exit 1 "cannot read '.*nonexistent.pcd'" "$viewer" nonexistent.pcd --offscreen \
    --screenshot x.png
  expect_exit 1 "cannot read" "$viewer" nonexistent.ply
  [ ! -e x.png ] || fail "an image was written"
  ;;

empty_cloud)
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n' >empty.pcd
  expect_exit 1 "contains no points" "$viewer" empty.pcd --offscreen --screenshot x.png
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\n1 2 3\n' >one.pcd
  expect_exit 1 "(fewer than three|at least 3)" "$viewer" one.pcd --offscreen --screenshot x.png
  echo "not a ply" >bad.ply
  expect_exit 1 "not a PLY file" "$viewer" bad.ply --offscreen --screenshot x.png
  ;;

no_display)
  expect_exit 1 "no display: DISPLAY is not set.*" env -u DISPLAY -u WAYLAND_DISPLAY "$viewer" "$cloud"
  expect_exit 1 "use --offscreen" env -u DISPLAY -u WAYLAND_DISPLAY "$viewer" "$cloud"
  expect_exit 1 "XWayland" env -u DISPLAY WAYLAND_DISPLAY=wayland-0 "$viewer" "$cloud"
  expect_exit 1 "cannot connect to the X display ':4711'" env DISPLAY=:4711 "$viewer" "$cloud"
  expect_exit 1 "no display" env -u DISPLAY "$viewer" "$cloud" --screenshot x.png
  expect_exit 1 "Xvfb" env -u DISPLAY PATH=/nonexistent "$viewer" "$cloud" --offscreen \
    --screenshot x.png
  ;;

bad_arguments)
  expect_exit 2 "expected one input file" "$viewer" "$cloud" "$cloud"
  expect_exit 2 "--every must be at least 1" "$viewer" "$cloud" --frames f --every 0
  expect_exit 2 "--size" "$viewer" "$cloud" --size 10
  expect_exit 2 "--offscreen has no window" "$viewer" "$cloud" --offscreen
  expect_exit 2 "must end in .png" "$viewer" "$cloud" --screenshot x.jpg
  expect_exit 2 "-theta must be in" "$viewer" "$cloud" -theta 95
  expect_exit 2 "unknown option" "$viewer" "$cloud" --no-such-option
  expect_exit 1 "cannot write '/nonexistent/x.png'" "$viewer" "$cloud" --offscreen \
    --screenshot /nonexistent/x.png
  ;;

*)
  fail "unknown case '$case_name'"
  ;;
esac
echo "PASS: $case_name"
