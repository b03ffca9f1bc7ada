#!/usr/bin/env bash
# End-to-end checks of the gaitlab CLI: JSON keys of the interface, one-line errors with a
# non-zero exit for bad input, and a physical sanity check of `contact rest`.
# usage: cli_test.sh GAITLAB_BINARY SOURCE_DIR
set -u
G=$1
SRC=$2
REF=$SRC/data/robots
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }

json_has() {  # file key...
  python3 - "$@" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
missing = [k for k in sys.argv[2:] if k not in d]
sys.exit(1 if missing else 0)
PY
}

# info: keys and numbers
if "$G" info --json >"$T/info.json" && json_has "$T/info.json" robot mass dofs joints feet &&
   python3 -c "
import json; d=json.load(open('$T/info.json'))
assert d['dofs']==18 and abs(d['mass']-84.756)<1e-9 and len(d['joints'])==12 and len(d['feet'])==4
j=d['joints'][0]; assert set(['name','type','lower','upper','effort','velocity'])<=set(j)
assert set(['link','radius'])<=set(d['feet'][0])"; then ok "info --json"; else bad "info --json"; fi

if "$G" info --fixed-base --json | python3 -c "import json,sys; assert json.load(sys.stdin)['dofs']==12"; then
  ok "info --fixed-base"; else bad "info --fixed-base"; fi
if "$G" info --urdf "$REF/anymal_b/anymal_b.urdf" --json | python3 -c "import json,sys; d=json.load(sys.stdin); assert d['dofs']==18 and len(d['feet'])==4"; then
  ok "info anymal_b"; else bad "info anymal_b"; fi

# bad input: one line on stderr naming the culprit, non-zero exit, no crash
expect_error() {  # name pattern cmd...
  local name=$1 pat=$2
  shift 2
  "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  if [ $rc -ne 0 ] && [ $rc -lt 128 ] && [ "$(wc -l <"$T/err")" -eq 1 ] && grep -q "$pat" "$T/err"; then
    ok "$name"
  else
    bad "$name (rc=$rc: $(cat "$T/err"))"
  fi
}
expect_error "missing urdf" "nope.urdf" "$G" info --urdf "$T/nope.urdf"
echo '<robot name="x"><link name="a"></robot>' >"$T/broken.urdf"
expect_error "malformed urdf" "broken.urdf" "$G" info --urdf "$T/broken.urdf"
sed 's/<mass value="2.93"/<mass value="-2.93"/' "$SRC/data/robots/hyq/hyq.urdf" >"$T/negmass.urdf"
expect_error "negative mass" "hipassembly" "$G" info --urdf "$T/negmass.urdf"
expect_error "unknown foot link" "no_such_foot" "$G" info --foot-links no_such_foot
expect_error "unknown parameter" "contact.stifness" "$G" contact rest --set contact.stifness=1
expect_error "non-physical parameter" "contact.stiffness" "$G" contact rest --set contact.stiffness=-5
expect_error "NaN parameter" "contact.dissipation" "$G" contact rest --set contact.dissipation=nan
expect_error "unknown joint" "lf_knee" "$G" dynamics --joint lf_knee=0,0,0

# dynamics: a named joint's torque is reported for every joint
if "$G" dynamics --fixed-base --joint lf_kfe_joint=-1.5,0,0 --json | python3 -c "
import json,sys; d=json.load(sys.stdin); assert len(d['tau'])==12 and abs(d['tau']['lf_kfe_joint'])>0.1"; then
  ok "dynamics"; else bad "dynamics"; fi

# learn: a tiny run writes its outputs; policy.json runs in simulate; an existing checkpoint
# without --resume is refused; --resume of a finished run gives the same policy
L="$T/learn"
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
expect_error "learn resume with other settings" "other settings" "$G" learn --speed 1 --updates 3 --rollouts 4 \
  --episode 2.5 --out "$L" --quiet --resume --set learn.settle=1.5 --set learn.validate=0

# table: two tiny learning runs, the speed model and the table; evaluate scores the RCF default 6
TT="$T/table"
TSET=(--set learn.updates=1 --set learn.rollouts=2 --set learn.episode=2.5 --set learn.settle=1.5 --set learn.validate=0)
if "$G" table --speeds 0.5:1.0:0.5 --quiet --json --out "$TT" "${TSET[@]}" >"$T/table.json" &&
   for f in model.json gait_table.json gait_table.csv table.json policies/speed_0.50/policy.json \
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
expect_error "bad speed list" "LAST must be" "$G" table --speeds 1.0:0.5:0.25 --out "$T/t2"

# contact rest: total normal force = weight (0.5%)
if "$G" contact rest --json >"$T/rest.json" && json_has "$T/rest.json" weight total_normal_force feet settled &&
   python3 -c "
import json; d=json.load(open('$T/rest.json'))
assert abs(d['total_normal_force']-d['weight'])<0.005*d['weight'] and d['settled']
assert all(set(['link','normal_force','penetration'])<=set(f) for f in d['feet'])"; then
  ok "contact rest"; else bad "contact rest"; fi

# config file (YAML) overrides a default
printf 'contact:\n  stiffness: 2.0e7\n' >"$T/c.yaml"
if "$G" contact rest --config "$T/c.yaml" --json | python3 -c "
import json,sys; d=json.load(sys.stdin); p=d['feet'][0]['penetration']; assert 0.0012<p<0.0016, p"; then
  ok "config yaml"; else bad "config yaml"; fi

# fit: speed model over synthetic policies (smooth in speed), gait table, simulate from the table
mkdir -p "$T/pol" "$T/one"
python3 - "$T/pol" <<'PY'
import json, math, os, sys
for v in [0.3, 0.6, 0.9, 1.2, 1.5]:
    d, f = 0.6 - 0.1 * v, 1.5 + 0.3 * v
    p = {"speed": v, "meta": {"by": "cli_test"},
         "wcpg": {"H": 0.10 + 0.02 * math.sin(v), "L": v * d / f, "d": d, "f": f, "V": v, "substeps": 5},
         "gains": {"kp_kfe": [300 - 80 * v + 60 * v * math.sin(math.pi * i / 4) for i in range(8)],
                   "kd_kfe": [6 + v] * 8, "kp_roll": 2000 + 200 * v}}
    os.makedirs(os.path.join(sys.argv[1], "v%.1f" % v))
    json.dump(p, open(os.path.join(sys.argv[1], "v%.1f" % v, "policy.json"), "w"))
PY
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
if "$G" simulate --table "$T/table.json" --speed 0.8 --duration 0.5 --json | python3 -c "
import json,sys; d=json.load(sys.stdin); assert d['status']=='ok' and not d['fell'] and abs(d['commanded_speed']-0.8)<1e-2, d  # V = GP mean of V = v"; then
  ok "simulate --table"; else bad "simulate --table"; fi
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

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
