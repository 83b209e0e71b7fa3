#!/usr/bin/env python3
"""Writes the synthetic measured roads shipped in scenarios/roads/ (deterministic: the same
bytes on every run, whatever the machine; its own PRNG, no library random numbers).

    python3 scripts/make_roads.py            # writes scenarios/roads/pave.crg and haul_road.csv
    python3 scripts/make_roads.py --check    # fails if the shipped files differ from what it writes

- pave.crg: ASAM OpenCRG, KRBI (big-endian float32, 80-byte records, the last padded with
  NaN), written from the OpenCRG user manual's format description. A SYNTHETIC pavé like a
  proving ground's Belgian block: 100 m, 1 m wide (11 long sections, v = -0.5 ... 0.5 m,
  0.1 m apart), cross sections every 1 cm. Granite setts 0.16 m long (along the road) and
  0.14 m wide in courses across the road, each course offset by half a sett; each sett's top
  is set at a random height (uniform +-7 mm) and domed (4 mm crown); joints 2 cm wide,
  14 mm deep with rounded edges; the bed under them settled in long waves (an ISO 8608
  class D spectrum, Gd(n0) = 1024e-6 m3, between 0.1 and 1 cycle/m).
- haul_road.csv: a SYNTHETIC quarry haul road, 1 km at 5 cm spacing (distance_m,
  elevation_mm): ISO 8608 class D for its first 500 m (Gd(n0) = 1024e-6 m3) and class E
  after it (4096e-6 m3), each a sum of sinusoids at n = k*0.002 cycle/m (0.012-2.83 cycle/m) with
  amplitudes sqrt(2*Gd(n)*dn) and random phases; a 1.5 % grade and a 0.8 m mean elevation
  (both removed by suspviz, as a grade is not a bump); six potholes (cosine dips 40-110 mm
  deep, 0.6-1.4 m long).

Needs only the Python standard library.
"""

import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "scenarios", "roads")


