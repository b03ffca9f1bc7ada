#!/usr/bin/env bash
# Summary figures of the default (RCF) trot for every speed: the README table of issue 3.
# usage: scripts/trot_table.sh [DURATION] [extra gaitlab simulate args...]
set -euo pipefail
cd "$(dirname "$0")/.."
D=${1:-10}
shift || true
G=build/gaitlab
echo "| robot | command m/s | mean speed m/s | speed error | CoT | max roll rad | max pitch rad | pitch+roll var rad² | max torque HAA/HFE/KFE Nm | joint-limit fraction | fell | RTF |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
row() {
  "$G" simulate --json --duration "$D" "$@" | python3 -c '
import json, sys
d = json.load(sys.stdin)
t = d["max_torque"]
print("| %s | %.2f | %.3f | %.1f%% | %.3f | %.3f | %.3f | %.2e | %.0f / %.0f / %.0f | %.2f | %s | %.1f |" % (
    d["robot"], d["speed"], d["mean_speed"], 100 * d["speed_error"], d["cot"] or float("inf"), d["max_roll"],
    d["max_pitch"], d["pitch_roll_var"], t["HAA"], t["HFE"], t["KFE"], d["joint_limit_fraction"],
    "yes at %.2f s" % d["fall_time"] if d["fell"] else "no", d["rtf"]))'
}
for v in 0 0.25 0.5 1.0 1.5 2.0; do row --speed "$v" "$@"; done
row --speed 0.5 --urdf data/robots/anymal_b/anymal_b.urdf "$@"
