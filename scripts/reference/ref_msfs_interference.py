"""msfs_interference.json: the MSFS of `robots/table4-legs.toml` (Table IV with 45 mm legs and
the leg interference check) at euler (20, 20, 0) deg, where legs 4 and 5 limit the ball.

With C_i = a_i - Q b_i the stroke term is g(c) = min_i min(|c - C_i| - rho_min, rho_max -
|c - C_i|). The interference set of legs i, j is Z_ij = { p : dist(S_i(p), S_j(p)) < D },
S_i(p) = [a_i, p + Q b_i], D = 45 mm. Its distance from c is computed here by two independent
methods that must agree:
  * directly: min |p - c| subject to segdist(p) <= D (SLSQP from several starts; the segment
    distance by case analysis, as in ref_interference.py);
  * as the distance to a union of balls: the points of the two segments at parameters s, t
    differ by (s - t) p + v(s, t), v = a_i - a_j + s (Q b_i - a_i) - t (Q b_j - a_j), so
    Z_ij is the union over s != t of the balls B(-v/(s - t), D/|s - t|), and
    dist(c, Z_ij) = min_{s,t} (|(s - t) c + v| - D)/|s - t|: a dense (s, t) grid, then L-BFGS-B.
r(c) = min(g(c), min_ij dist(c, Z_ij)); det J = 0 is far from these balls (left out, as the
certified run proves it irrelevant). r is 1-Lipschitz: a branch and bound over cells of the
centre region (bound r_grid(centre) + half-diagonal, r_grid >= r because the grid minimum is
at least the true minimum) proves r* <= `upper`; Nelder-Mead from the best cell centre gives
`value` = r(c_best) (up to the accuracy of the inner minimisation). Run from the repository
root:
    python3 scripts/reference/ref_msfs_interference.py
"""
import heapq
import json
import math
import os
import time

import numpy as np
from scipy.optimize import minimize

from ref_interference import load, rotation, segment_distance

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "msfs_interference.json")
ROBOT = "robots/table4-legs.toml"
EULER = (20.0, 20.0, 0.0)
GAP = 1e-3
GRID = np.linspace(0.0, 1.0, 61)


class Model:
    def __init__(self):
        a, b, stroke, diam = load(os.path.join(ROOT, ROBOT))
        u = (rotation(EULER) @ b.T).T
        self.a, self.u, self.stroke = a, u, stroke
        self.C = a - u
        self.pairs = [(i, j, 0.5 * (diam[i] + diam[j])) for i in range(6) for j in range(i + 1, 6)]
        S, T = np.meshgrid(GRID, GRID, indexing="ij")
        keep = S != T
        self.S, self.T = S[keep], T[keep]

    def strokes(self, c):
        n = np.linalg.norm(c - self.C, axis=1)
        return float(np.min(np.minimum(n - self.stroke[:, 0], self.stroke[:, 1] - n)))

    def v(self, i, j, s, t):
        return (self.a[i] - self.a[j] + s[..., None] * (self.u[i] - self.a[i])
                - t[..., None] * (self.u[j] - self.a[j]))

    def phi(self, i, j, D, c, s, t):
        d = s - t
        w = d[..., None] * c + self.v(i, j, s, t)
        return (np.linalg.norm(w, axis=-1) - D) / np.abs(d)

    def pair_grid(self, i, j, D, c):
        f = self.phi(i, j, D, c, self.S, self.T)
        k = int(np.argmin(f))
        return float(f[k]), (float(self.S[k]), float(self.T[k]))

    def pair_refined(self, i, j, D, c):
        g, st = self.pair_grid(i, j, D, c)
        res = minimize(lambda x: float(self.phi(i, j, D, c, np.array(x[0]), np.array(x[1]))),
                       st, method="L-BFGS-B", bounds=[(0, 1), (0, 1)],
                       options={"ftol": 1e-15, "gtol": 1e-12})
        return min(g, float(res.fun))

    def r(self, c, refined):
        f = self.pair_refined if refined else (lambda i, j, D, c: self.pair_grid(i, j, D, c)[0])
        return min(self.strokes(c), min(f(i, j, D, c) for i, j, D in self.pairs))

    def direct(self, i, j, D, c):
        """min |p - c| s.t. segdist(S_i(p), S_j(p)) <= D, from several starts."""
        def sd(p):
            p = np.atleast_2d(p)
            return float(segment_distance(self.a[i][None], p + self.u[i],
                                          self.a[j][None], p + self.u[j])[0]) - D
        best = math.inf
        rng = np.random.default_rng(1)
        for k in range(12):
            x0 = c + rng.normal(size=3) * 10.0
            res = minimize(lambda p: float(np.sum((p - c) ** 2)), x0, method="SLSQP",
                           constraints=[{"type": "ineq", "fun": lambda p: -sd(p)}],
                           options={"ftol": 1e-14, "maxiter": 300})
            if res.success and sd(res.x) <= 1e-9:
                best = min(best, float(np.linalg.norm(res.x - c)))
        return best


