#!/usr/bin/env python3
"""Reference link-obstacle signed distances from coal, written as a JSON fixture.

    python3 -m venv /tmp/coalref && /tmp/coalref/bin/pip install -r tools/requirements-geometry.txt
    /tmp/coalref/bin/python tools/coal_reference.py        # from the repository root

Writes crates/geometry/tests/fixtures/coal_distances.json: for every pair of a link part
kind (box, sphere, cylinder, capsule, and the convex hull of a Franka Panda collision
mesh) and an obstacle kind (box, sphere, cylinder, capsule, and two closed convex meshes:
a UV sphere and the same Panda collision mesh), seeded random poses a few centimetres
apart or overlapping, with coal's signed distance (GJK, EPA when they overlap) and its
witness points. Both meshes are convex and closed, which the geometry crate treats as
solids; coal gets them as `Convex` (their hull), so penetrating cases are signed on both
sides. The Panda mesh is closed but not convex (a 0.46 mm dent, measured below): for the
crate a surface, and for coal its triangle BVH; only separated poses are kept for it
(coal's BVH traversal does not find the deepest triangle of a crossing part: see below). As a link part it is its convex hull on both sides. The Panda meshes come from the pinned example-robot-data wheel (not committed);
the fixture carries the vertices and triangles of the one it uses (link4: 152 vertices,
300 triangles), so the Rust test needs no download.

Conventions: SI units; a part's pose is `translation (q) * Rz(yaw) Ry(pitch) Rx(roll)`
(the URDF rpy of its <collision> origin, on a probe link moved by three prismatic joints);
an obstacle's pose is its xyz and URDF rpy; cylinders and capsules along their z axis,
`length` the cylindrical part; boxes by full side lengths. The UV sphere is the crate's
`ObstacleShape::uv_sphere(radius, stacks, slices)`, rebuilt here with the same formula.

coal's tolerances are set to 1e-12 (GJK) and 1e-12 (EPA, at most 1000 iterations); the
script checks that each answer's witness points lie |distance| apart before writing and
stops if one does not. Deterministic for the pinned versions.
"""

import hashlib
import json
import math
import os
import struct
import sys

import numpy as np
import coal

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "geometry", "tests", "fixtures", "coal_distances.json")
SEED = 9
CASES_PER_PAIR = 5


def panda_dir():
    """The Panda collision meshes of the installed example-robot-data wheel."""
    p = os.path.join(sys.prefix, "lib", f"python{sys.version_info.major}.{sys.version_info.minor}",
                     "site-packages", "cmeel.prefix", "share", "example-robot-data", "robots",
                     "panda_description", "meshes", "collision")
    if not os.path.isdir(p):
        sys.exit(f"example-robot-data's Panda collision meshes not found at {p}")
    return p


def read_stl(path):
    """Binary STL -> welded (vertices, triangles), f32 coordinates kept exactly."""
    data = open(path, "rb").read()
    n = struct.unpack_from("<I", data, 80)[0]
    index, vertices, triangles = {}, [], []
    for k in range(n):
        base = 84 + 50 * k + 12
        tri = []
        for i in range(3):
            v = struct.unpack_from("<3f", data, base + 12 * i)
            if v not in index:
                index[v] = len(vertices)
                vertices.append(v)
            tri.append(index[v])
        triangles.append(tri)
    return vertices, triangles, hashlib.sha256(data).hexdigest()


def uv_sphere(radius, stacks, slices):
    v = [(0.0, 0.0, radius)]
    for i in range(1, stacks):
        theta = math.pi * i / stacks
        for j in range(slices):
            phi = 2 * math.pi * j / slices
            v.append((radius * math.sin(theta) * math.cos(phi),
                      radius * math.sin(theta) * math.sin(phi),
                      radius * math.cos(theta)))
    v.append((0.0, 0.0, -radius))
    return v


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def transform(xyz, rpy):
    t = coal.Transform3s()
    t.setRotation(rpy_matrix(*rpy))
    t.setTranslation(np.array(xyz, dtype=float))
    return t


def convex(points):
    pts = np.array(points, dtype=float)
    vec = coal.StdVec_Vec3s()
    for p in pts:
        vec.append(p)
    # "Qt": qhull's triangulated output (no merged facets).
    return coal.Convex.convexHull(vec, False, "Qt")


