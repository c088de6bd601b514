#!/usr/bin/env python3
"""Write obstacle meshes for the geometry crate's tests and the paper's planar scenarios.

    python3 tools/gen_meshes.py     # robots/meshes/pillar.stl

pillar.stl: a closed box pillar of 0.1 x 0.1 x 0.3 m, centred on its own origin
(x, y in [-0.05, 0.05], z in [-0.15, 0.15]), standing along z so that it crosses the
XY plane in which the planar arms (planar8, planar3) move at z = 0. Each of the six
faces is split into a 6 x 6 grid of quads, two triangles each: 6 * 36 * 2 = 432
triangles, all counter-clockwise seen from outside (outward normals). Chosen here (not
from the paper, which gives no obstacle geometry); a scenario places it with `xyz`/`rpy`.

Binary STL, little-endian: 80-byte header, u32 triangle count, then per triangle the
normal and three vertices as f32 and a zero u16 attribute. Deterministic: rerunning
leaves the file byte-identical.
"""

import os
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PILLAR_HALF = (0.05, 0.05, 0.15)  # half extents [m]
PILLAR_GRID = 6  # quads per face edge


def box_grid_triangles(half, n):
    """Triangles (normal, a, b, c) of the box [-half, half], each face an n x n grid."""
    tris = []
    # Each face: the fixed axis, its sign, and the two in-face axes (u, v) ordered so that
    # u x v points outward (counter-clockwise seen from outside).
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u_axis, v_axis = (axis + 1) % 3, (axis + 2) % 3
            if sign < 0:
                u_axis, v_axis = v_axis, u_axis
            normal = [0.0, 0.0, 0.0]
            normal[axis] = sign

            def point(i, j):
                p = [0.0, 0.0, 0.0]
                p[axis] = sign * half[axis]
                p[u_axis] = -half[u_axis] + 2.0 * half[u_axis] * i / n
                p[v_axis] = -half[v_axis] + 2.0 * half[v_axis] * j / n
                return tuple(p)

            for i in range(n):
                for j in range(n):
                    a, b = point(i, j), point(i + 1, j)
                    c, d = point(i + 1, j + 1), point(i, j + 1)
                    tris.append((tuple(normal), a, b, c))
                    tris.append((tuple(normal), a, c, d))
    return tris


def write_binary_stl(path, tris, header):
    with open(path, "wb") as f:
        f.write(header.ljust(80, b" ")[:80])
        f.write(struct.pack("<I", len(tris)))
        for n, a, b, c in tris:
            f.write(struct.pack("<12fH", *n, *a, *b, *c, 0))


def main():
    path = os.path.join(ROOT, "robots", "meshes", "pillar.stl")
    tris = box_grid_triangles(PILLAR_HALF, PILLAR_GRID)
    write_binary_stl(path, tris, b"multipoint pillar 0.1 x 0.1 x 0.3 m (tools/gen_meshes.py)")
    print(f"{os.path.relpath(path, ROOT)}: {len(tris)} triangles")


if __name__ == "__main__":
    main()
