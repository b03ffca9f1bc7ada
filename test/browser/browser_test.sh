#!/usr/bin/env bash
# Browser checks of the 3-D replay pages (test/browser/check_page.py in headless Chromium):
#   browser_test.sh GAITLAB SRC CASE, CASE one of hyq anymal_b solo12 csv stress learn table mesh.
# Exit 77 (skipped) without Chromium or without three.js in the build.
set -u
G=$1 SRC=$2 CASE=$3
CHECK=$SRC/test/browser/check_page.py
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export GAITLAB_SHOTS=${GAITLAB_SHOTS:-}
shots() { [ -n "$GAITLAB_SHOTS" ] && echo "--shots $GAITLAB_SHOTS/$CASE"; }
if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null && [ -z "${CHROMIUM:-}" ]; then
  echo "SKIP: Chromium not installed (Debian package chromium; scripts/setup.sh installs it)"; exit 77
fi
out=$("$G" simulate --duration 0.05 --html "$T/probe.html" 2>&1)
if echo "$out" | grep -q "no three.js"; then echo "SKIP: $out"; exit 77; fi
R=$SRC/data/robots
set -e
case $CASE in
  hyq)      "$G" simulate --robot hyq --speed 1 --duration 10 --html "$T/p.html"; URDF=$R/hyq/hyq.urdf ;;
  anymal_b) "$G" simulate --robot anymal_b --froude 0.15 --duration 10 --html "$T/p.html"; URDF=$R/anymal_b/anymal_b.urdf ;;
  solo12)   "$G" simulate --robot solo12 --froude 0.1 --duration 10 --html "$T/p.html"; URDF=$R/solo12/solo12.urdf ;;
  csv)      "$G" simulate --robot hyq --speed 0.5 --duration 6 --out "$T/run.csv" >/dev/null
            "$G" replay --robot hyq "$T/run.csv" --html "$T/p.html"; URDF=$R/hyq/hyq.urdf ;;
  stress)   "$G" stress --robot hyq --speed 1 --scenarios step_up --seeds 1 --bisections 1 --duration 4 \
              --html-dir "$T/pages" >/dev/null
            cp "$T/pages/step_up.html" "$T/p.html"; URDF=$R/hyq/hyq.urdf ;;
  learn)    "$G" learn --robot hyq --speed 1 --updates 2 --rollouts 4 --episode 2.5 --set learn.validate=6 \
              --out "$T/learn" --quiet >/dev/null
            cp "$T/learn/report.html" "$T/p.html"; URDF=$R/hyq/hyq.urdf ;;
  table)    "$G" table --robot hyq --speeds 0.5:1.0:0.5 --quiet --out "$T/table" --set learn.updates=1 \
              --set learn.rollouts=2 --set learn.episode=2.5 --set learn.settle=1.5 --set learn.validate=0 >/dev/null
            cp "$T/table/report.html" "$T/p.html"; URDF=$R/hyq/hyq.urdf ;;
  mesh)     n=$(python3 "$SRC/test/browser/make_mesh_robot.py" "$R/hyq/hyq.urdf" "$T/robot")
            "$G" simulate --urdf "$T/robot/robot.urdf" --speed 0.5 --duration 4 --html "$T/p.html"
            URDF=$T/robot/robot.urdf; MESHES="--meshes $n" ;;
  *) echo "unknown case $CASE"; exit 2 ;;
esac
set +e
python3 "$CHECK" "$T/p.html" --urdf "$URDF" ${MESHES:-} $(shots)
