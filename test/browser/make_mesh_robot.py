#!/usr/bin/env python3
"""Writes a copy of a URDF whose root link is drawn by an STL mesh and every thigh-like link (the
first moving link below each hip) by a COLLADA mesh, both written here (boxes of the link's
capsule size), under OUT/meshes/, named as package://gaitlab_test/meshes/...: a robot with mesh
files that exist, for the replay page's mesh path. Prints the number of mesh visuals written."""
import struct
import sys
import xml.etree.ElementTree as ET


def box_triangles(sx, sy, sz):
    x, y, z = sx / 2, sy / 2, sz / 2
    v = [(-x, -y, -z), (x, -y, -z), (x, y, -z), (-x, y, -z), (-x, -y, z), (x, -y, z), (x, y, z), (-x, y, z)]
    faces = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5),
             (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    return v, faces


def write_stl(path, size):
    v, faces = box_triangles(*size)
    with open(path, "wb") as f:
        f.write(b"gaitlab test box".ljust(80, b" "))
        f.write(struct.pack("<I", len(faces)))
        for a, b, c in faces:
            f.write(struct.pack("<3f", 0, 0, 0))
            for k in (a, b, c):
                f.write(struct.pack("<3f", *v[k]))
            f.write(b"\0\0")


def write_dae(path, size):
    v, faces = box_triangles(*size)
    pos = " ".join("%g %g %g" % p for p in v)
    idx = " ".join("%d %d %d" % f for f in faces)
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="box" name="box"><mesh>
      <source id="box-pos"><float_array id="box-pos-array" count="24">{pos}</float_array>
        <technique_common><accessor source="#box-pos-array" count="8" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
      <triangles count="12"><input semantic="VERTEX" source="#box-vtx" offset="0"/><p>{idx}</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene"><node id="box-node"><instance_geometry url="#box"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""")


def main():
    src, out_dir = sys.argv[1], sys.argv[2]
    import os
    os.makedirs(os.path.join(out_dir, "meshes"), exist_ok=True)
    tree = ET.parse(src)
    robot = tree.getroot()
    joints = robot.findall("joint")
    children = {j.find("child").get("link") for j in joints}
    root = next(l for l in robot.findall("link") if l.get("name") not in children)
    parent_of = {j.find("child").get("link"): j.find("parent").get("link") for j in joints}
    moving = {j.find("child").get("link") for j in joints if j.get("type") != "fixed"}
    # The second moving link of each chain from the root (the thigh of a HAA-HFE-KFE leg).
    def depth(link):
        d = 0
        while link in parent_of:
            if link in moving:
                d += 1
            link = parent_of[link]
        return d
    thighs = [l for l in robot.findall("link") if l.get("name") in moving and depth(l.get("name")) == 2]
    count = 0

    def add_visual(link, filename, scale="1 1 1"):
        for v in link.findall("visual"):
            link.remove(v)
        vis = ET.SubElement(link, "visual")
        ET.SubElement(vis, "origin", xyz="0 0 0", rpy="0 0 0")
        geo = ET.SubElement(vis, "geometry")
        ET.SubElement(geo, "mesh", filename="package://gaitlab_test/meshes/" + filename, scale=scale)

    write_stl(os.path.join(out_dir, "meshes", "trunk.stl"), (0.6, 0.3, 0.12))
    add_visual(root, "trunk.stl")
    count += 1
    write_dae(os.path.join(out_dir, "meshes", "thigh.dae"), (0.05, 0.05, 0.3))
    for l in thighs:
        add_visual(l, "thigh.dae")
        count += 1
    tree.write(os.path.join(out_dir, "robot.urdf"))
    print(count)


if __name__ == "__main__":
    main()