class SplitMix64:
    """splitmix64: a small, fully specified generator (the same numbers everywhere)."""

    def __init__(self, seed):
        self.s = seed & 0xFFFFFFFFFFFFFFFF

    def next(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
        return z ^ (z >> 31)

    def uniform(self):
        return (self.next() >> 11) / float(1 << 53)


def pave():
    dx, length = 0.01, 100.0
    rows = int(round(length / dx)) + 1
    vs = [round(-0.5 + 0.1 * k, 3) for k in range(11)]
    sett_l, sett_w, joint, depth, crown, spread = 0.16, 0.14, 0.02, 0.014, 0.004, 0.007
    rng = SplitMix64(20261215)
    courses = int(length / sett_l) + 2
    across = int(1.4 / sett_w) + 2
    heights = [[(2 * rng.uniform() - 1) * spread for _ in range(across)] for _ in range(courses)]
    # The settled bed: ISO 8608 class D (Gd(n0) = 1024e-6 m3) between 0.1 and 1 cycle/m.
    bed = []
    for k in range(10, 101):
        n = 0.01 * k
        bed.append((2 * math.pi * n, math.sqrt(2 * 1024e-6 * (n / 0.1) ** -2 * 0.01), 2 * math.pi * rng.uniform()))
    bed_z = [sum(a * math.sin(w * i * dx + p) for w, a, p in bed) for i in range(rows)]

    def z(x, v):
        c = int(x // sett_l)
        u = x - c * sett_l  # along the sett
        offset = 0.5 * sett_w if c % 2 else 0.0
        y = v + 0.7 + offset
        s = int(y // sett_w)
        w = y - s * sett_w  # across the sett
        # Distance into the sett from its nearest joint edge, along and across.
        half = 0.5 * joint
        da = min(u, sett_l - u) - half
        dc = min(w, sett_w - w) - half
        d = min(da, dc)
        if d <= 0.0:
            return -depth
        top = heights[c][s]
        # Dome over the sett's face, 0 at its edges.
        fa = 1 - (2 * (u - 0.5 * sett_l) / (sett_l - joint)) ** 2
        fc = 1 - (2 * (w - 0.5 * sett_w) / (sett_w - joint)) ** 2
        dome = crown * max(fa, 0.0) * max(fc, 0.0)
        # Rounded edge: a quarter circle of 5 mm from the joint's bottom to the face.
        r = 0.005
        if d < r:
            edge = -depth + (depth + top) * math.sqrt(1 - (1 - d / r) ** 2)
            return min(edge, top + dome)
        return top + dome

    z_sections = [[z(i * dx, v) + bed_z[i] for i in range(rows)] for v in vs]
    comment = [
        "SYNTHETIC pave (Belgian block) written by scripts/make_roads.py of suspviz:",
        "granite setts 0.16 m x 0.14 m in staggered courses, tops +-7 mm random with a",
        "4 mm crown, joints 20 mm wide and 14 mm deep, on a bed settled like an ISO 8608",
        "class D road (wavelengths 1-10 m). Not a measured road.",
        "100 m long, 1 m wide (11 long sections, 0.1 m apart), cross sections every 1 cm.",
    ]
    head = "$CT\n" + "".join(c + "\n" for c in comment)
    head += "$ROAD_CRG\n"
    head += "REFERENCE_LINE_START_U   = 0.0\n"
    head += "REFERENCE_LINE_END_U     = %.2f\n" % ((rows - 1) * dx)
    head += "REFERENCE_LINE_INCREMENT = %.2f\n" % dx
    head += "LONG_SECTION_V_RIGHT     = %.2f\n" % vs[0]
    head += "LONG_SECTION_V_LEFT      = %.2f\n" % vs[-1]
    head += "LONG_SECTION_V_INCREMENT = 0.10\n"
    head += "$\n$KD_Definition\n#:KRBI\n"
    for k, v in enumerate(vs):
        head += "D:long section %d,m\n" % (k + 1)
    head += "$\n" + "$" * 80 + "\n"
    values = []
    for i in range(rows):
        for s in z_sections:
            values.append(s[i])
    while (len(values) * 4) % 80:
        values.append(float("nan"))
    return head.encode("ascii") + struct.pack(">%df" % len(values), *values)


def haul_road():
    dx, length = 0.05, 1000.0
    rows = int(round(length / dx)) + 1
    rng = SplitMix64(8608)
    n0, dn = 0.1, 0.002
    ks = range(6, 1416)  # n = k·0.002: 0.012 ... 2.83 cycle/m
    parts = []
    for gd in (1024e-6, 4096e-6):
        sines = []
        for k in ks:
            n = k * dn
            a = math.sqrt(2 * gd * (n / n0) ** -2 * dn)
            sines.append((2 * math.pi * n, a, 2 * math.pi * rng.uniform()))
        parts.append(sines)
    potholes = [(120.0, 0.9, 0.060), (265.0, 0.6, 0.040), (540.0, 1.4, 0.110), (610.0, 1.0, 0.075), (780.0, 0.8, 0.090), (905.0, 1.2, 0.065)]
    lines = ["# SYNTHETIC quarry haul road written by scripts/make_roads.py of suspviz (not a measured road):",
             "# ISO 8608 class D to 500 m, class E after it, 1.5 % grade, six potholes. Spacing 5 cm.",
             "distance_m,elevation_mm"]
    # Blend the two classes over 10 m around 500 m so the join is no step.
    for i in range(rows):
        x = i * dx
        t = min(max((x - 495.0) / 10.0, 0.0), 1.0)
        zd = sum(a * math.sin(w * x + p) for w, a, p in parts[0]) if t < 1 else 0.0
        ze = sum(a * math.sin(w * x + p) for w, a, p in parts[1]) if t > 0 else 0.0
        z = (1 - t) * zd + t * ze
        for s, l, h in potholes:
            if s <= x < s + l:
                z -= h * 0.5 * (1 - math.cos(2 * math.pi * (x - s) / l))
        z += 0.8 + 0.015 * x
        lines.append("%.2f,%.3f" % (x, z * 1e3))
    return ("\n".join(lines) + "\n").encode("ascii")


def main():
    check = "--check" in sys.argv[1:]
    os.makedirs(OUT, exist_ok=True)
    bad = []
    for name, make in (("pave.crg", pave), ("haul_road.csv", haul_road)):
        data = make()
        path = os.path.join(OUT, name)
        if check:
            with open(path, "rb") as f:
                if f.read() != data:
                    bad.append(name)
        else:
            with open(path, "wb") as f:
                f.write(data)
            print("wrote", os.path.relpath(path), len(data), "bytes")
    if bad:
        sys.exit("differs from what scripts/make_roads.py writes: " + ", ".join(bad))


if __name__ == "__main__":
    main()
