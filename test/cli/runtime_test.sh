#!/usr/bin/env bash
# gaitlab runtime: runtime.json exported from each shipped speed model, queried at the gait
# table's grid speeds, gives the table's WCPG means and sds (written by fit from the full model)
# to 1e-9, and the same read from model.json itself; the shipped runtime.json files are what the current code exports; bad input is one line.
# usage: runtime_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

for r in hyq anymal_b solo12; do
  D=$REF/$r/gait_table
  if "$G" runtime --model "$D/model.json" --out "$T/$r.json" --speeds 0.25,0.5,1.0,1.5,2.0 --json >"$T/$r.q.json" &&
     python3 - "$D/gait_table.json" "$T/$r.q.json" <<'PY'
import json, sys
table, q = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
rows = {round(r['speed'], 6): r for r in table['rows']}
for p in q:
    row = rows[round(p['speed'], 6)]
    assert p['extrapolated'] == row['extrapolated'], p['speed']
    for k in 'HLdfV':
        for f in ('mean', 'sd'):
            a, b = p[k][f], row['wcpg'][k][f]
            assert abs(a - b) <= 1e-9 * max(1, abs(b)), (p['speed'], k, f, a, b)
PY
  then ok "runtime of $r = its gait table"; else bad "runtime of $r = its gait table"; fi
  check "shipped $r runtime.json is what the code exports" cmp -s "$T/$r.json" "$D/runtime.json"
  "$G" runtime --runtime "$D/model.json" --speeds 0.25,0.5,1.0,1.5,2.0 --json >"$T/$r.m.json"
  check "runtime on $r's model.json = on its runtime.json" python3 -c "
import json, sys
a, b = json.load(open('$T/$r.q.json')), json.load(open('$T/$r.m.json'))
sys.exit(0 if all(abs(x[k]['mean'] - y[k]['mean']) <= 1e-12 * max(1, abs(y[k]['mean'])) for x, y in zip(a, b) for k in 'HLdfV') else 1)"
done
expect_error "runtime without a file" "give --model" "$G" runtime --speeds 1
expect_error "runtime of a missing file" "none.json" "$G" runtime --runtime "$T/none.json" --speeds 1
echo '{"format": "x"}' >"$T/bad.json"
expect_error "runtime of a non-runtime file" "not a gaitlab gait runtime file" "$G" runtime --runtime "$T/bad.json" --speeds 1
finish
