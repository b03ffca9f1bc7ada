#!/usr/bin/env bash
# gaitlab fit: the speed model over synthetic policies (smooth in speed, so leave-one-out errors
# are small), the gait table it writes (JSON rows every 0.05 m/s from 0 to 2.1, CSV), plots, a
# simulation from the table, and refusals of too few or duplicate policies.
# usage: fit_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

mkdir -p "$T/one"
write_synthetic_policies "$T/pol" "v%.1f"
if "$G" fit --policies "$T/pol" --out "$T/model.json" --table-json "$T/table.json" --table-csv "$T/table.csv" --json \
     >"$T/fit.json" && json_has "$T/fit.json" groups parameters learned_speeds model &&
   python3 -c "
import json; d=json.load(open('$T/fit.json')); t=json.load(open('$T/table.json'))
assert [g['group'] for g in d['groups']]==['wcpg','kp','kd','trunk'] and len(d['parameters'])==57
assert all(p['loo_relative']<0.05 for p in d['parameters']), [p for p in d['parameters'] if p['loo_relative']>=0.05]
assert t['learned_speeds']==[0.3,0.6,0.9,1.2,1.5] and len(t['rows'])==43 and t['rows'][20]['speed']==1.0
r=t['rows'][20]; assert not r['extrapolated'] and abs(r['wcpg']['d']['mean']-0.5)<1e-3 and r['wcpg']['d']['sd']>=0
assert t['rows'][0]['extrapolated'] and t['rows'][42]['extrapolated']
assert len(r['profiles']['kp_kfe']['mean'])==64
lines=open('$T/table.csv').read().splitlines(); assert len(lines)==44 and lines[0].startswith('speed,extrapolated,H,H_sd')
assert json.load(open('$T/model.json'))['format']=='gaitlab-speed-model'"; then
  ok "fit"; else bad "fit"; fi
# V = GP mean of V = v
check "simulate --table" bash -c "'$G' simulate --table '$T/table.json' --speed 0.8 --duration 0.5 --json | python3 -c \"
import json,sys; d=json.load(sys.stdin); assert d['status']=='ok' and not d['fell'] and abs(d['commanded_speed']-0.8)<1e-2, d\""
if "$G" fit --policies "$T/pol" --out "$T/model.json" --plots "$T/plots" >/dev/null 2>"$T/plots.err" &&
   [ ! -e "$T/plots/gait_table.gp" ] && [ -s "$T/plots/kp_kfe_surface.dat" ] && [ -s "$T/plots/wcpg.dat" ] &&
   { ! command -v gnuplot >/dev/null || { [ -s "$T/plots/kp_kfe_surface.png" ] && [ -s "$T/plots/wcpg_vs_speed.png" ]; }; }; then
  ok "fit --plots"; else bad "fit --plots ($(cat "$T/plots.err"))"; fi
cp "$T/pol/v0.3/policy.json" "$T/one/a.json"
expect_error "fit with one policy" "$T/one" "$G" fit --policies "$T/one" --out "$T/m1.json"
cp "$T/pol/v0.6/policy.json" "$T/one/b.json"
sed -i 's/"speed": 0.6/"speed": 0.3/' "$T/one/b.json"
expect_error "fit with duplicate speeds" "b.json" "$G" fit --policies "$T/one" --out "$T/m1.json"
expect_error "simulate --table outside the grid" "2.5 m/s" "$G" simulate --table "$T/table.json" --speed 2.5
expect_error "simulate --table with --params" "mutually exclusive" "$G" simulate --table "$T/table.json" --params "$T/one/a.json"
finish