def concavity(mesh):
    """Largest height of a neighbour triangle's far corner above a triangle's plane [m]
    (0 for a convex closed mesh; outward orientation taken from the enclosed volume)."""
    v = np.array(mesh["vertices"], dtype=float)
    t = mesh["triangles"]
    directed = {(tri[k], tri[(k + 1) % 3]): f for f, tri in enumerate(t) for k in range(3)}
    volume = sum(np.dot(v[a], np.cross(v[b], v[c])) for a, b, c in t) / 6
    worst = 0.0
    for tri in t:
        a, b, c = v[tri]
        n = np.cross(b - a, c - a)
        n *= np.sign(volume) / np.linalg.norm(n)
        for k in range(3):
            other = t[directed[(tri[(k + 1) % 3], tri[k])]]
            far = [i for i in other if i not in (tri[k], tri[(k + 1) % 3])][0]
            worst = max(worst, float(n @ (v[far] - a)))
    return worst


def surface(mesh):
    """A mesh as coal's triangle BVH (a surface)."""
    v = np.array(mesh["vertices"], dtype=float)
    t = np.array(mesh["triangles"], dtype=int)
    m = coal.BVHModelOBBRSS()
    m.beginModel(len(t), len(v))
    m.addVertices(v)
    m.addTriangles(t)
    m.endModel()
    return m


def uv_sphere_triangles(stacks, slices):
    """The triangles of `ObstacleShape::uv_sphere`, same order and orientation."""
    ring = lambda i, j: 1 + (i - 1) * slices + j % slices  # noqa: E731
    tris = [[0, ring(1, j), ring(1, j + 1)] for j in range(slices)]
    for i in range(1, stacks - 1):
        for j in range(slices):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            tris += [[a, c, d], [a, d, b]]
    south = 1 + (stacks - 1) * slices
    tris += [[south, ring(stacks - 1, j + 1), ring(stacks - 1, j)] for j in range(slices)]
    return tris


def coal_shape(desc, meshes, part=False):
    k = desc["kind"]
    if k == "box":
        return coal.Box(*desc["size"])
    if k == "sphere":
        return coal.Sphere(desc["radius"])
    if k == "cylinder":
        return coal.Cylinder(desc["radius"], desc["length"])
    if k == "capsule":
        return coal.Capsule(desc["radius"], desc["length"])
    if k == "mesh":
        m = meshes[desc["mesh"]]
        # A link part is its hull; an obstacle that is a solid for the crate (closed and
        # convex) too, any other obstacle mesh a surface (coal's triangle BVH).
        return convex(m["vertices"]) if part or m["solid"] else surface(m)
    raise ValueError(k)


def extent(desc, meshes):
    """Half size of a shape's bounding box, roughly (to place pairs near each other)."""
    k = desc["kind"]
    if k == "box":
        return 0.5 * max(desc["size"])
    if k == "sphere":
        return desc["radius"]
    if k in ("cylinder", "capsule"):
        return 0.5 * desc["length"] + desc["radius"]
    v = np.array(meshes[desc["mesh"]]["vertices"])
    return float(np.max(np.linalg.norm(v - v.mean(axis=0), axis=1)))


def centre(desc, meshes):
    if desc["kind"] == "mesh":
        return np.array(meshes[desc["mesh"]]["vertices"]).mean(axis=0)
    return np.zeros(3)


