#!/usr/bin/env bash
# gaitlab bench: a short run of both cases prints sane figures: the simulated time asked for, a
# positive real-time factor consistent with sim_time / wall_time, steps/s = sim_time / step /
# wall_time, and 2 right-hand-side evaluations per tick for the default integrator
# (semi-explicit Euler at 0.5 ms under a 1 ms control tick: two steps of one evaluation each).
# usage: bench_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

if "$G" bench --duration 0.2 --json >"$T/bench.json" &&
   json_has "$T/bench.json" robot integrator step build_type contact stand trot_pattern stand_rtf trot_pattern_rtf &&
   python3 -c "
import json, math; d = json.load(open('$T/bench.json'))
assert d['robot'] == 'hyq' and d['integrator'] == 'semi_explicit_euler' and d['step'] == 0.0005, d
for case in ('stand', 'trot_pattern'):
    c = d[case]
    assert c['status'] == 'ok' and not c['fell'], (case, c)
    assert abs(c['sim_time'] - 0.2) < 1e-9 and c['wall_time'] > 0, (case, c)
    assert c['rtf'] > 0 and abs(c['rtf'] - c['sim_time'] / c['wall_time']) < 1e-9 * c['rtf'], (case, c)
    assert abs(c['steps_per_second'] - c['sim_time'] / d['step'] / c['wall_time']) < 1e-6 * c['steps_per_second'], (case, c)
    assert c['evals_per_tick'] == 2, (case, c)
    assert d[case + '_rtf'] == c['rtf']"; then
  ok "bench --json"; else bad "bench --json"; fi

# a 1 ms step: one step and one evaluation per tick
check "bench at sim.step = 1 ms: 1 evaluation per tick" bash -c "'$G' bench --duration 0.2 --set sim.step=0.001 --json |
  python3 -c \"
import json,sys; d=json.load(sys.stdin)
assert d['step'] == 0.001 and d['stand']['evals_per_tick'] == 1 and d['trot_pattern']['evals_per_tick'] == 1, d\""

# the text form names both cases
check "bench text" bash -c "'$G' bench --duration 0.1 | grep -qi 'stand' && '$G' bench --duration 0.1 | grep -qi 'trot'"
expect_error "bench --compare with an unknown integrator" "no_such_integrator" "$G" bench --duration 0.1 --compare no_such_integrator
finish
