#!/usr/bin/env bash
# gaitlab simulate: the summary's keys, the trajectory CSV of --out (one row per control tick,
# finite values, the header naming every joint) and the direction of a --push.
# usage: simulate_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

"$G" info --json >"$T/info.json" || bad "info"

# 1 s at a 2 ms control period: 500 ticks, one row each, t = k * 2 ms
if "$G" simulate --speed 1 --duration 1 --set sim.control_period=0.002 --out "$T/traj.csv" --json >"$T/sim.json" &&
   json_has "$T/sim.json" status fell sim_time mean_speed commanded_speed max_torque rtf &&
   python3 -c "
import csv, json, math
info = json.load(open('$T/info.json')); d = json.load(open('$T/sim.json'))
assert d['status'] == 'ok' and not d['fell'] and abs(d['sim_time'] - 1) < 1e-9, d
rows = list(csv.reader(open('$T/traj.csv'))); head, body = rows[0], rows[1:]
assert head[:7] == ['t', 'x', 'y', 'z', 'roll', 'pitch', 'yaw'] and 'vy' in head, head
for j in info['joints']:
    assert 'q_' + j['name'] in head and 'qd_' + j['name'] in head, j['name']
assert len(body) == 500, len(body)
assert all(len(r) == len(head) for r in body)
assert all(math.isfinite(float(x)) for r in body for x in r)
t = [float(r[0]) for r in body]
assert all(abs(t[k] - 0.002 * (k + 1)) < 1e-4 for k in range(len(t))), t[:3]"; then
  ok "simulate --out"; else bad "simulate --out"; fi

# A lateral push of 150 N for 0.2 s from t = 0.5 s (an impulse of 30 N s, 0.35 m/s on 84.8 kg)
# moves the trunk's mean lateral velocity after 0.5 s in the push's direction, and not by more
# than the impulse over the mass; pushes of opposite sign move it the opposite ways.
mean_vy() { python3 -c "
import csv; r=[x for x in csv.DictReader(open('$1')) if float(x['t']) > 0.5]
print(sum(float(x['vy']) for x in r) / len(r))"; }
for p in none left right; do
  case $p in none) push=();; left) push=(--push 0.5,0,150,0.2);; right) push=(--push 0.5,0,-150,0.2);; esac
  "$G" simulate --speed 1 --duration 1.5 --out "$T/$p.csv" "${push[@]}" --json >"$T/$p.json" || bad "simulate $p"
done
v0=$(mean_vy "$T/none.csv") vl=$(mean_vy "$T/left.csv") vr=$(mean_vy "$T/right.csv")
check "simulate --push shifts the mean lateral velocity its way" python3 -c "
import json
for p in ('none', 'left', 'right'):
    d = json.load(open('$T/%s.json' % p)); assert d['status'] == 'ok' and not d['fell'], (p, d)
v0, vl, vr, dv = $v0, $vl, $vr, 150 * 0.2 / 84.7
assert 0.02 < vl - v0 < dv and 0.02 < v0 - vr < dv, (v0, vl, vr)"

# bad values of --push and a trajectory file that cannot be written
expect_error "simulate --push with a negative duration" "push" "$G" simulate --duration 0.1 --push 0.05,0,10,-1
# --disturb: the stress suite's run of a scenario; at level 0 a push is no push, so the run is
# `simulate --seed 1` itself (the suite's settle time, 2 s from 4 s on, and start); a payload of 40% changes it
"$G" simulate --duration 4 --seed 1 --json >"$T/d_plain.json" &&
  "$G" simulate --duration 4 --seed 1 --disturb push_lateral=0 --json >"$T/d_zero.json" &&
  "$G" simulate --duration 4 --seed 1 --disturb payload=40 --json >"$T/d_load.json"
check "simulate --disturb: level 0 is the plain run, a payload is felt" python3 -c "
import json
a, b, c = (json.load(open('$T/d_%s.json' % k)) for k in ('plain', 'zero', 'load'))
for d in (a, b, c): d.pop('rtf')
assert a == b, [k for k in a if a[k] != b[k]]
assert c['mean_speed'] != a['mean_speed'] and c['cot'] != a['cot'], (a['cot'], c['cot'])"
expect_error "simulate --disturb with an unknown scenario" "unknown scenario 'lava'" "$G" simulate --duration 0.1 --disturb lava=1
expect_error "simulate --disturb without a level" "expected NAME=LEVEL" "$G" simulate --duration 0.1 --disturb payload
expect_error "simulate --disturb with a bad level" "'ten' is not a number" "$G" simulate --duration 0.1 --disturb payload=ten
expect_error "simulate --disturb payload=-100" "payload" "$G" simulate --duration 0.1 --disturb payload=-100
expect_error "simulate --out into a missing folder" "$T/no/such/dir" "$G" simulate --duration 0.1 --out "$T/no/such/dir/t.csv"
finish
