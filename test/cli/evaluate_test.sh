#!/usr/bin/env bash
# gaitlab evaluate on a speed model fitted to synthetic policies (smooth in speed): the speed
# list (FIRST:LAST:STEP ranges and comma lists) becomes one result block per speed, each block
# the RCF default first; a bad list is refused with one line naming --speeds and the culprit.
# usage: evaluate_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

write_synthetic_policies "$T/pol" "speed_%.2f"
"$G" fit --policies "$T/pol" --out "$T/model.json" >/dev/null || bad "fit the speed model"

# A range: 0.6, 0.9, 1.2 (m/s), with the policies learned there as "direct"
if "$G" evaluate --model "$T/model.json" --speeds 0.6:1.2:0.3 --duration 2.5 --direct "$T/pol" --json \
     --out "$T/eval_file.json" >"$T/eval.json" && json_has "$T/eval.json" checks duration model results &&
   python3 -c "
import json; d = json.load(open('$T/eval.json'))
assert json.load(open('$T/eval_file.json')) == d
speeds = [0.6, 0.9, 1.2]
assert [c['speed'] for c in d['checks']] == speeds, d['checks']
assert [r['speed'] for r in d['results']] == [v for v in speeds for _ in range(4)], [r['speed'] for r in d['results']]
for i, v in enumerate(speeds):
    block = d['results'][4*i:4*i + 4]
    assert [r['label'] for r in block] == ['rcf', 'generalised', 'nearest %.2f' % v, 'direct'], block
    # the RCF default sets the weights there: six terms of 1 unless it fell
    assert block[0]['summary']['fell'] or abs(block[0]['cost']['total'] - 6) < 1e-9, block[0]['cost']
    assert not d['checks'][i]['extrapolated']"; then
  ok "evaluate --speeds FIRST:LAST:STEP"; else bad "evaluate --speeds FIRST:LAST:STEP"; fi

# A comma list, between the learned speeds: the nearest learned policy is named
check "evaluate --speeds comma list" bash -c "'$G' evaluate --model '$T/model.json' --speeds 0.4,1.4 --duration 2.5 --json |
  python3 -c \"
import json,sys; d=json.load(sys.stdin)
assert [c['speed'] for c in d['checks']] == [0.4, 1.4], d['checks']
assert [r['label'] for r in d['results']] == ['rcf', 'generalised', 'nearest 0.30', 'rcf', 'generalised', 'nearest 1.50'], d['results']\""

M=(--model "$T/model.json")
expect_error "speeds: LAST below FIRST" "\-\-speeds: LAST must be" "$G" evaluate "${M[@]}" --speeds 1.0:0.5:0.25
expect_error "speeds: zero STEP" "\-\-speeds: STEP must be > 0" "$G" evaluate "${M[@]}" --speeds 0:1:0
expect_error "speeds: two-part range" "\-\-speeds: expected FIRST:LAST:STEP, got '0.5:1.0'" "$G" evaluate "${M[@]}" --speeds 0.5:1.0
expect_error "speeds: not a number" "\-\-speeds: 'abc' is not a number" "$G" evaluate "${M[@]}" --speeds 0.5,abc
expect_error "speeds: empty element" "\-\-speeds: '' is not a number" "$G" evaluate "${M[@]}" --speeds 0.5,,1
expect_error "speeds: descending" "\-\-speeds: speeds must be ascending" "$G" evaluate "${M[@]}" --speeds 1.0,0.5
expect_error "speeds: repeated" "\-\-speeds: speeds must be ascending and distinct" "$G" evaluate "${M[@]}" --speeds 0.5,0.5
expect_error "speeds: above 3 m/s" "\-\-speeds: speed 3.5.* is outside \[0, 3\]" "$G" evaluate "${M[@]}" --speeds 0.5,3.5
expect_error "speeds: negative" "\-\-speeds: speed -0.5.* is outside \[0, 3\]" "$G" evaluate "${M[@]}" --speeds=-0.5
expect_error "evaluate with a missing model file" "none.json" "$G" evaluate --model "$T/none.json" --speeds 1
finish
