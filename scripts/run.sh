#!/usr/bin/env bash
# The main job on the built-in HyQ: installs what is missing, builds Release, then runs it.
# Until the learner lands: the plant demo (stand, drop, slope), a 10 s trot, and the benchmark.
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
echo "== HyQ trotting at 1 m/s for 10 s with the default (RCF) policy -> run.csv"
$G simulate --speed 1.0 --duration 10 --out run.csv
echo "== plant benchmark (5 s standing, 5 s trot pattern)"
$G bench --duration 5 --compare rk3
