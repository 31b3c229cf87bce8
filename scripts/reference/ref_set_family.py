"""set_family.json: bracket of the volume of the *robust total orientation workspace* of the
Table IV family `robots/table4-tolerances.toml` over the orientation set
{ Rz(psi) Ry(theta) Rx(phi) : phi, theta in [-2, 2] deg, psi = 0 }, inside a small box.

The robust total workspace is the set of positions reachable by every member R of the family
with every orientation Q of the set:
  T_F = { p : rho_min <= |p + Q b - a| <= rho_max for every leg, member (a, b, stroke), Q }.

At fixed p and Q the leg vectors v = p + Q b - a of leg i over the family fill the zonotope
c + G [-1, 1]^6, with c = p + Q b0 - a0 (nominal values) and the six generators t_a e_x,
t_a e_y, t_a e_z (base tolerance t_a) and t_b Q e_1, t_b Q e_2, t_b Q e_3 (platform tolerance
t_b). The extreme members are not all at the corners of the parameter box: |v| is convex, so its
maximum over the zonotope is at a vertex (a corner member), but its minimum may lie inside a
face. Both are bracketed in closed form with s = sum_j |c_hat . g_j| and r = sqrt(3) (t_a + t_b)
(|G t| <= r):
  max |v| in [ |c + sum_j sign(c . g_j) g_j|, sqrt(|c|^2 + 2 |c| s + r^2) ]  (corner member; bound)
  min |v| in [ |c| - s, |c - sum_j sign(c . g_j) g_j| ]                  (support bound; corner)
(lower: c_hat . (c + G t) >= |c| - s; the two ends differ by at most r^2 / (2 |c|), about
0.004 mm here). With the strokes' worst ends (sup rho_min = rho_min + t_s, inf rho_max =
rho_max - t_s) this gives sigma_lo <= sigma <= sigma_hi for the robust slack
  sigma(p, Q) = min_i min(inf rho_max - max |v_i|, min |v_i| - sup rho_min),
and p is in T_F iff sigma(p, Q) >= 0 for every Q of the set.

Independent method (numpy only, no code shared with the Rust crate): position cells of edge h
and a grid of n x n orientations (corners included, spacing D = 4 / (n - 1) deg). sigma is
1-Lipschitz in p, and in the angles |d(Q b)/d phi|, |d(Q b)/d theta| <= |b| per radian (each is
a rotation of b about a unit axis), so sigma moves by at most B pi / 180 (|d phi| + |d theta|),
B = max |b| over the family; every Q of the set is within D / 2 per angle of a grid node:
  * `lower`: cells whose centre has sigma_lo >= h sqrt(3) / 2 + B pi / 180 D at every grid
    orientation lie in T_F;
  * `upper`: cells whose centre has sigma_hi >= -h sqrt(3) / 2 at every grid orientation (the
    others miss W_R(Q) of a corner member R at a grid Q of the set, hence T_F);
  * `estimate`: cells whose centre has sigma_lo >= 0 at every grid orientation (midpoint rule
    over the position cells, the orientation grid in place of the set; not a bound).
The bracket [lower, upper] is rigorous up to f64 rounding of the margins (far below one cell).
Run from the repository root (about 9 minutes on one shared core):
    python3 scripts/reference/ref_set_family.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "set_family.json")
ROBOT = "robots/table4-tolerances.toml"


def load_family(path):
    """Nominal a, b (6, 3), strokes (6, 2) and the tolerances of a robot file whose values are
    numbers and whose [tolerance] table gives the half-widths."""
    with open(path, "rb") as f:
        d = tomllib.load(f)
    t = d.get("tolerance", {})
    tol = tuple(float(t.get(k, 0.0)) for k in ("base", "platform", "stroke"))
    a = np.array([leg["base"] for leg in d["legs"]], float)
    b = np.array([leg["platform"] for leg in d["legs"]], float)
    s = np.array([leg["stroke"] for leg in d["legs"]], float)
    return a, b, s, tol


def rot(phi, theta, psi):
    """Rz(psi) Ry(theta) Rx(phi), degrees."""
    f, t, p = (math.radians(v) for v in (phi, theta, psi))
    cf, sf, ct, st, cp, sp = (math.cos(f), math.sin(f), math.cos(t), math.sin(t),
                              math.cos(p), math.sin(p))
    rx = np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
    ry = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    rz = np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
    return rz @ ry @ rx


def slack_bounds(pts, q, a, b, s, tol):
    """(sigma_lo, sigma_hi) at the points (N, 3) and rotation q."""
    ta, tb, ts = tol
    r = math.sqrt(3.0) * (ta + tb)
    gens = [ta * np.eye(3)[k] for k in range(3)] + [tb * q[:, k] for k in range(3)]
    lo = np.full(len(pts), np.inf)
    hi = np.full(len(pts), np.inf)
    for i in range(6):
        c = pts + (q @ b[i] - a[i])
        nc = np.linalg.norm(c, axis=1)
        dots = np.stack([c @ g for g in gens], axis=1)            # c . g_j
        ssum = np.abs(dots).sum(axis=1) / nc                      # sum_j |c_hat . g_j|
        push = np.sign(dots) @ np.stack(gens)                     # sum_j sign(c . g_j) g_j
        far_lo = np.linalg.norm(c + push, axis=1)
        far_hi = np.sqrt(nc * nc + 2.0 * nc * ssum + r * r)
        near_lo = nc - ssum
        near_hi = np.linalg.norm(c - push, axis=1)
        rmin_sup = s[i, 0] + ts
        rmax_inf = s[i, 1] - ts
        np.minimum(lo, np.minimum(rmax_inf - far_hi, near_lo - rmin_sup), out=lo)
        np.minimum(hi, np.minimum(rmax_inf - far_lo, near_hi - rmin_sup), out=hi)
    return lo, hi


def main(h=1.0, n=9):
    t0 = time.time()
    a, b, s, tol = load_family(os.path.join(ROOT, ROBOT))
    box = [(-60.0, 60.0), (-60.0, 60.0), (480.0, 550.0)]
    half = 2.0
    axes = [np.arange(lo + h / 2, hi, h) for lo, hi in box]
    g = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([v.ravel() for v in g], axis=1)
    grid = np.linspace(-half, half, n)
    spacing = 2 * half / (n - 1)
    bmax = float(np.max(np.linalg.norm(b, axis=1)) + math.sqrt(3.0) * tol[1])
    m_cell = h * math.sqrt(3) / 2
    m_angle = bmax * math.pi / 180.0 * spacing
    worst_lo = np.full(len(pts), np.inf)
    worst_hi = np.full(len(pts), np.inf)
    for phi in grid:
        for theta in grid:
            lo, hi = slack_bounds(pts, rot(phi, theta, 0.0), a, b, s, tol)
            np.minimum(worst_lo, lo, out=worst_lo)
            np.minimum(worst_hi, hi, out=worst_hi)
    cell = h ** 3
    lower = int((worst_lo >= m_cell + m_angle).sum()) * cell
    upper = int((worst_hi >= -m_cell).sum()) * cell
    estimate = int((worst_lo >= 0).sum()) * cell
    doc = {
        "units": "mm^3",
        "method": "position cells x a grid of orientations with Lipschitz margins on the robust "
                  "stroke slack (closed-form bounds of the nearest / farthest leg vector over the "
                  "family's zonotope); [lower, upper] brackets the volume of the robust total "
                  "orientation workspace; see ref_set_family.py",
        "robot": ROBOT,
        "tolerance": {"base": tol[0], "platform": tol[1], "stroke": tol[2]},
        "mode": "total",
        "euler_range": "-2:2,-2:2,0:0",
        "region": [list(e) for e in box],
        "cell_mm": h,
        "orientation_grid": n,
        "orientation_spacing_deg": spacing,
        "cell_margin_mm": m_cell,
        "angle_margin_mm": m_angle,
        "lower": float(lower),
        "upper": float(upper),
        "estimate": float(estimate),
        "eps_certified": 2.0,
        "seconds": round(time.time() - t0, 1),
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
