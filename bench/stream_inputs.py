#!/usr/bin/env python3
"""Synthetic inputs for bench/stream_bench.sh: COUNT meshes in OUT (OBJ files).

Three of five are analytic primitives (boxes, UV spheres, cylinders) with sizes that vary per
object; two of five are CGAL scans (OFF files given with --scan) scaled to a largest extent of
0.05, 0.08 or 0.12 m. Scan copies at the same scale are byte-identical (the exporter treats
them as separate objects; their ids differ).
"""
import argparse
import math
import os


def write_obj(path, verts, faces):
    with open(path, "w") as f:
        f.writelines("v %.7g %.7g %.7g\n" % v for v in verts)
        f.writelines("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in faces)


def box(a, b, c):
    v = [(x, y, z) for x in (-a, a) for y in (-b, b) for z in (-c, c)]
    f = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
         (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return v, f


def sphere(r, n=16):
    v = [(0, 0, r)]
    for i in range(1, n):
        t = math.pi * i / n
        for j in range(2 * n):
            p = math.pi * j / n
            v.append((r * math.sin(t) * math.cos(p), r * math.sin(t) * math.sin(p), r * math.cos(t)))
    v.append((0, 0, -r))
    m = 2 * n
    f = []
    for j in range(m):
        f.append((0, 1 + j, 1 + (j + 1) % m))
    for i in range(n - 2):
        for j in range(m):
            a, b = 1 + i * m + j, 1 + i * m + (j + 1) % m
            f += [(a, a + m, b + m), (a, b + m, b)]
    last = len(v) - 1
    base = 1 + (n - 2) * m
    for j in range(m):
        f.append((base + j, last, base + (j + 1) % m))
    return v, f


def cylinder(r, h, n=32):
    v = [(r * math.cos(2 * math.pi * j / n), r * math.sin(2 * math.pi * j / n), z)
         for z in (-h / 2, h / 2) for j in range(n)]
    v += [(0, 0, -h / 2), (0, 0, h / 2)]
    f = []
    for j in range(n):
        k = (j + 1) % n
        f += [(j, k, n + k), (j, n + k, n + j), (2 * n, k, j), (2 * n + 1, n + j, n + k)]
    return v, f


def read_off(path):
    words = []
    with open(path) as f:
        for line in f:
            line = line.split("#")[0]
            words += line.split()
    assert words[0] == "OFF", path
    nv, nf = int(words[1]), int(words[2])
    p = 4
    verts = [tuple(float(x) for x in words[p + 3 * i:p + 3 * i + 3]) for i in range(nv)]
    p += 3 * nv
    faces = []
    for _ in range(nf):
        k = int(words[p])
        idx = [int(x) for x in words[p + 1:p + 1 + k]]
        p += 1 + k
        faces += [(idx[0], idx[i], idx[i + 1]) for i in range(1, k - 1)]
    return verts, faces


def scaled(verts, extent):
    lo = [min(v[i] for v in verts) for i in range(3)]
    hi = [max(v[i] for v in verts) for i in range(3)]
    c = [(lo[i] + hi[i]) / 2 for i in range(3)]
    s = extent / max(hi[i] - lo[i] for i in range(3))
    return [tuple((v[i] - c[i]) * s for i in range(3)) for v in verts]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("count", type=int)
    ap.add_argument("--scan", action="append", default=[])
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    scans = [(os.path.splitext(os.path.basename(s))[0], read_off(s)) for s in a.scan]
    cache = {}
    for i in range(a.count):
        kind = i % 5
        u = (i * 0.618034) % 1.0  # a size that varies per object
        path = os.path.join(a.out, "obj%05d.obj" % i)
        if kind == 0 or (kind >= 3 and not scans):
            v, f = box(0.015 + 0.02 * u, 0.02, 0.025 - 0.01 * u)
        elif kind == 1:
            v, f = sphere(0.015 + 0.02 * u)
        elif kind == 2:
            v, f = cylinder(0.012 + 0.015 * u, 0.04 + 0.05 * u)
        else:
            name, (sv, sf) = scans[(i // 5) % len(scans)]
            extent = (0.05, 0.08, 0.12)[(i // 5) % 3]
            key = (name, extent)
            if key not in cache:
                cache[key] = scaled(sv, extent)
            v, f = cache[key], sf
        write_obj(path, v, f)


if __name__ == "__main__":
    main()
