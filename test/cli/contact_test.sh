#!/usr/bin/env bash
# gaitlab contact rest|drop|slope against closed forms, on HyQ and on inline robots:
#   rest:  the feet carry the weight; each sphere of a sled sinks to the Hertz depth of its load,
#          d = (3 F / (4 E sqrt(R)))^(2/3), F = m g / 4 (E = contact.stiffness, the ground rigid);
#   drop:  a ball bounces with the Hunt-Crossley restitution of its impact speed (the separable
#          contact ODE, as in test/plant/test_contact.cpp), and its first apex is e^2 h;
#   slope: a sled sticks below the friction angle atan(mu_s) and slides above it with the
#          inclined-plane acceleration g (sin theta - mu_d cos theta).
# usage: contact_test.sh GAITLAB_BINARY SOURCE_DIR
G=$1 SRC=$2
source "$(dirname "$0")/lib.sh"
write_test_robots

# contact rest: total normal force = weight (0.5%)
if "$G" contact rest --json >"$T/rest.json" && json_has "$T/rest.json" weight total_normal_force feet settled &&
   python3 -c "
import json; d=json.load(open('$T/rest.json'))
assert abs(d['total_normal_force']-d['weight'])<0.005*d['weight'] and d['settled']
assert all(set(['link','normal_force','penetration'])<=set(f) for f in d['feet'])"; then
  ok "contact rest"; else bad "contact rest"; fi

# config file (YAML) overrides a default
printf 'contact:\n  stiffness: 2.0e7\n' >"$T/c.yaml"
check "config yaml" bash -c "'$G' contact rest --config '$T/c.yaml' --json | python3 -c \"
import json,sys; d=json.load(sys.stdin); p=d['feet'][0]['penetration']; assert 0.0012<p<0.0016, p\""

# sled at rest: 4 x 24.525 N, each at the Hertz depth (0.5%), for two stiffnesses
for E in 1e7 4e7; do
  check "contact rest: sled at the Hertz depth, E=$E" bash -c "'$G' contact rest --urdf '$T/sled.urdf' --set contact.stiffness=$E --json |
    python3 -c \"
import json, math, sys; d=json.load(sys.stdin)
m, g, R, E = 10.0, 9.81, 0.02, $E
F = m*g/4; depth = (3*F/(4*E*math.sqrt(R)))**(2.0/3)
assert d['settled'] and len(d['feet'])==4, d
assert abs(d['weight']-m*g) < 1e-9*m*g and abs(d['total_normal_force']-m*g) < 0.005*m*g, d
for f in d['feet']:
    assert abs(f['normal_force']-F) < 0.005*F and abs(f['penetration']-depth) < 0.005*depth, (f, F, depth)\""
done

# ball drop from 5 cm with c = 0.2 s/m: e solves u - ln(1+u) = -u e - ln(1 - u e), u = 1.5 c v_in.
# The closed form leaves gravity out of the contact: a stiff ground (E = 1e9 Pa, a ~1 ms contact)
# makes its impulse g T / v_in ~ 1% of the impact's, and rkm at 1e-8 removes integration error.
check "contact drop: Hunt-Crossley restitution of a ball" bash -c "'$G' contact drop --urdf '$T/ball.urdf' --height 0.05 \
    --set contact.dissipation=0.2 --set contact.stiffness=1e9 --set sim.integrator=rkm --set sim.accuracy=1e-8 \
    --duration 0.3 --json | python3 -c \"
import json, math, sys; d=json.load(sys.stdin)
h, c = 0.05, 0.2
v = math.sqrt(2*9.81*h); u = 1.5*c*v; target = u - math.log1p(u); lo, hi = 0.0, 1.0
for _ in range(200):
    w = 0.5*(lo+hi)
    if -w - math.log1p(-w) < target: lo = w
    else: hi = w
e = 0.5*(lo+hi)/u
assert d['status']=='ok' and d['drop_height']==h, d
assert abs(d['restitution']-e) < 0.01*e, (d['restitution'], e)
assert abs(d['apex_heights'][0] - e*e*h) < 0.02*e*e*h, (d['apex_heights'], e*e*h)
assert all(b < a for a, b in zip(d['apex_heights'], d['apex_heights'][1:])), d['apex_heights']\""

# HyQ drop from 10 cm: the legs absorb it (no bounce above the drop height); energy never grows
# by more than 1% of m g h over a tick
check "contact drop: HyQ" bash -c "'$G' contact drop --height 0.1 --duration 0.5 --json | python3 -c \"
import json,sys; d=json.load(sys.stdin)
assert d['status']=='ok' and all(a < 0.1 for a in d['apex_heights']), d
assert d['max_energy_increase'] < 0.01*84.7*9.81*0.1, d\""

# sled on a slope: mu_s = 1 (friction angle 45 deg), mu_d = 0.8
check "contact slope: a sled sticks at 36 deg" bash -c "'$G' contact slope --urdf '$T/sled.urdf' --angle 36 --json | python3 -c \"
import json,sys; d=json.load(sys.stdin)
assert d['status']=='ok' and d['angle_deg']==36 and abs(d['slide_distance']) < 1e-3, d\""
check "contact slope: a sled slides at 50 deg with g (sin - mu_d cos)" bash -c "'$G' contact slope --urdf '$T/sled.urdf' \
    --angle 50 --duration 1 --json | python3 -c \"
import json, math, sys; d=json.load(sys.stdin)
th = math.radians(50); a = 9.81*(math.sin(th) - 0.8*math.cos(th))
assert d['status']=='ok' and abs(d['mean_acceleration']-a) < 0.03*a, (d, a)
assert d['slide_distance'] > 0.5*0.5*a*0.8**2, d\""
finish
