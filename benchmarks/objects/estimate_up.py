#!/usr/bin/env python3
"""Up direction of a fused indoor mesh, and the rotation that makes it +z.

usage: estimate_up.py MESH.ply ROUGH_UP OUT_TRANSFORM.txt   (ROUGH_UP: x, -x, y, -y, z or -z)

For datasets whose world frame is not gravity-aligned (7-Scenes: the first camera's frame, y roughly
down), map_objects' boxes need a z-up world (docs/tools/map_objects.md, step 5). The floor, table
tops and counters are the horizontal surfaces of a room: the area-weighted mean of the face normals
within 30 deg of ROUGH_UP, refined twice with the normals within 10 deg of the estimate, is the up
direction. OUT_TRANSFORM.txt is a 4x4 rigid transform (io/transform_io.h, fuse_tsdf / map_objects
--transform) rotating the world so that this direction becomes +z (the smallest such rotation).
Reads binary little-endian PLYs with float x y z first and a 'list uchar int' face element, as
fuse_tsdf writes them."""
import math
import struct
import sys

SIZES = {"float": 4, "uchar": 1, "int": 4, "uint": 4, "double": 8, "ushort": 2, "short": 2, "char": 1}


def read_ply(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    if "format binary_little_endian 1.0" not in header:
        sys.exit(f"{path}: expected a binary little-endian PLY")
    nv = nf = 0
    vprops, element = [], None
    for line in header:
        t = line.split()
        if t[:1] == ["element"]:
            element = t[1]
            if element == "vertex":
                nv = int(t[2])
            elif element == "face":
                nf = int(t[2])
        elif t[:1] == ["property"] and element == "vertex":
            vprops.append(t[1])
    if vprops[:3] != ["float"] * 3:
        sys.exit(f"{path}: expected float x y z as the first vertex properties")
    stride = sum(SIZES[p] for p in vprops)
    verts = [struct.unpack_from("<3f", data, end + i * stride) for i in range(nv)]
    faces, pos = [], end + nv * stride
    for _ in range(nf):
        n = data[pos]
        faces.append(struct.unpack_from(f"<{n}i", data, pos + 1))
        pos += 1 + 4 * n
    return verts, faces


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def unit(a):
    n = math.sqrt(dot(a, a))
    return (a[0] / n, a[1] / n, a[2] / n)


def mean_normal(normals, up, max_deg):
    c = math.cos(math.radians(max_deg))
    s = [0.0, 0.0, 0.0]
    for n in normals:  # n: 2 x area along the face normal
        a = math.sqrt(dot(n, n))
        if a > 0 and dot(n, up) > c * a:
            for k in range(3):
                s[k] += n[k]
    return unit(s)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    verts, faces = read_ply(sys.argv[1])
    axis = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
    name = sys.argv[2]
    sign = -1.0 if name.startswith("-") else 1.0
    rough = tuple(sign * v for v in axis[name.lstrip("+-")])
    normals = [cross(sub(verts[f[1]], verts[f[0]]), sub(verts[f[2]], verts[f[0]])) for f in faces if len(f) == 3]
    up = mean_normal(normals, rough, 30)
    for _ in range(2):
        up = mean_normal(normals, up, 10)
    # Rodrigues: the rotation taking `up` to +z.
    z = (0.0, 0.0, 1.0)
    v, c = cross(up, z), dot(up, z)
    s = math.sqrt(dot(v, v))
    if s < 1e-12:
        r = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] if c > 0 else [[1, 0, 0], [0, -1, 0], [0, 0, -1]]
    else:
        k = unit(v)
        ang = math.atan2(s, c)
        K = [[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]
        K2 = [[sum(K[i][m] * K[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
        r = [[(1 if i == j else 0) + math.sin(ang) * K[i][j] + (1 - math.cos(ang)) * K2[i][j] for j in range(3)]
             for i in range(3)]
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, dot(up, rough)))))
    print(f"up {up[0]:.4f} {up[1]:.4f} {up[2]:.4f} ({tilt:.1f} deg from {name})")
    with open(sys.argv[3], "w") as out:
        for i in range(3):
            out.write(" ".join(f"{r[i][j]:.9f}" for j in range(3)) + " 0\n")
        out.write("0 0 0 1\n")


if __name__ == "__main__":
    main()
