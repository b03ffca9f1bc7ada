#!/usr/bin/env bash
# gaitlab bench: a short run prints sane figures for both configurations: the simulated time
# asked for, a positive real-time factor consistent with sim_time / wall_time, steps/s =
# sim_time / step / wall_time, for the default (the implicit 1 ms contact) one right-hand-side
# evaluation per tick standing and between 1 and 2 in the trot pattern (touch-down ticks split
# in two), 2 per tick for the previous default (explicit, semi-explicit Euler at 0.5 ms under a
# 1 ms control tick); the medians are the medians of the runs, and the ratio is theirs.
# usage: bench_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

if "$G" bench --duration 0.3 --repeats 3 --json >"$T/bench.json" &&
   json_has "$T/bench.json" robot build_type contact configurations given_over_explicit repeats &&
   python3 -c "
import json, statistics; d = json.load(open('$T/bench.json'))
imp, old = d['configurations']
assert d['robot'] == 'hyq' and old['integrator'] == 'semi_explicit_euler' and old['step'] == 0.0005, old
assert imp['name'] == 'given' and old['name'] == 'explicit_0.5ms', d
assert imp['step'] == 0.001 and imp['implicit_contact'] and not old['implicit_contact'], imp
for conf in (imp, old):
    for case in ('stand', 'trot_pattern'):
        c = conf[case]
        assert c['status'] == 'ok' and not c['fell'] and c['message'] == '', (case, c)
        assert abs(c['sim_time'] - 0.3) < 1e-9 and c['wall_time'] > 0, (case, c)
        assert c['rtf'] > 0 and abs(c['rtf'] - c['sim_time'] / c['wall_time']) < 1e-9 * c['rtf'], (case, c)
        assert len(conf[case + '_rtf_runs']) == 3
        assert conf[case + '_rtf'] == statistics.median(conf[case + '_rtf_runs']), conf
    assert conf['closed_loop_rtf'] == statistics.median(conf['closed_loop_rtf_runs']) > 0, conf
    assert conf['closed_loop']['status'] == 'ok' and not conf['closed_loop']['fell'], conf
s = old['stand']
assert abs(s['steps_per_second'] - s['sim_time'] / old['step'] / s['wall_time']) < 1e-6 * s['steps_per_second'], s
assert old['stand']['evals_per_tick'] == 2 and old['trot_pattern']['evals_per_tick'] == 2, old
assert 1 <= imp['stand']['evals_per_tick'] < 1.2, imp['stand']
assert 1 <= imp['trot_pattern']['evals_per_tick'] < 2, imp['trot_pattern']
r = d['given_over_explicit']
assert abs(r['closed_loop'] - imp['closed_loop_rtf'] / old['closed_loop_rtf']) < 1e-12, r"; then
  ok "bench --json"; else bad "bench --json"; fi

# the given configuration alone at a 1 ms explicit step: one step and one evaluation per tick
check "bench at sim.step = 1 ms: 1 evaluation per tick" bash -c "'$G' bench --duration 0.2 --repeats 1 --given-only --set sim.implicit_contact=false --set sim.step=0.001 --json |
  python3 -c \"
import json,sys; d=json.load(sys.stdin); c = d['configurations']
assert len(c) == 1 and c[0]['step'] == 0.001 and c[0]['stand']['evals_per_tick'] == 1, d\""

# the implicit 1 ms step on the two lighter shipped robots: ANYmal B's trot pattern diverged at
# 0.261 s (a 0.2 kg shank's foot chattering on the friction cone, 0.65 m/s per step) before cone
# feet whose slip the solve reverses were solved again on the anchor's spring-damper (plant.cpp)
for r in anymal_b solo12; do
  check "bench --robot $r: every implicit 1 ms case runs its 2 s" bash -c "'$G' bench --robot $r --duration 2 --repeats 1 --json |
    python3 -c \"
import json,sys; d=json.load(sys.stdin); imp = d['configurations'][0]
assert imp['implicit_contact'] and imp['step'] == 0.001, imp
for case in ('stand', 'trot_pattern'):
    c = imp[case]
    assert c['status'] == 'ok' and c['message'] == '' and abs(c['sim_time'] - 2) < 1e-9, (case, c)
