#!/usr/bin/env python3
"""Writes scenes/assets/lamps.obj and lamps.mtl: 48 small square lamps (0.16 wide, two
triangles each, facing down and a little inward) on a ring of radius 2.6 at height 2.4
about the z axis, in six emissive colours (`Ke`, no `Kd`): the many emitters of
scenes/showcase.toml. Run once: python3 scenes/assets/make_lamps.py"""
import math
import os

here = os.path.dirname(os.path.abspath(__file__))
colours = [(18, 7.5, 3), (3, 9, 18), (15, 15, 12), (18, 3, 9), (3, 15, 6), (12, 9, 18)]
with open(os.path.join(here, "lamps.mtl"), "w") as f:
    for k, (r, g, b) in enumerate(colours):
        f.write(f"newmtl lamp{k}\nKd 0 0 0\nKe {r} {g} {b}\n")
v, faces = [], []
for i in range(48):
    a = 2 * math.pi * i / 48
    c = (2.6 * math.cos(a), 2.6 * math.sin(a), 2.4)
    # The lamp's edges: along the ring, and toward the axis tilted down by 30 degrees,
    # so that its front (counter-clockwise from below) faces down and inward.
    t = (-math.sin(a) * 0.08, math.cos(a) * 0.08, 0.0)
    s = (-math.cos(a) * 0.08 * math.cos(math.pi / 6), -math.sin(a) * 0.08 * math.cos(math.pi / 6),
         0.08 * math.sin(math.pi / 6))
    base = len(v) + 1
    for su, sv in [(-1, -1), (-1, 1), (1, 1), (1, -1)]:
        v.append(tuple(c[k] + su * t[k] + sv * s[k] for k in range(3)))
    faces.append((i % len(colours), base))
with open(os.path.join(here, "lamps.obj"), "w") as f:
    f.write("# 48 lamps on a ring (scenes/assets/make_lamps.py)\nmtllib lamps.mtl\n")
    for p in v:
        f.write("v {:.6f} {:.6f} {:.6f}\n".format(*p))
    for m, b in faces:
        f.write(f"usemtl lamp{m}\nf {b} {b + 1} {b + 2}\nf {b} {b + 2} {b + 3}\n")
