#!/usr/bin/env bash
# gaitlab info: the JSON keys of the robot summary and the numbers of the shipped robots.
# usage: info_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"

# HyQ: 6 base + 12 joint mobilities, its mass as the sum of the URDF's <mass> values, 4 feet
HYQ_MASS=$(python3 -c "
import re; print(sum(float(m) for m in re.findall(r'<mass\s+value=\"([^\"]+)\"', open('$REF/hyq/hyq.urdf').read())))")
if "$G" info --json >"$T/info.json" && json_has "$T/info.json" robot mass dofs joints feet &&
   python3 -c "
import json; d=json.load(open('$T/info.json'))
assert d['dofs']==18 and abs(d['mass']-$HYQ_MASS)<1e-9 and len(d['joints'])==12 and len(d['feet'])==4
j=d['joints'][0]; assert set(['name','type','lower','upper','effort','velocity'])<=set(j)
assert set(['link','radius'])<=set(d['feet'][0])"; then ok "info --json"; else bad "info --json"; fi

check "info --fixed-base" bash -c "'$G' info --fixed-base --json | python3 -c \"import json,sys; assert json.load(sys.stdin)['dofs']==12\""
check "info anymal_b" bash -c "'$G' info --urdf '$REF/anymal_b/anymal_b.urdf' --json | python3 -c \"
import json,sys; d=json.load(sys.stdin); assert d['dofs']==18 and len(d['feet'])==4\""

# A one-link inline robot: 6 mobilities, no joints, the four spheres as feet.
write_test_robots
check "info of an inline sled" bash -c "'$G' info --urdf '$T/sled.urdf' --json | python3 -c \"
import json,sys; d=json.load(sys.stdin)
assert d['dofs']==6 and d['joints']==[] and abs(d['mass']-10)<1e-12 and len(d['feet'])==4, d
assert all(abs(f['radius']-0.02)<1e-12 for f in d['feet'])\""
finish