assert imp['closed_loop']['status'] == 'ok' and not imp['closed_loop']['fell'], imp['closed_loop']\""
done

# --slip-runs: the trot pattern per configuration (and --compare integrator) with the friction
# scaled over +-0.05%; the middle of an odd count is the unscaled pattern the row reports
check "bench --slip-runs 3: spread rows, the middle run the given pattern" bash -c "'$G' bench --duration 0.6 --repeats 1 --given-only --slip-runs 3 --compare rk3 --json |
  python3 -c \"
import json,sys,statistics; d=json.load(sys.stdin); sp = d['slip_spread']
assert [s['name'] for s in sp] == ['given', 'rk3'], sp
for s, ref in zip(sp, (d['configurations'][0]['trot_pattern'], d['alternatives'][0]['trot_pattern'])):
    f = s['friction_scale']
    assert len(f) == 3 and f[1] == 1 and abs(f[0] - 0.9995) < 1e-15 and abs(f[2] - 1.0005) < 1e-15, s
    r = s['mean_stance_slip_runs']
    assert r[1] == ref['mean_stance_slip'] and s['stance_phases_runs'][1] == ref['stance_phases'], (s, ref)
    assert abs(s['mean'] - statistics.mean(r)) < 1e-15 and abs(s['sd'] - statistics.stdev(r)) < 1e-12, s
    assert s['min'] == min(r) and s['max'] == max(r) and not s['failed_or_fell'], s\""
expect_error "bench --slip-runs 0" "slip-runs" "$G" bench --duration 0.1 --repeats 1 --slip-runs 0

# The trot pattern trots on every shipped robot: scaled from HyQ's (2 Hz, 8 cm) by dynamic
# similarity, its feet lifted exactly (plant/bench.cpp), each foot leaves the ground every cycle
# (at least 4 f (T - 0.5 s) stances counted after 0.5 s; a touch-down bounce may add some) and
# the robot does not fall. The first-order lift of before gave Solo12's straight legs 3 mm (5 stances in 20 s).
for r in hyq anymal_b solo12; do
  check "bench --robot $r: the trot pattern trots (a stance per foot and cycle, no fall)" bash -c "'$G' bench --robot $r --duration 6 --repeats 1 --given-only --json |
    python3 -c \"
import json,sys; d=json.load(sys.stdin); t = d['configurations'][0]['trot_pattern']; f = d['trot_pattern']['frequency']
assert t['status'] == 'ok' and not t['fell'], t
assert t['stance_phases'] >= 4 * f * (6 - 0.5) - 4, (t['stance_phases'], f)\""
done

# the text form names the cases and the ratio
check "bench text" bash -c "'$G' bench --duration 0.1 --repeats 1 > '$T/b.txt' && grep -q 'stand_rtf' '$T/b.txt' && grep -q 'closed_loop_rtf' '$T/b.txt' && grep -q 'given / explicit_0.5ms' '$T/b.txt'"
expect_error "bench --compare with an unknown integrator" "no_such_integrator" "$G" bench --duration 0.1 --repeats 1 --compare no_such_integrator

# --compare mujoco: with MuJoCo built in, its row (the trot pattern at 1 ms, standing at
# gaitlab's penetration, not falling) and the ratios; without it, one clear error line.
if "$G" bench --duration 0.3 --repeats 2 --compare mujoco --json >"$T/mj.json" 2>"$T/mj.err"; then
  check "bench --compare mujoco" python3 -c "
import json, statistics; d = json.load(open('$T/mj.json')); m = d['mujoco']
assert m['step'] == 0.001 and not m['fell'] and m['trot_pattern_rtf'] > 0, m
assert abs(m['penetration'] - m['target_penetration']) < 0.02 * m['target_penetration'], m
assert m['trot_pattern_rtf'] == statistics.median(m['trot_pattern_rtf_runs']) and len(m['trot_pattern_rtf_runs']) == 2, m
for c in d['configurations']:
    assert abs(m['gaitlab_over_mujoco'][c['name']] - c['trot_pattern_rtf'] / m['trot_pattern_rtf']) < 1e-12, m"
else
  check "bench --compare mujoco without MuJoCo: one clear line" bash -c "[ \$(wc -l < '$T/mj.err') -eq 1 ] && grep -q 'built without MuJoCo' '$T/mj.err'"
fi
finish
