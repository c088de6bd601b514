"""Small helpers shared by the URDF generators in tools/ (gen_robots.py, gen_chain.py).

Every number that ends up in a URDF passes through `num`, so the files are written with the
shortest decimal that round-trips (Python's repr), and `-0.0` is never printed.
"""

import math
import struct

HALF_PI = math.pi / 2.0


def num(x):
    """Shortest round-trip decimal for x, without a negative zero."""
    x = float(x)
    if x == 0.0:
        return "0"
    s = repr(float(f"{x:.15g}"))
    if s.endswith(".0"):
        s = s[:-2]
    return s


def vec(values):
    return " ".join(num(v) for v in values)


def origin(xyz=(0, 0, 0), rpy=(0, 0, 0)):
    if all(v == 0 for v in rpy):
        return f'<origin xyz="{vec(xyz)}"/>'
    return f'<origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>'


# Inertia tensors about the centre of mass of uniform solids, in the solid's own axes.

def box_inertia(m, x, y, z):
    """Uniform solid box with edge lengths x, y, z: I = m/12 (b^2 + c^2) per axis."""
    return (m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0)


def cylinder_inertia(m, r, length, axis="z"):
    """Uniform solid cylinder of radius r: m r^2 / 2 about its axis, m (3 r^2 + L^2) / 12 across."""
    along = m * r * r / 2.0
    across = m * (3.0 * r * r + length * length) / 12.0
    return {
        "x": (along, across, across),
        "y": (across, along, across),
        "z": (across, across, along),
    }[axis]


def check_inertia(ixx, iyy, izz, name=""):
    """Principal moments: positive and satisfying the triangle inequality."""
    assert ixx > 0 and iyy > 0 and izz > 0, name
    assert ixx + iyy >= izz and iyy + izz >= ixx and izz + ixx >= iyy, name


def inertial(mass, com, diag, rpy=(0, 0, 0), offdiag=(0, 0, 0), name=""):
    check_inertia(*diag, name=name)
    ixx, iyy, izz = diag
    ixy, ixz, iyz = offdiag
    return (
        "    <inertial>\n"
        f"      {origin(com, rpy)}\n"
        f'      <mass value="{num(mass)}"/>\n'
        f'      <inertia ixx="{num(ixx)}" ixy="{num(ixy)}" ixz="{num(ixz)}" '
        f'iyy="{num(iyy)}" iyz="{num(iyz)}" izz="{num(izz)}"/>\n'
        "    </inertial>\n"
    )


def geometry_xml(kind, **kw):
    if kind == "box":
        return f'<box size="{vec(kw["size"])}"/>'
    if kind == "cylinder":
        return f'<cylinder radius="{num(kw["radius"])}" length="{num(kw["length"])}"/>'
    if kind == "sphere":
        return f'<sphere radius="{num(kw["radius"])}"/>'
    if kind == "mesh":
        scale = kw.get("scale")
        s = f' scale="{scale}"' if scale is not None else ""
        return f'<mesh filename="{kw["filename"]}"{s}/>'
    raise ValueError(kind)


def collision(kind, xyz=(0, 0, 0), rpy=(0, 0, 0), name=None, **kw):
    n = f' name="{name}"' if name else ""
    return (
        f"    <collision{n}>\n"
        f"      {origin(xyz, rpy)}\n"
        f"      <geometry>{geometry_xml(kind, **kw)}</geometry>\n"
        "    </collision>\n"
    )


def visual(kind, xyz=(0, 0, 0), rpy=(0, 0, 0), **kw):
    return (
        "    <visual>\n"
        f"      {origin(xyz, rpy)}\n"
        f"      <geometry>{geometry_xml(kind, **kw)}</geometry>\n"
        "    </visual>\n"
    )


def link(name, body=""):
    if not body:
        return f'  <link name="{name}"/>\n'
    return f'  <link name="{name}">\n{body}  </link>\n'


def joint(name, jtype, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=(0, 0, 1),
          limit=None, mimic=None, raw_axis=None):
    """`axis=None` writes no <axis> element; `raw_axis` writes the given text verbatim."""
    lines = [f'  <joint name="{name}" type="{jtype}">',
             f'    <parent link="{parent}"/>',
             f'    <child link="{child}"/>',
             f"    {origin(xyz, rpy)}"]
    if raw_axis is not None:
        lines.append(f'    <axis xyz="{raw_axis}"/>')
    elif axis is not None and jtype != "fixed":
        lines.append(f'    <axis xyz="{vec(axis)}"/>')
    if limit is not None:
        attrs = " ".join(f'{k}="{num(v)}"' for k, v in limit.items())
        lines.append(f"    <limit {attrs}/>")
    if mimic is not None:
        lines.append(f'    <mimic joint="{mimic[0]}" multiplier="{num(mimic[1])}" offset="{num(mimic[2])}"/>')
    lines.append("  </joint>")
    return "\n".join(lines) + "\n"


def robot(name, parts, comment=""):
    head = '<?xml version="1.0"?>\n'
    if comment:
        head += f"<!-- {comment} -->\n"
    return head + f'<robot name="{name}">\n' + "".join(parts) + "</robot>\n"


def binary_stl_box(path, lo, hi):
    """Write a closed, outward-oriented 12-triangle binary STL of the box [lo, hi]."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    # Counter-clockwise seen from outside.
    quads = [((0, 3, 2, 1), (0, 0, -1)), ((4, 5, 6, 7), (0, 0, 1)),
             ((0, 1, 5, 4), (0, -1, 0)), ((2, 3, 7, 6), (0, 1, 0)),
             ((1, 2, 6, 5), (1, 0, 0)), ((0, 4, 7, 3), (-1, 0, 0))]
    tris = []
    for (a, b, c, d), n in quads:
        tris.append((n, v[a], v[b], v[c]))
        tris.append((n, v[a], v[c], v[d]))
    header = b"multipoint finger box (tools/gen_robots.py)".ljust(80, b" ")
    with open(path, "wb") as f:
        f.write(header)
        f.write(struct.pack("<I", len(tris)))
        for n, p, q, r in tris:
            f.write(struct.pack("<12fH", *n, *p, *q, *r, 0))
