"""orientation_ws.json: the maximal singularity-free orientation workspace at a point (Table IV).

For a position p and a shape family:
  * box at psi:  { Rz(psi) Ry(theta) Rx(phi) : |phi|, |theta| <= alpha }
  * cone with torsion [T0, T1]:  { Rz(a) Ry(t) Rz(s - a) : a in [0, 360), t in [0, alpha], s in [T0, T1] }
alpha* is the largest alpha such that every orientation of the shape keeps every leg length
within its stroke and det J of the sign it has at the centre orientation (box: (0, 0, psi);
cone: tilt 0, torsion (T0 + T1) / 2).

Independent method (numpy + scipy, no code shared with the Rust crate):
  * feasible(alpha): for each of the 13 constraints (rho_i - rho_min, rho_max - rho_i for
    i = 1..6, and sigma * det J / |det J(centre)|), its minimum over the shape is estimated by
    a dense grid (box: 161 x 161 over [-alpha, alpha]^2; cone: 181 azimuths x 41 tilts x 9
    torsions), then L-BFGS-B started from the 4 best grid points of that constraint, within
    the shape's bounds; feasible iff every minimum is > 0;
  * alpha* by bisection on [0, cap] (box cap 90, cone cap 180) down to 1e-10 degrees;
  * the binding constraint and orientation: the violated constraint and its minimiser at the
    upper end of the bisection.
The local optimisation converges to the constraint's minimum over the shape when the grid
puts a start in its basin (a dense-sampling argument, not a proof). `abs_err` is 1e-7
degrees: the bisection width plus the effect of the optimiser's tolerance (gtol 1e-12 on
margins of order 1 mm per degree).
Run from the repository root:
    python3 scripts/reference/ref_orientation_ws.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np
from scipy.optimize import minimize

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "orientation_ws.json")


def load_robot(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    a = np.array([leg["base"] for leg in d["legs"]], float)
    b = np.array([leg["platform"] for leg in d["legs"]], float)
    s = np.array([leg["stroke"] for leg in d["legs"]], float)
    return a, b, s[:, 0], s[:, 1]


def rz(x):
    c, s = np.cos(x), np.sin(x)
    o, l = np.zeros_like(x), np.ones_like(x)
    return np.stack([np.stack([c, -s, o], -1), np.stack([s, c, o], -1), np.stack([o, o, l], -1)], -2)


def ry(x):
    c, s = np.cos(x), np.sin(x)
    o, l = np.zeros_like(x), np.ones_like(x)
    return np.stack([np.stack([c, o, s], -1), np.stack([o, l, o], -1), np.stack([-s, o, c], -1)], -2)


def rx(x):
    c, s = np.cos(x), np.sin(x)
    o, l = np.zeros_like(x), np.ones_like(x)
    return np.stack([np.stack([l, o, o], -1), np.stack([o, c, -s], -1), np.stack([o, s, c], -1)], -2)


def rotations(kind, ang):
    """ang (..., 3) in degrees: box (phi, theta, psi), cone (a, t, s)."""
    r = np.radians(np.asarray(ang, float))
    if kind == "box":
        return rz(r[..., 2]) @ ry(r[..., 1]) @ rx(r[..., 0])
    return rz(r[..., 0]) @ ry(r[..., 1]) @ rz(r[..., 2] - r[..., 0])


class Problem:
    def __init__(self, robot, p, kind, param):
        self.a, self.b, self.rmin, self.rmax = robot
        self.p = np.asarray(p, float)
        self.kind = kind
        self.param = param  # psi or (T0, T1)
        c = self.centre()
        d0 = self.det(c[None, :])[0]
        self.sigma = math.copysign(1.0, d0)
        self.dscale = abs(d0)
        self.centre_ok = bool(np.all(self.constraints(c[None, :]) > 0))

    def centre(self):
        if self.kind == "box":
            return np.array([0.0, 0.0, self.param])
        t0, t1 = self.param
        return np.array([0.0, 0.0, 0.5 * (t0 + t1)])

    def legs(self, ang):
        q = rotations(self.kind, ang)  # (N, 3, 3)
        u = np.einsum("nij,kj->nki", q, self.b)  # (N, 6, 3)
        l = self.p[None, None, :] + u - self.a[None, :, :]
        return u, l

    def det(self, ang):
        u, l = self.legs(ang)
        m = np.cross(u, l)
        j = np.concatenate([l, m], axis=2)
        return np.linalg.det(j)

    def constraints(self, ang):
        """(N, 13) margins: rho - rho_min (6), rho_max - rho (6), sigma det / |det0|."""
        u, l = self.legs(ang)
        rho = np.sqrt((l ** 2).sum(axis=2))
        m = np.cross(u, l)
        d = np.linalg.det(np.concatenate([l, m], axis=2))
        return np.concatenate(
            [rho - self.rmin[None, :], self.rmax[None, :] - rho, (self.sigma * d / self.dscale)[:, None]],
            axis=1,
        )

    def grid_and_bounds(self, alpha):
        if self.kind == "box":
            g = np.linspace(-alpha, alpha, 161)
            ph, th = np.meshgrid(g, g, indexing="ij")
            pts = np.stack([ph.ravel(), th.ravel(), np.full(ph.size, self.param)], axis=1)
            bounds = [(-alpha, alpha), (-alpha, alpha), (self.param, self.param)]
            return pts, bounds
        t0, t1 = self.param
        a = np.linspace(0.0, 360.0, 181)[:-1]
        t = np.linspace(0.0, alpha, 41)
        s = np.linspace(t0, t1, 9) if t1 > t0 else np.array([t0])
        A, T, S = np.meshgrid(a, t, s, indexing="ij")
        pts = np.stack([A.ravel(), T.ravel(), S.ravel()], axis=1)
        return pts, [None, (0.0, alpha), (t0, t1)]

    def worst(self, alpha):
        """Per constraint: (estimated minimum over the shape, minimiser)."""
        pts, bounds = self.grid_and_bounds(alpha)
        vals = self.constraints(pts)
        out = []
        for c in range(vals.shape[1]):
            order = np.argsort(vals[:, c])[:4]
            best = (vals[order[0], c], pts[order[0]])
            for k in order:
                x0 = pts[k].copy()
                bd = list(bounds)
                if bd[0] is None:
                    bd[0] = (x0[0] - 5.0, x0[0] + 5.0)
                free = [i for i in range(3) if bd[i][1] > bd[i][0]]

                def f(x, c=c, x0=x0, free=free):
                    y = x0.copy()
                    y[free] = x
                    return self.constraints(y[None, :])[0, c]

                r = minimize(
                    f,
                    x0[free],
                    method="L-BFGS-B",
                    bounds=[bd[i] for i in free],
                    options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 500},
                )
                if r.fun < best[0]:
                    y = x0.copy()
                    y[free] = r.x
                    best = (float(r.fun), y)
            out.append(best)
        return out

    def solve(self, cap, tol=1e-10):
        lo, hi = 0.0, cap
        w = self.worst(cap)
        if min(v for v, _ in w) > 0:
            return cap, None, None
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            w = self.worst(mid)
            if min(v for v, _ in w) > 0:
                lo = mid
            else:
                hi = mid
                wh = w
        k = int(np.argmin([v for v, _ in wh]))
        names = [f"leg {i + 1} at rho_min" for i in range(6)] + [f"leg {i + 1} at rho_max" for i in range(6)]
        names.append("singularity")
        return 0.5 * (lo + hi), names[k], wh[k][1]


def main():
    t0 = time.time()
    robot = load_robot(os.path.join(ROOT, "robots", "table4.toml"))
    cases = []
    for p in ([0.0, 0.0, 520.0], [30.0, -20.0, 530.0]):
        for kind, param in (("box", 0.0), ("box", 15.0), ("cone", (0.0, 0.0)), ("cone", (-10.0, 10.0))):
            pr = Problem(robot, p, kind, param)
            assert pr.centre_ok
            cap = 90.0 if kind == "box" else 180.0
            alpha, name, where = pr.solve(cap)
            shape = {"kind": kind, "psi": param} if kind == "box" else {"kind": kind, "torsion": list(param)}
            case = {
                "point": p,
                "shape": shape,
                "alpha": alpha,
                "abs_err": 1e-7,
                "binding": name,
                "binding_angles": [float(v) for v in where] if where is not None else None,
                "det_sign_at_centre": int(pr.sigma),
            }
            print(json.dumps(case), flush=True)
            cases.append(case)
    doc = {
        "description": "Maximal singularity-free orientation workspace at a point, Table IV robot "
        "(scripts/reference/ref_orientation_ws.py; dense grid + L-BFGS-B per constraint, "
        "bisection on alpha). Angles in degrees; binding_angles are (phi, theta, psi) for the box, "
        "(azimuth, tilt, torsion) for the cone.",
        "robot": "table4",
        "cases": cases,
        "elapsed_s": round(time.time() - t0, 1),
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
