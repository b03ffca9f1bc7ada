#!/usr/bin/env bash
# gaitlab learn: a tiny run writes its outputs and a policy that simulate runs; an existing
# checkpoint without --resume is refused; --resume of a finished run gives the same policy, and
# with other settings is refused.
# usage: learn_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

L="$T/learn"
# 2 updates: the learning curve holds a header, the initial policy and one row per update
if "$G" learn --speed 1 --updates 2 --rollouts 4 --episode 2.5 --threads 2 --out "$L" --quiet --json \
     --set learn.settle=1.5 --set learn.validate=0 >"$T/learn.json" &&
   json_has "$T/learn.json" initial_cost final_cost cost_reduction rollouts_per_second &&
   for f in policy.json learning_curve.csv impedance.csv learn.json checkpoint.json; do [ -s "$L/$f" ] || exit 1; done &&
   [ "$(wc -l <"$L/learning_curve.csv")" -eq 4 ] &&
   "$G" simulate --speed 1 --duration 0.5 --params "$L/policy.json" --json >/dev/null; then
  ok "learn"; else bad "learn"; fi
expect_error "learn over a checkpoint" "checkpoint.json exists" "$G" learn --speed 1 --updates 2 --out "$L" --quiet
cp "$L/policy.json" "$T/policy_first.json"
if "$G" learn --speed 1 --updates 2 --rollouts 4 --episode 2.5 --out "$L" --quiet --resume \
     --set learn.settle=1.5 --set learn.validate=0 >/dev/null && cmp -s "$L/policy.json" "$T/policy_first.json"; then
  ok "learn --resume of a finished run"; else bad "learn --resume of a finished run"; fi
expect_error "learn resume with other settings" "other settings" "$G" learn --speed 1 --updates 2 --rollouts 6 \
  --episode 2.5 --out "$L" --quiet --resume --set learn.settle=1.5 --set learn.validate=0
# a larger --updates extends the finished run: one more row; a smaller one is refused
if "$G" learn --speed 1 --updates 3 --rollouts 4 --episode 2.5 --out "$L" --quiet --resume \
     --set learn.settle=1.5 --set learn.validate=0 >/dev/null && [ "$(wc -l <"$L/learning_curve.csv")" -eq 5 ] &&
   ! cmp -s "$L/policy.json" "$T/policy_first.json"; then
  ok "learn --resume --updates 3 extends a 2-update run"; else bad "learn --resume --updates 3 extends a 2-update run"; fi
expect_error "learn --resume cannot shorten a run" "cannot shorten" "$G" learn --speed 1 --updates 1 --rollouts 4 \
  --episode 2.5 --out "$L" --quiet --resume --set learn.settle=1.5 --set learn.validate=0
expect_error "learn --seed -1" "--seed" "$G" learn --seed -1 --out "$T/s" --quiet
expect_error "learn --groups with an unknown group" "learn.groups: unknown group 'impedance'" "$G" learn --groups wcpg,impedance --out "$T/g" --quiet
expect_error "table --groups with an unknown group" "learn.groups" "$G" table --groups stiffness --speeds 0.5,1 --out "$T/tg" --quiet
# a 2 s episode works: the settle time follows the episode when only --episode is given
check "learn --episode 2 derives its settle time" "$G" learn --updates 1 --rollouts 2 --episode 2 \
  --set learn.validate=0 --out "$T/ep2" --quiet
# precedence: defaults, then --params, then --config, then --set (the most specific wins)
python3 - "$SRC" "$T/p.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1] + "/data/robots/hyq/gait_table/policies/speed_1.00/policy.json"))
p["wcpg"]["H"] = 0.11
json.dump(p, open(sys.argv[2], "w"))
PY
if "$G" learn --updates 1 --rollouts 2 --episode 2 --set learn.validate=0 --params "$T/p.json" \
     --set wcpg.H=0.09 --out "$T/prec" --quiet &&
   python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if d['config']['initial_policy']['wcpg']['H']==0.09 else 1)" \
     "$T/prec/checkpoint.json"; then
  ok "learn: --set wins over --params"; else bad "learn: --set wins over --params"; fi
# two runs on one --out: the second is refused while the first holds the folder
"$G" learn --updates 3 --rollouts 4 --episode 3 --set learn.validate=0 --out "$T/busy" --quiet &
first=$!
for _ in $(seq 50); do [ -e "$T/busy/.lock" ] && break; sleep 0.1; done
expect_error "a second learn on a busy --out" "in use by another gaitlab run" "$G" learn --updates 3 --out "$T/busy" --quiet
wait $first
finish
