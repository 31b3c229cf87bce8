"""orientation_limits.json: the orientation workspace at a point with pose limits (Table IV).

alpha* is the largest alpha such that every orientation of shape(alpha) keeps every leg length
within its stroke, det J of the sign it has at the centre orientation, every passive-joint
limit (angle(l_i, z) <= max at the base, angle(l_i, Q z) <= max at the platform,
l_i = p + Q b_i - a_i) and no interference (segment distance of legs i, j at least the mean of
their diameters). Shapes:
  * box at psi:  { Rz(psi) Ry(theta) Rx(phi) : |phi|, |theta| <= alpha }
  * cone at torsion T:  { Rz(a) Ry(t) Rz(T - a) : a in [0, 360), t <= alpha }

Independent method (numpy only, no code shared with the Rust crate):
  * an orientation with norm nu (box: max(|phi|, |theta|); cone: t) lies on the boundary of
    shape(nu), so alpha* = min { alpha : h(alpha) <= 0 } with h(alpha) the least margin of every
    constraint over the boundary of shape(alpha) (box: the square's perimeter; cone: the circle
    of azimuths at tilt alpha);
  * h(alpha): the boundary sampled at 4 x 1000 (box) or 2000 (cone) points, then 12 zoom steps
    (each a 201-point grid over +-2 steps of the previous grid around the least point);
  * segment distance in closed form along one segment: for fixed s the closest t is the clamped
    projection, and the distance is convex in s, so s is found by a 70-step ternary search;
  * alpha*: a scan of h upwards in steps of 0.05 deg (from 0.05), then bisection to 1e-11 deg
    in the first bracket where h changes sign.
The scan and the sampling are a dense-sampling argument, not a proof. `abs_err` is 1e-7 deg
(bisection width and the effect of the zoom on margins of order 1 mm, 1 deg per deg).
Run from the repository root:
    python3 scripts/reference/ref_orientation_limits.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "orientation_limits.json")


def load_robot(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    legs = d["legs"]
    r = {
        "a": np.array([leg["base"] for leg in legs], float),
        "b": np.array([leg["platform"] for leg in legs], float),
        "rmin": np.array([leg["stroke"][0] for leg in legs], float),
        "rmax": np.array([leg["stroke"][1] for leg in legs], float),
        "base_max": None,
        "platform_max": None,
        "diameter": d.get("leg_diameter"),
    }
    j = d.get("joints", {})
    if "base_max_angle" in j:
        assert j.get("base_axis", [0, 0, 1]) == [0, 0, 1]
        r["base_max"] = float(j["base_max_angle"])
    if "platform_max_angle" in j:
        assert j.get("platform_axis", [0, 0, 1]) == [0, 0, 1]
        r["platform_max"] = float(j["platform_max_angle"])
    return r


def rot(axis, x):
    c, s = np.cos(x), np.sin(x)
    o, l = np.zeros_like(x), np.ones_like(x)
    if axis == "z":
        rows = [[c, -s, o], [s, c, o], [o, o, l]]
    elif axis == "y":
        rows = [[c, o, s], [o, l, o], [-s, o, c]]
    else:
        rows = [[l, o, o], [o, c, -s], [o, s, c]]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def rotations(kind, ang):
    """ang (N, 3) degrees: box (phi, theta, psi), cone (azimuth, tilt, torsion)."""
    r = np.radians(ang)
    if kind == "box":
        return rot("z", r[:, 2]) @ rot("y", r[:, 1]) @ rot("x", r[:, 0])
    return rot("z", r[:, 0]) @ rot("y", r[:, 1]) @ rot("z", r[:, 2] - r[:, 0])


def segment_distance(p1, d1, p2, d2):
    """Distance of the segments [p1, p1 + d1], [p2, p2 + d2] (arrays (N, 3))."""
    e = np.maximum((d2 * d2).sum(-1), 1e-300)

    def dist(s):
        x = p1 + s[:, None] * d1
        t = np.clip(((x - p2) * d2).sum(-1) / e, 0.0, 1.0)
        y = p2 + t[:, None] * d2
        return np.sqrt(((x - y) ** 2).sum(-1))

    lo = np.zeros(len(p1))
    hi = np.ones(len(p1))
    for _ in range(70):
        m1 = lo + (hi - lo) / 3.0
        m2 = hi - (hi - lo) / 3.0
        left = dist(m1) <= dist(m2)
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    return dist(0.5 * (lo + hi))


class Problem:
    def __init__(self, robot, p, kind, param):
        self.r = robot
        self.p = np.asarray(p, float)
        self.kind = kind
        self.param = param  # psi or torsion T
        c = np.array([[0.0, 0.0, param]])
        self.sigma = 1.0
        d0 = self.margins(c, raw_det=True)[1]
        self.sigma = math.copysign(1.0, d0[0])
        self.dscale = abs(d0[0])
        m, _ = self.margins(c)
        assert np.all(m > 0), "the centre pose is not feasible"

    def margins(self, ang, raw_det=False):
        """(N, K) margins (positive: satisfied) and names; or (None, det) with raw_det."""
        r = self.r
        q = rotations(self.kind, ang)
        u = np.einsum("nij,kj->nki", q, r["b"])
        l = self.p[None, None, :] + u - r["a"][None, :, :]
        j = np.concatenate([l, np.cross(u, l)], axis=2)
        d = np.linalg.det(j)
        if raw_det:
            return None, d
        rho = np.sqrt((l ** 2).sum(-1))
        cols = [rho - r["rmin"], r["rmax"] - rho]
        names = [f"leg {i + 1} at rho_min" for i in range(6)] + [f"leg {i + 1} at rho_max" for i in range(6)]
        if r["base_max"] is not None:
            ang_b = np.degrees(np.arccos(np.clip(l[:, :, 2] / rho, -1.0, 1.0)))
            cols.append(r["base_max"] - ang_b)
            names += [f"leg {i + 1} base joint" for i in range(6)]
        if r["platform_max"] is not None:
            n = q[:, :, 2]  # Q z
            c = (l * n[:, None, :]).sum(-1) / rho
            ang_p = np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))
            cols.append(r["platform_max"] - ang_p)
            names += [f"leg {i + 1} platform joint" for i in range(6)]
        if r["diameter"] is not None:
            ij = [(i, k) for i in range(6) for k in range(i + 1, 6)]
            ii = np.array([i for i, _ in ij])
            kk = np.array([k for _, k in ij])
            npts = l.shape[0]
            a1 = np.broadcast_to(r["a"][ii], (npts, len(ij), 3)).reshape(-1, 3)
            a2 = np.broadcast_to(r["a"][kk], (npts, len(ij), 3)).reshape(-1, 3)
            dist = segment_distance(a1, l[:, ii].reshape(-1, 3), a2, l[:, kk].reshape(-1, 3))
            cols.append(dist.reshape(npts, len(ij)) - r["diameter"])
            names += [f"legs {i + 1}-{k + 1} interference" for i, k in ij]
        cols.append((self.sigma * d / self.dscale)[:, None])
        names.append("singularity")
        return np.concatenate(cols, axis=1), names

    def boundary(self, alpha, s):
        """Points of the boundary of shape(alpha) at parameters s in [0, 1)."""
        s = np.mod(s, 1.0)
        if self.kind == "cone":
            return np.stack([360.0 * s, np.full_like(s, alpha), np.full_like(s, self.param)], -1)
        # The square's perimeter, counter-clockwise from (alpha, -alpha).
        k = np.floor(4.0 * s)
        t = (4.0 * s - k) * 2.0 * alpha - alpha
        x = np.select([k == 0, k == 1, k == 2], [np.full_like(s, alpha), -t, np.full_like(s, -alpha)], t)
        y = np.select([k == 0, k == 1, k == 2], [t, np.full_like(s, alpha), -t], np.full_like(s, -alpha))
        return np.stack([x, y, np.full_like(s, self.param)], -1)

    def h(self, alpha):
        """Least margin over the boundary of shape(alpha), its constraint and orientation."""
        n = 4000 if self.kind == "box" else 2000
        s = np.arange(n) / n
        step = 1.0 / n
        best = None
        for _ in range(13):
            m, names = self.margins(self.boundary(alpha, s))
            flat = int(np.argmin(m))
            i, c = divmod(flat, m.shape[1])
            if best is None or m[i, c] < best[0]:
                best = (float(m[i, c]), names[c], self.boundary(alpha, s[i : i + 1])[0])
            s = s[i] + np.linspace(-2.0 * step, 2.0 * step, 201)
            step = 4.0 * step / 200.0
        return best

    def solve(self, cap, scan=0.05, tol=1e-11):
        prev = 0.0
        alpha = scan
        while alpha <= cap:
            if self.h(alpha)[0] <= 0.0:
                break
            prev = alpha
            alpha += scan
        else:
            return cap, None, None
        lo, hi = prev, alpha
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if self.h(mid)[0] > 0.0:
                lo = mid
            else:
                hi = mid
        _, name, where = self.h(hi)
        return 0.5 * (lo + hi), name, where


CASES = [
    # (robot file, point, shape kind, psi or torsion, the constraint expected to bind)
    ("data/reference/table4-joints12.toml", [0.0, 0.0, 520.0], "box", 0.0),
    ("data/reference/table4-joints12.toml", [0.0, 0.0, 520.0], "cone", 0.0),
    ("data/reference/table4-legs59.toml", [0.0, 0.0, 530.0], "box", 0.0),
]


def main():
    t0 = time.time()
    cases = []
    for path, p, kind, param in CASES:
        pr = Problem(load_robot(os.path.join(ROOT, path)), p, kind, param)
        cap = 90.0 if kind == "box" else 180.0
        alpha, name, where = pr.solve(cap)
        shape = {"kind": kind, "psi": param} if kind == "box" else {"kind": kind, "torsion": [param, param]}
        case = {
            "robot": path,
            "point": p,
            "shape": shape,
            "alpha": alpha,
            "abs_err": 1e-7,
            "binding": name,
            "binding_angles": [float(v) for v in where] if where is not None else None,
        }
        print(json.dumps(case), flush=True)
        cases.append(case)
    doc = {
        "description": "Orientation workspace at a point with passive-joint limits and leg "
        "interference, Table IV robot (scripts/reference/ref_orientation_limits.py; least margin "
        "of every constraint over the shape's boundary by dense sampling and zooming, a scan and "
        "bisection on alpha). Angles in degrees; binding_angles are (phi, theta, psi) for the box, "
        "(azimuth, tilt, torsion) for the cone.",
        "command": "python3 scripts/reference/ref_orientation_limits.py",
        "method": "boundary sampling (box 4 x 1000, cone 2000 points) with 12 zoom steps, "
        "closed-form segment distance (ternary search along one segment), scan of alpha in "
        "0.05 deg steps, bisection to 1e-11 deg",
        "precision": "abs_err 1e-7 deg (dense-sampling argument, not a proof)",
        "cases": cases,
        "elapsed_s": round(time.time() - t0, 1),
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
