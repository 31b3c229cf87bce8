"""msfs_joints.json: the MSFS of Table IV with tight passive-joint limits (a ball limited by the
joint limits, not only by the strokes), at fixed orientations.

Robot: `robots/table4-joints.toml` with both max angles set to ALPHA (9 or 10 deg): every leg
within ALPHA of e_z at the base (fixed frame) and of Q e_z at the platform. At orientation Q,
with C_i = a_i - Q b_i and x_i = c - C_i (the leg vector when the platform is at c):
  r(c) = min( min_i min(|x_i| - rho_min, rho_max - |x_i|),          strokes (closed form)
              min_i |x_i| sin(alpha - angle(x_i, e_z)),               base joints
              min_i |x_i| sin(alpha - angle(x_i, Q e_z)) )            platform joints
The distance from a point inside the cone { angle(x, v) <= alpha } (apex C_i) to its outside is
|x| sin(alpha - theta) when alpha - theta <= 90 deg (closed form; every case here has alpha < 90).
The singular surface det J = 0 is far from these balls (the certified run reports it
irrelevant), so it is left out. r* = max_c r(c), over all centres (the optimum lies well inside
the default region).

Independent method (numpy/scipy, no code shared with the Rust crate): r is 1-Lipschitz. A
branch and bound over cells (bound r(centre) + half-diagonal) from the bounding box of the outer
stroke balls proves r* <= `upper`; the best cell centre, polished by SLSQP on
max t s.t. every term >= t, gives `value` = r(c_best) <= r*. Run from the repository root:
    python3 scripts/reference/ref_msfs_joints.py
"""
import heapq
import json
import math
import os
import time
import tomllib

import numpy as np
from scipy.optimize import minimize

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "msfs_joints.json")
CASES = [
    {"id": "alpha9", "alpha": 9.0, "euler": [0.0, 0.0, 0.0]},
    {"id": "alpha10", "alpha": 10.0, "euler": [0.0, 0.0, 0.0]},
    {"id": "alpha12_tilted", "alpha": 12.0, "euler": [3.0, -2.0, 0.0]},
]
GAP = 1e-4


def rotation(euler_deg):
    phi, th, psi = np.radians(np.asarray(euler_deg, float))
    rx = np.array([[1, 0, 0], [0, np.cos(phi), -np.sin(phi)], [0, np.sin(phi), np.cos(phi)]])
    ry = np.array([[np.cos(th), 0, np.sin(th)], [0, 1, 0], [-np.sin(th), 0, np.cos(th)]])
    rz = np.array([[np.cos(psi), -np.sin(psi), 0], [np.sin(psi), np.cos(psi), 0], [0, 0, 1]])
    return rz @ ry @ rx


def load():
    with open(os.path.join(ROOT, "robots", "table4-joints.toml"), "rb") as f:
        d = tomllib.load(f)
    a = np.array([l["base"] for l in d["legs"]], float)
    b = np.array([l["platform"] for l in d["legs"]], float)
    s = np.array([l["stroke"] for l in d["legs"]], float)
    return a, b, s


def terms(c, C, s, axes, alpha):
    """All terms of r at the centres c (N, 3)."""
    out = []
    for i in range(6):
        x = c - C[i]
        n = np.linalg.norm(x, axis=1)
        out.append(n - s[i, 0])
        out.append(s[i, 1] - n)
        for v in axes[i]:
            th = np.arccos(np.clip(x @ v / n, -1.0, 1.0))
            out.append(n * np.sin(alpha - th))
    return np.stack(out, axis=1)


def r_of(c, C, s, axes, alpha):
    return terms(np.atleast_2d(c), C, s, axes, alpha).min(axis=1)


def solve(case, a, b, s):
    t0 = time.time()
    q = rotation(case["euler"])
    C = a - (q @ b.T).T
    ez = np.array([0.0, 0.0, 1.0])
    axes = [[ez, q @ ez] for _ in range(6)]
    alpha = math.radians(case["alpha"])
    lo = np.max(C - s[:, 1:2], axis=0)
    hi = np.min(C + s[:, 1:2], axis=0)
    lo[2] = max(lo[2], C[:, 2].max())
    # Branch and bound on cells (centre, half-edges).
    best, best_c = -np.inf, None
    heap = []
    mid = (lo + hi) / 2
    half = (hi - lo) / 2
    v = r_of(mid, C, s, axes, alpha)[0]
    heapq.heappush(heap, (-(v + np.linalg.norm(half)), tuple(mid), tuple(half)))
    cells = 0
    while heap:
        negb, m, h = heapq.heappop(heap)
        if -negb <= best + GAP:
            heapq.heappush(heap, (negb, m, h))
            break
        cells += 1
        m, h = np.array(m), np.array(h)
        k = int(np.argmax(h))
        h2 = h.copy()
        h2[k] /= 2
        kids = np.array([m, m])
        kids[0, k] -= h2[k]
        kids[1, k] += h2[k]
        vals = r_of(kids, C, s, axes, alpha)
        for kc, kv in zip(kids, vals):
            if kv > best:
                best, best_c = kv, kc
            bound = kv + np.linalg.norm(h2)
            if bound > best + GAP:
                heapq.heappush(heap, (-bound, tuple(kc), tuple(h2)))
    upper = max(best + GAP, -heap[0][0] if heap else best)
    # Polish: max t s.t. every term >= t.
    x0 = np.append(best_c, best)
    cons = {"type": "ineq", "fun": lambda x: terms(x[None, :3], C, s, axes, alpha)[0] - x[3]}
    res = minimize(lambda x: -x[3], x0, constraints=[cons], method="SLSQP",
                   options={"ftol": 1e-15, "maxiter": 500})
    c = res.x[:3]
    value = float(r_of(c, C, s, axes, alpha)[0])
    if value < best:
        value, c = float(best), best_c
    t = terms(c[None], C, s, axes, alpha)[0]
    names = []
    for i in range(6):
        names += [f"leg {i + 1} at rho_min", f"leg {i + 1} at rho_max",
                  f"leg {i + 1} base joint", f"leg {i + 1} platform joint"]
    active = [n for n, x in zip(names, t) if x - value < 1e-6]
    return {
        "id": case["id"], "max_angle_deg": case["alpha"], "euler_deg": case["euler"],
        "value": value, "upper": float(upper), "center": [float(x) for x in c],
        "active": active, "cells": cells, "seconds": round(time.time() - t0, 1),
    }


def main():
    a, b, s = load()
    out = {
        "units": "mm",
        "method": "1-Lipschitz branch and bound on cells (r* <= upper) and an SLSQP polish "
                  "(value = r(c) <= r*); cone distances in closed form; see ref_msfs_joints.py",
        "robot": "robots/table4-joints.toml with base_max_angle = platform_max_angle = max_angle_deg",
        "cases": [solve(c, a, b, s) for c in CASES],
    }
    with open(OUT, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
