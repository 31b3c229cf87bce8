"""det J identically zero at exactly known orientations: an independent check in exact rationals.

For each case the robot's coordinates are read from its TOML file as the floats they are (every
float is an exact rational), Q is an exact rational rotation, and det J (rows [l_i, (Q b_i) x l_i])
is evaluated with Python's Fraction at a few positions, by Gaussian elimination. Writes
data/reference/det_zero.json: per case, whether det J vanished at every sampled position.
Sampled positions only show zeros at those points; a polynomial of degree <= 3 per coordinate is
zero iff it vanishes on a 4x4x4 grid, which is what is sampled here.
"""
import json
import os
import tomllib
from fractions import Fraction as F

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def legs_of(path):
    with open(path, "rb") as f:
        r = tomllib.load(f)
    return [([F(float(v)) for v in l["base"]], [F(float(v)) for v in l["platform"]]) for l in r["legs"]]


def det(m):
    m = [row[:] for row in m]
    n, d = len(m), F(1)
    for i in range(n):
        p = next((r for r in range(i, n) if m[r][i] != 0), None)
        if p is None:
            return F(0)
        if p != i:
            m[i], m[p], d = m[p], m[i], -d
        d *= m[i][i]
        for r in range(i + 1, n):
            f = m[r][i] / m[i][i]
            for c in range(i, n):
                m[r][c] -= f * m[i][c]
    return d


def det_j(legs, q, p):
    rows = []
    for a, b in legs:
        u = [sum(q[r][k] * b[k] for k in range(3)) for r in range(3)]
        l = [p[k] + u[k] - a[k] for k in range(3)]
        c = [u[1] * l[2] - u[2] * l[1], u[2] * l[0] - u[0] * l[2], u[0] * l[1] - u[1] * l[0]]
        rows.append(l + c)
    return det(rows)


IDENTITY = [[F(1), F(0), F(0)], [F(0), F(1), F(0)], [F(0), F(0), F(1)]]
RZ90 = [[F(0), F(-1), F(0)], [F(1), F(0), F(0)], [F(0), F(0), F(1)]]
# A rational rotation (3-4-5 about x), to show the similar hexagons are singular off identity.
RX345 = [[F(1), F(0), F(0)], [F(0), F(3, 5), F(-4, 5)], [F(0), F(4, 5), F(3, 5)]]
GRID = [(F(x), F(y), F(z)) for x in range(4) for y in range(4) for z in range(4)]


def main():
    hexagons = os.path.join(ROOT, "robots", "similar-hexagons.toml")
    cases = [
        ("table4-identity", os.path.join(ROOT, "robots", "table4.toml"), IDENTITY, [0, 0, 0]),
        ("table4-psi90", os.path.join(ROOT, "robots", "table4.toml"), RZ90, [0, 0, 90]),
        ("similar-hexagons-identity", hexagons, IDENTITY, [0, 0, 0]),
        ("similar-hexagons-rx345", hexagons, RX345, None),
    ]
    out = []
    for name, path, q, euler in cases:
        legs = legs_of(path)
        zero = all(det_j(legs, q, p) == 0 for p in GRID)
        out.append({"case": name, "robot": os.path.relpath(path, ROOT), "euler": euler,
                    "identically_zero": zero})
        print(name, zero)
    with open(os.path.join(ROOT, "data", "reference", "det_zero.json"), "w") as f:
        json.dump({"method": "exact rationals (fractions.Fraction) on the grid {0,1,2,3}^3", "cases": out}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
