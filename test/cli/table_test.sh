#!/usr/bin/env bash
# gaitlab table: two tiny learning runs, the speed model and the table; evaluate on what it
# wrote; a second run over earlier work is refused, --resume keeps finished speeds; a bad speed
# list is named.
# usage: table_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

TT="$T/table"
TSET=(--set learn.updates=1 --set learn.rollouts=2 --set learn.episode=2.5 --set learn.settle=1.5 --set learn.validate=0)
if "$G" table --speeds 0.5:1.0:0.5 --quiet --json --out "$TT" "${TSET[@]}" >"$T/table.json" &&
   for f in model.json runtime.json report.html gait_table.json gait_table.csv table.json policies/speed_0.50/policy.json \
            policies/speed_1.00/learning_curve.csv; do [ -s "$TT/$f" ] || exit 1; done &&
   "$G" evaluate --model "$TT/model.json" --speeds 0.75 --duration 3 --direct "$TT/policies" --json >"$T/eval.json" &&
   python3 -c "
import json; d=json.load(open('$T/eval.json'))
labels=[r['label'] for r in d['results']]
assert labels==['rcf','generalised','nearest 0.50'], labels
rcf=d['results'][0]
assert rcf['summary']['fell'] or abs(rcf['cost']['total']-6)<1e-9, rcf['cost']['total']
c=d['checks'][0]; assert c['speed']==0.75 and not c['extrapolated'] and 'generalised_below_rcf' in c"; then
  ok "table + evaluate"; else bad "table + evaluate"; fi
expect_error "table over earlier work" "holds earlier work" "$G" table --speeds 0.5:1.0:0.5 --quiet --out "$TT"
if "$G" table --speeds 0.5:1.0:0.5 --quiet --resume --json --out "$TT" "${TSET[@]}" >/dev/null; then
  ok "table --resume keeps finished speeds"; else bad "table --resume keeps finished speeds"; fi
# A speed whose RCF default fails (falls in the learner's noiseless first rollout, the one it
# refuses to start from) is learned from the next lower speed's policy, V and L scaled to it.
# ANYmal B's default falls at 1.6 m/s (checked here independently with simulate over the
# learner's 6 s episode); the table learns it from 1.4 m/s's policy instead of stopping.
TW="$T/warm"
WSET=(--set learn.updates=1 --set learn.rollouts=2 --set learn.validate=0)
if "$G" simulate --robot anymal_b --speed 1.6 --duration 6 --json > "$T/rcf16.json" &&
   "$G" table --robot anymal_b --speeds 1.4,1.6 --quiet --json --out "$TW" "${WSET[@]}" > "$T/warm.json" &&
   python3 -c "
import json
rcf = json.load(open('$T/rcf16.json')); t = json.load(open('$TW/table.json'))
lo, hi = t['speeds']
assert lo['start'] == 'rcf default', lo
if rcf['fell']:
    assert hi['start'].endswith('speed_1.60/initial_policy.json'), hi
    w = json.load(open(hi['start']))['wcpg']; p = json.load(open('$TW/policies/speed_1.40/policy.json'))['wcpg']
    for k in ('V', 'L'): assert abs(w[k] - p[k] * 1.6 / 1.4) < 1e-12 * abs(p[k]), (k, w[k], p[k])
    for k in ('H', 'd', 'f'): assert w[k] == p[k], k
else:
    assert hi['start'] == 'rcf default', hi"; then
  ok "table: a speed whose RCF default falls starts from the lower speed's policy"
else bad "table: a speed whose RCF default falls starts from the lower speed's policy"; fi
expect_error "bad speed list" "LAST must be" "$G" table --speeds 1.0:0.5:0.25 --out "$T/t2"
expect_error "table: speed list naming the bad element" "\-\-speeds: 'abc' is not a number" "$G" table --speeds 0.5,abc --out "$T/t3"
finish
