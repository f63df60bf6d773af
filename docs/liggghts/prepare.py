#!/usr/bin/env python3
"""Inputs of the LIGGGHTS side of the comparison (compare.sh), from dustsim's own files.

  prepare.py fan drum.stl drum-ends-fan.stl
      The drum's two end discs as fans of triangles from the centre to the shell's rim
      vertices (binary STL, normals into the drum), so that both codes see 96 triangles per
      end (dustsim's generated ends are rings of 2 784 small triangles, which LIGGGHTS' mesh
      neighbour list pays for at every step).
  prepare.py data particles.vtu bedN.data
      A LIGGGHTS data file (atom_style granular) of the spheres in a dustsim ParaView file:
      the same bed, at rest, in both codes.
"""
import math
import re
import struct
import sys


def read_stl(path):
    data = open(path, "rb").read()
    (n,) = struct.unpack("<I", data[80:84])
    triangles = []
    for i in range(n):
        v = struct.unpack("<12f", data[84 + 50 * i : 84 + 50 * i + 48])
        triangles.append([v[3:6], v[6:9], v[9:12]])
    return triangles


def write_stl(path, triangles):
    out = bytearray(b"drum ends as fans".ljust(80, b" "))
    out += struct.pack("<I", len(triangles))
    for a, b, c in triangles:
        u = [b[k] - a[k] for k in range(3)]
        w = [c[k] - a[k] for k in range(3)]
        n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        length = math.sqrt(sum(x * x for x in n))
        out += struct.pack("<12fH", *[x / length for x in n], *a, *b, *c, 0)
    open(path, "wb").write(out)


def fan(shell_path, out_path):
    vertices = [v for t in read_stl(shell_path) for v in t]
    length = max(v[0] for v in vertices)
    triangles = []
    for x, inward in [(0.0, 1.0), (length, -1.0)]:
        rim = sorted(
            {(v[1], v[2]) for v in vertices if abs(v[0] - x) < 1e-6},
            key=lambda p: math.atan2(p[1], p[0]),
        )
        for i, a in enumerate(rim):
            b = rim[(i + 1) % len(rim)]
            # Counter-clockwise seen from +x: the normal is +x (into the drum at x = 0).
            pa, pb = (x, a[0], a[1]), (x, b[0], b[1])
            triangles.append([(x, 0.0, 0.0), pa, pb] if inward > 0 else [(x, 0.0, 0.0), pb, pa])
    write_stl(out_path, triangles)
    print(f"wrote {out_path} ({len(triangles)} triangles)")


def data(vtu_path, out_path):
    text = open(vtu_path).read()
    points = re.search(r"<Points>\s*<DataArray[^>]*>(.*?)</DataArray>", text, re.S).group(1).split()
    radius = re.search(r'Name="radius"[^>]*>(.*?)</DataArray>', text, re.S)
    xyz = [tuple(map(float, points[i : i + 3])) for i in range(0, len(points), 3)]
    radii = [float(r) for r in radius.group(1).split()] if radius else [0.00185] * len(xyz)
    with open(out_path, "w") as f:
        f.write(f"LIGGGHTS data file: the {len(xyz)} spheres of {vtu_path}\n\n")
        f.write(f"{len(xyz)} atoms\n2 atom types\n\n")
        f.write("-0.005 0.235 xlo xhi\n-0.155 0.155 ylo yhi\n-0.155 0.155 zlo zhi\n\nAtoms\n\n")
        for i, ((x, y, z), r) in enumerate(zip(xyz, radii)):
            f.write(f"{i + 1} 1 {2 * r!r} 950 {x!r} {y!r} {z!r}\n")
    print(f"wrote {out_path} ({len(xyz)} spheres)")


if __name__ == "__main__":
    {"fan": fan, "data": data}[sys.argv[1]](*sys.argv[2:])
