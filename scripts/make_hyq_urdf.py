#!/usr/bin/env python3
"""Writes data/robots/hyq/hyq.urdf, gaitlab's built-in HyQ, from the published HyQ parameters.

Numbers: IIT DLS hyq-description (current xacro; data/robots/hyq/PROVENANCE.md):
trunk 58.96 kg, legs HAA-HFE 0.08 m, HFE-KFE 0.35 m, KFE-foot 0.341 m, foot sphere 0.02175 m,
joint limits per leg type, 150 Nm / 12 rad/s, damping 0.1 Nm s/rad. Every joint turns about
its local z axis; legs point straight down at q = 0.  Geometry for collision/visual is
primitive (only the foot spheres are used for contact).
"""
import math
import sys

HALF_PI = math.pi / 2
DEG = math.pi / 180

TRUNK = dict(mass=58.96, com=(0.01, 0.0, 0.00358),
             inertia=(1.5725937, 8.5015928, 9.1954911, 0.028375, -0.203139, -0.004462))
HIP_X, HIP_Y = 0.3735, 0.207
L_HIP, L_THIGH, L_SHANK, R_FOOT = 0.08, 0.35, 0.341, 0.02175
EFFORT, VELOCITY, DAMPING = 150.0, 12.0, 0.1

LEGS = [  # name, front?, left?
    ("lf", True, True), ("rf", True, False), ("lh", False, True), ("rh", False, False)]


def f(x):
    return repr(round(x, 12))


def inertial(mass, com, ixx, iyy, izz, ixy, ixz, iyz):
    return (f'    <inertial>\n      <origin xyz="{f(com[0])} {f(com[1])} {f(com[2])}"/>\n'
            f'      <mass value="{f(mass)}"/>\n'
            f'      <inertia ixx="{f(ixx)}" iyy="{f(iyy)}" izz="{f(izz)}" ixy="{f(ixy)}" '
            f'ixz="{f(ixz)}" iyz="{f(iyz)}"/>\n    </inertial>\n')


def joint(name, parent, child, xyz, rpy, lower, upper):
    return (f'  <joint name="{name}" type="revolute">\n'
            f'    <origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="{f(rpy[0])} {f(rpy[1])} {f(rpy[2])}"/>\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n    <axis xyz="0 0 1"/>\n'
            f'    <limit effort="{f(EFFORT)}" velocity="{f(VELOCITY)}" lower="{f(lower)}" upper="{f(upper)}"/>\n'
            f'    <dynamics damping="{f(DAMPING)}" friction="0"/>\n  </joint>\n')


def leg(name, front, left):
    # Reflection flags of the xacro: hip COM z mirrors with r_h, thigh/shank with r_f.
    r_h = 1 if (front and left) or (not front and not left) else -1
    r_f = 1 if front else -1
    out = [f'  <!-- {name.upper()} leg -->\n']
    hip_rpy = (0, HALF_PI, math.pi) if left else (0, HALF_PI, 0)
    out.append(joint(f"{name}_haa_joint", "trunk", f"{name}_hipassembly",
                     (HIP_X if front else -HIP_X, HIP_Y if left else -HIP_Y, 0), hip_rpy,
                     -70 * DEG, 25 * DEG))
    out.append(f'  <link name="{name}_hipassembly">\n' +
               inertial(2.93, (0.04263, 0.0, 0.16931 * r_h), 0.05071, 0.05486, 0.00571,
                        -4e-5 * r_h, -0.00159 * r_h, -5e-5) + '  </link>\n')
    hfe_lim = (-50 * DEG, 70 * DEG) if front else (-70 * DEG, 50 * DEG)
    out.append(joint(f"{name}_hfe_joint", f"{name}_hipassembly", f"{name}_upperleg",
                     (L_HIP, 0, 0), (HALF_PI if left else -HALF_PI, 0, 0), *hfe_lim))
    out.append(f'  <link name="{name}_upperleg">\n' +
               inertial(2.638, (0.15074, -0.02625 * r_f, 0.0), 0.00368, 0.02719, 0.02811,
                        -0.00302 * r_f, 1e-4 * r_f, 2e-5) + '  </link>\n')
    kfe_lim = (-140 * DEG, -20 * DEG) if front else (20 * DEG, 140 * DEG)
    out.append(joint(f"{name}_kfe_joint", f"{name}_upperleg", f"{name}_lowerleg",
                     (L_THIGH, 0, 0), (0, 0, 0), *kfe_lim))
    out.append(f'  <link name="{name}_lowerleg">\n' +
               inertial(0.881, (0.1254, 4e-5 * r_f, -1e-4 * r_f), 0.00047, 0.01256, 0.01233,
                        6e-5 * r_f, -1e-5 * r_f, 0.0) + '  </link>\n')
    out.append(f'  <joint name="{name}_foot_joint" type="fixed">\n'
               f'    <origin xyz="{f(L_SHANK)} 0 0" rpy="{f(HALF_PI)} 0 {f(-HALF_PI)}"/>\n'
               f'    <parent link="{name}_lowerleg"/>\n    <child link="{name}_foot"/>\n  </joint>\n')
    out.append(f'  <link name="{name}_foot">\n    <collision>\n'
               f'      <geometry><sphere radius="{f(R_FOOT)}"/></geometry>\n    </collision>\n  </link>\n')
    return "".join(out)


def main():
    t = TRUNK
    text = ['<?xml version="1.0"?>\n',
            '<!-- gaitlab built-in HyQ, written by scripts/make_hyq_urdf.py (do not edit by hand).\n'
            '     Parameters of the IIT DLS hyq-description model (Apache-2.0): total 84.756 kg. -->\n',
            '<robot name="hyq">\n  <link name="trunk">\n',
            inertial(t["mass"], t["com"], *t["inertia"]), '  </link>\n']
    for name, front, left in LEGS:
        text.append(leg(name, front, left))
    # Nominal standing posture (hyq-description default pose), read by gaitlab's loader.
    text.append('  <gaitlab>\n')
    for name, front, _ in LEGS:
        for j, q in (("haa", -0.2), ("hfe", 0.75 if front else -0.75), ("kfe", -1.5 if front else 1.5)):
            text.append(f'    <home joint="{name}_{j}_joint" position="{q}"/>\n')
    text.append('  </gaitlab>\n')
    text.append('</robot>\n')
    path = sys.argv[1] if len(sys.argv) > 1 else "data/robots/hyq/hyq.urdf"
    with open(path, "w") as fh:
        fh.write("".join(text))


if __name__ == "__main__":
    main()
