#!/usr/bin/env bash
# gaitlab replay and simulate --html: a page from a saved trajectory, with one frame per 20 ms of
# it, the same as simulate's own page; and bad input (a CSV that is missing, of another robot,
# malformed, an unwritable page) refused with one line naming it. The pages themselves are
# checked in a browser by the Browser.* tests.
# usage: replay_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

if "$G" simulate --duration 0.05 --html "$T/probe.html" 2>&1 | grep -q "no three.js"; then
  echo "SKIP: this build has no three.js"; exit 77
fi

# 3 s at 1 kHz: frames at 0.001, 0.021, ..., 2.981 s (150), and the live page shows the same frames.
if "$G" simulate --speed 1 --duration 3 --out "$T/run.csv" --html "$T/live.html" >/dev/null &&
   "$G" replay "$T/run.csv" --html "$T/csv.html" --json >"$T/replay.json" &&
   python3 - "$T" <<'PY'
import json, sys
T = sys.argv[1]
def data(p):
    s = open(p).read()
    a = s.index('<script id="gaitlab-data" type="application/json">') + len('<script id="gaitlab-data" type="application/json">')
    return json.loads(s[a:s.index('</script>', a)])
r = json.load(open(T + '/replay.json'))
live, csv = data(T + '/live.html'), data(T + '/csv.html')
rows = sum(1 for _ in open(T + '/run.csv')) - 1
assert rows == 3000, rows
assert r['frames'] == csv['frames']['n'] == live['frames']['n'] == 150, (r, csv['frames']['n'], live['frames']['n'])
assert csv['bodies'] == live['bodies'] and len(csv['links']) == len(live['links'])
assert abs(csv['duration'] - live['duration']) < 1e-9
PY
then ok "replay of a simulate --out CSV"; else bad "replay of a simulate --out CSV"; fi

"$G" simulate --robot anymal_b --duration 0.2 --out "$T/anymal.csv" >/dev/null
expect_error "replay of a missing CSV" "trajectory CSV" "$G" replay "$T/none.csv" --html "$T/x.html"
expect_error "replay of another robot's CSV" "no column 'q_" "$G" replay "$T/anymal.csv" --html "$T/x.html"
head -c 2000 "$T/run.csv" >"$T/cut.csv"
expect_error "replay of a cut CSV" "cut.csv:" "$G" replay "$T/cut.csv" --html "$T/x.html"
expect_error "replay to an unwritable page" "nodir" "$G" replay "$T/run.csv" --html "$T/nodir/x.html"
expect_error "simulate --html unwritable" "nodir" "$G" simulate --duration 0.1 --html "$T/nodir/x.html"

finish
