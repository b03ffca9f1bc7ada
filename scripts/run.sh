#!/usr/bin/env bash
# The main job on the built-in HyQ: installs what is missing, builds Release, then runs it.
# Until the learner lands this is the plant demo: stand, drop, slope and the speed benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
echo "== building (Release) into build/"
scripts/build.sh
G=build/gaitlab
echo "== robot"
$G info
echo "== HyQ standing on compliant ground (2 s)"
$G contact rest
echo "== HyQ dropped from 0.2 m (2 s)"
$G contact drop --height 0.2
echo "== HyQ released on a 15 degree slope (2 s)"
$G contact slope --angle 15
echo "== plant benchmark (5 s standing, 5 s trot pattern)"
$G bench --duration 5 --compare rk3