def main():
    d = panda_dir()
    meshes = {}
    for name in ["link4"]:
        v, t, sha = read_stl(os.path.join(d, name + ".stl"))
        meshes["panda_" + name] = {"source": f"example-robot-data 6.0.0 robots/panda_description/meshes/collision/{name}.stl",
                                   "sha256": sha, "vertices": [list(map(float, p)) for p in v], "triangles": t,
                                   # Closed, but 0.46 mm from convex (a dent): a surface.
                                   "solid": False}
    sphere = uv_sphere(0.08, 8, 16)
    # Its vertices are rebuilt by the Rust test from the same formula: not written.
    meshes["uv_sphere"] = {"source": "ObstacleShape::uv_sphere(0.08, 8, 16)", "vertices": [list(p) for p in sphere],
                           "triangles": uv_sphere_triangles(8, 16), "radius": 0.08, "stacks": 8, "slices": 16,
                           "solid": True}
    parts = [
        {"kind": "box", "size": [0.08, 0.05, 0.12]},
        {"kind": "sphere", "radius": 0.04},
        {"kind": "cylinder", "radius": 0.035, "length": 0.15},
        {"kind": "capsule", "radius": 0.03, "length": 0.1},
        {"kind": "mesh", "mesh": "panda_link4"},
    ]
    obstacles = [
        {"kind": "box", "size": [0.2, 0.1, 0.3]},
        {"kind": "sphere", "radius": 0.06},
        {"kind": "cylinder", "radius": 0.05, "length": 0.25},
        {"kind": "capsule", "radius": 0.04, "length": 0.2},
        {"kind": "mesh", "mesh": "uv_sphere"},
        {"kind": "mesh", "mesh": "panda_link4"},
    ]
    dent = concavity(meshes["panda_link4"])
    if not 4e-4 < dent < 5e-4:
        sys.exit(f"panda link4's concavity changed: {dent}")

    def request():
        # A fresh request per query, so no answer depends on a guess another query left.
        req = coal.DistanceRequest()
        req.gjk_tolerance = 1e-12
        req.epa_tolerance = 1e-12
        req.epa_max_iterations = 1000
        req.enable_signed_distance = True
        return req

    surfaces = {name: surface(m) for name, m in meshes.items()}
    checked = 0
    rng = np.random.default_rng(SEED)
    cases = []
    for part in parts:
        for obst in obstacles:
            a, b = coal_shape(part, meshes, part=True), coal_shape(obst, meshes)
            reach = extent(part, meshes) + extent(obst, meshes)
            kept = 0
            while kept < CASES_PER_PAIR:
                part_rpy = list(rng.uniform(-math.pi, math.pi, 3))
                obst_rpy = list(rng.uniform(-math.pi, math.pi, 3))
                obst_xyz = list(rng.uniform(-0.2, 0.2, 3))
                direction = rng.normal(size=3)
                direction /= np.linalg.norm(direction)
                # Centres between 0.5 and 1.3 reaches apart: overlapping to a few cm off.
                gap = reach * rng.uniform(0.5, 1.3)
                ta = transform([0, 0, 0], part_rpy)
                tb = transform(obst_xyz, obst_rpy)
                # Place the part's frame so its shape's centre sits `gap` from the obstacle's.
                ca = rpy_matrix(*part_rpy) @ centre(part, meshes)
                cb = rpy_matrix(*obst_rpy) @ centre(obst, meshes) + np.array(obst_xyz)
                part_xyz = list(cb + direction * gap - ca)
                ta = transform(part_xyz, part_rpy)
                res = coal.DistanceResult()
                dist = coal.distance(a, ta, b, tb, request(), res)
                p1, p2 = np.array(res.getNearestPoint1()), np.array(res.getNearestPoint2())
                if obst["kind"] == "mesh" and not meshes[obst["mesh"]]["solid"] and dist <= 0:
                    # Across a surface: coal's BVH traversal was seen to stop before the
                    # deepest triangle (-0.01312 m where the deepest per-triangle depth,
                    # by separating axes over each triangle, is -0.01731 m); the crate's
                    # own tests check these cases against that brute force instead.
                    continue
                if abs(np.linalg.norm(p2 - p1) - abs(dist)) > 1e-9:
                    sys.exit(f"coal witnesses disagree with its distance: {part} {obst} {dist}")
                if obst["kind"] == "mesh" and meshes[obst["mesh"]]["solid"] and dist > 0:
                    # Separated from a convex mesh: its hull's distance is its surface's,
                    # which coal computes on another path (BVH over triangles).
                    other = coal.distance(a, ta, surfaces[obst["mesh"]], tb, request(), coal.DistanceResult())
                    if abs(other - dist) > 1e-9:
                        sys.exit(f"coal's hull and surface disagree: {part} {obst}: {dist} vs {other}")
                    checked += 1
                kept += 1
                cases.append({
                    "part": part, "part_xyz": part_xyz, "part_rpy": part_rpy,
                    "obstacle": obst, "obstacle_xyz": obst_xyz, "obstacle_rpy": obst_rpy,
                    "distance": float(dist), "point_part": list(map(float, p1)),
                    "point_obstacle": list(map(float, p2)),
                })
    del meshes["uv_sphere"]["vertices"]
    del meshes["uv_sphere"]["triangles"]

    def rounded(x):
        # 15 significant digits: below f64's 17, far below every tolerance compared.
        if isinstance(x, float):
            return float(f"{x:.15g}")
        if isinstance(x, list):
            return [rounded(y) for y in x]
        if isinstance(x, dict):
            return {k: rounded(v) for k, v in x.items()}
        return x

    cases = rounded(cases)
    out = {
        "generator": "tools/coal_reference.py",
        "versions": {"coal": coal.__version__ if hasattr(coal, "__version__") else "3.0.3",
                     "example-robot-data": "6.0.0", "numpy": np.__version__},
        "tolerances": {"gjk": 1e-12, "epa": 1e-12},
        "meshes": meshes,
        "cases": cases,
    }
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w") as f:
        json.dump(out, f, indent=None, separators=(",", ":"))
        f.write("\n")
    pen = sum(1 for c in cases if c["distance"] < 0)
    print(f"{len(cases)} cases ({pen} penetrating; {checked} separated mesh cases cross-checked "
          f"against coal's triangle BVH) -> {os.path.relpath(OUT, ROOT)}")


if __name__ == "__main__":
    main()
