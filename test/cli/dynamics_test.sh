#!/usr/bin/env bash
# gaitlab dynamics: joint torques of inverse dynamics, against statics written out by hand.
# usage: dynamics_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

# a named joint's torque is reported for every joint
check "dynamics" bash -c "'$G' dynamics --fixed-base --joint lf_kfe_joint=-1.5,0,0 --json | python3 -c \"
import json,sys; d=json.load(sys.stdin); assert len(d['tau'])==12 and abs(d['tau']['lf_kfe_joint'])>0.1\""

# Linearity in the acceleration at rest: tau(qdd) - tau(0) = M_jj qdd for the joint alone, so the
# increments for qdd = 1 and qdd = 2 are in the ratio 1:2 (and non-zero: M_jj > 0).
for a in 0 1 2; do
  "$G" dynamics --fixed-base --joint lf_kfe_joint=-1.5,0,$a --json >"$T/a$a.json" || bad "dynamics qdd=$a"
done
check "dynamics is affine in the acceleration" python3 -c "
import json; t=[json.load(open('$T/a%d.json' % a))['tau']['lf_kfe_joint'] for a in (0, 1, 2)]
d1, d2 = t[1]-t[0], t[2]-t[0]
assert d1 > 0 and abs(d2 - 2*d1) < 1e-9*abs(d2), t"
finish
