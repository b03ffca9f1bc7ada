#!/usr/bin/env bash
# gaitlab stress: the table, JSON and PNG of --out; the same scores at 1 and 2 threads; each
# score brackets its threshold (the level survived, the failure level not); bad scenarios and
# exclusive policy options refused with one line.
# usage: stress_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

S=(--robot hyq --speed 1 --scenarios latency,torque_limit --seeds 2 --bisections 2 --duration 4)
if "$G" stress "${S[@]}" --threads 1 --json >"$T/s1.json" && "$G" stress "${S[@]}" --threads 2 --out "$T/o" --json >"$T/s2.json" &&
   python3 -c "
import json
a = json.load(open('$T/s1.json')); b = json.load(open('$T/s2.json'))
assert a['scores'] == b['scores'], (a['scores'], b['scores'])
names = [s['scenario'] for s in a['scores']]
assert names == ['latency', 'torque_limit'], names
for s in a['scores']:
    lo, hi = s['range']
    assert min(lo, hi) <= s['level'] <= max(lo, hi), s
    # 2 ends + 2 bisections, 2 seeds each (fewer when a level fails at its first seed)
    assert 2 <= s['runs'] <= 8, s
" && for f in stress.json stress.md stress.dat; do [ -s "$T/o/$f" ] || exit 1; done; then
  ok "stress: same scores at 1 and 2 threads, files"; else bad "stress: same scores at 1 and 2 threads, files"; fi

# The torque-limit score brackets the threshold: simulate at the level survived (every seed),
# and at the first failure (some seed falls), as the suite runs them (settle 2 s, seed s).
if python3 - "$G" "$T/s1.json" <<'PY'
import json, subprocess, sys
g, path = sys.argv[1], sys.argv[2]
s = [x for x in json.load(open(path))['scores'] if x['scenario'] == 'torque_limit'][0]
def falls(level, seed):
    out = subprocess.run([g, 'simulate', '--robot', 'hyq', '--speed', '1', '--duration', '4', '--seed', str(seed),
                          '--set', 'limits.effort_fraction=%r' % level, '--json'], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)['fell']
assert not any(falls(s['level'], k) for k in (1, 2)), s
if s['failed_at'] is not None:
    assert any(falls(s['failed_at'], k) for k in (1, 2)), s
PY
then ok "stress: the torque-limit score brackets its threshold"; else bad "stress: the torque-limit score brackets its threshold"; fi

expect_error "stress with an unknown scenario" "unknown scenario 'lava'" "$G" stress --scenarios lava --seeds 1
expect_error "stress with --params and --table" "mutually exclusive" "$G" stress --params a.json --table b.json
finish