def main():
    t0 = time.time()
    m = Model()
    box = np.array([[-250.0, 250.0], [-250.0, 250.0], [350.0, 650.0]])
    mid, half = box.mean(axis=1), (box[:, 1] - box[:, 0]) / 2
    best, best_c = -math.inf, mid
    v = m.r(mid, False)
    heap = [(-(v + np.linalg.norm(half)), tuple(mid), tuple(half))]
    cells = 0
    while heap:
        negb, c, h = heapq.heappop(heap)
        if -negb <= best + GAP:
            heapq.heappush(heap, (negb, c, h))
            break
        cells += 1
        c, h = np.array(c), np.array(h)
        k = int(np.argmax(h))
        h2 = h.copy()
        h2[k] /= 2
        for sgn in (-1, 1):
            kc = c.copy()
            kc[k] += sgn * h2[k]
            kv = m.r(kc, False)
            if kv > best:
                best, best_c = kv, kc
            bound = kv + np.linalg.norm(h2)
            if bound > best + GAP:
                heapq.heappush(heap, (-bound, tuple(kc), tuple(h2)))
    upper = max(best + GAP, -heap[0][0] if heap else best)
    res = minimize(lambda x: -m.r(x, True), best_c, method="Nelder-Mead",
                   options={"xatol": 1e-9, "fatol": 1e-12, "maxiter": 4000})
    c = res.x if -res.fun >= m.r(best_c, True) else best_c
    value = m.r(c, True)
    terms = {f"leg {i + 1} strokes": None for i in range(6)}
    pair_d = {f"legs {i + 1}-{j + 1} interference": m.pair_refined(i, j, D, c)
              for i, j, D in m.pairs}
    binding = min(pair_d, key=pair_d.get)
    check = m.direct(int(binding[5]) - 1, int(binding[7]) - 1, 45.0, c)
    doc = {
        "units": "mm",
        "method": "1-Lipschitz branch and bound on centre cells (r* <= upper) and Nelder-Mead "
                  "(value = r(c)); interference distance as the distance to a union of balls "
                  "(dense grid + L-BFGS-B), checked by a direct constrained minimisation; see "
                  "ref_msfs_interference.py",
        "robot": ROBOT,
        "euler_deg": list(EULER),
        "search_box": box.tolist(),
        "value": value,
        "upper": float(upper),
        "center": [float(x) for x in c],
        "strokes_at_center": m.strokes(c),
        "binding_pair": binding,
        "binding_pair_distance": pair_d[binding],
        "binding_pair_distance_direct": check,
        "nominal_strokes_only_note": "the nominal robot's MSFS here is 7.0286 mm (msfs_scan)",
        "cells": cells,
        "seconds": round(time.time() - t0, 1),
    }
    del terms
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
