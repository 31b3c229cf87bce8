"""total_workspace.json: brackets of the volumes of the *total* and *inclusive* orientation
workspaces of Table IV. Total: 
T = { p : p in W(Q) for every Q = Rz(psi) Ry(theta) Rx(phi), phi, theta, psi in [-5, 5] deg },
inside the box x, y in [-150, 150], z in [400, 560] (mm).

Independent method (numpy only, no code shared with the Rust crate): a grid of position cells of
edge h and a grid of n^3 orientations (every corner of the Euler box included, spacing d degrees).
With s(p) = min over grid orientations Q and legs i of min(rho_max - |l_i|, |l_i| - rho_min),
evaluated at the cell centre p:
  * |l_i| is 1-Lipschitz in p: a cell holds a point of T only if s(centre) >= -h*sqrt(3)/2
    (T is inside W(Q) at every grid Q). Those cells' volume is `upper`.
  * |l_i| changes by at most |b_i| * (pi/180) * (3 d / 2) between any Q of the box and the
    nearest grid orientation (each of the three angles within d/2; |dQ/dangle b_i| <= |b_i| per
    radian). A cell whose centre has s >= h*sqrt(3)/2 + that bound lies in T. Those cells'
    volume is `lower`.
  * `estimate`: cells whose centre has s >= 0 (a midpoint-rule estimate at the grid
    orientations, slightly above vol(T)).
The bracket [lower, upper] is rigorous up to the f64 rounding of the margins (far below the
stated `discretisation_error`, one cell volume).

Inclusive, I = { p : p in W(Q) for some Q of the box }, with s_I(p) = max over grid orientations
of the smallest stroke slack over the legs at p:
  * a cell holds a point of I only if s_I(centre) >= -h*sqrt(3)/2 - (orientation margin): the
    best orientation of the box is within the margin of a grid one. Those cells: `upper`.
  * a cell whose centre has s_I >= h*sqrt(3)/2 lies in W(Q) at one grid Q, hence in I: `lower`.
Run from the repository root:
    python3 scripts/reference/ref_total_workspace.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "total_workspace.json")


def load_robot(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    a = np.array([leg["base"] for leg in d["legs"]], float)
    b = np.array([leg["platform"] for leg in d["legs"]], float)
    s = np.array([leg["stroke"] for leg in d["legs"]], float)
    return a, b, s[:, 0], s[:, 1]


def rot(phi, theta, psi):
    """Q = Rz(psi) Ry(theta) Rx(phi), angles in degrees (arrays), shape (..., 3, 3)."""
    a, b, c = (np.radians(v) for v in (phi, theta, psi))
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    q = np.empty(np.shape(a) + (3, 3))
    q[..., 0, 0] = cc * cb
    q[..., 0, 1] = cc * sb * sa - sc * ca
    q[..., 0, 2] = cc * sb * ca + sc * sa
    q[..., 1, 0] = sc * cb
    q[..., 1, 1] = sc * sb * sa + cc * ca
    q[..., 1, 2] = sc * sb * ca - cc * sa
    q[..., 2, 0] = -sb
    q[..., 2, 1] = cb * sa
    q[..., 2, 2] = cb * ca
    return q


def slack(points, centres, rmin, rmax):
    """min over the centre sets and legs of the stroke slack; points (N, 3), centres (M, 6, 3)."""
    out = np.full(len(points), np.inf)
    for m in range(centres.shape[0]):
        for i in range(6):
            d = np.sqrt(((points - centres[m, i]) ** 2).sum(axis=1))
            np.minimum(out, np.minimum(rmax[i] - d, d - rmin[i]), out=out)
    return out


def best_slack(points, centres, rmin, rmax, chunk=20000):
    """max over the centre sets of the min over legs of the stroke slack."""
    out = np.full(len(points), -np.inf)
    for s0 in range(0, len(points), chunk):
        p = points[s0:s0 + chunk]
        for m in range(centres.shape[0]):
            d = np.sqrt(((p[:, None, :] - centres[m][None, :, :]) ** 2).sum(axis=2))
            v = np.minimum(rmax[None, :] - d, d - rmin[None, :]).min(axis=1)
            np.maximum(out[s0:s0 + chunk], v, out=out[s0:s0 + chunk])
    return out


def inclusive_case(a, b, rmin, rmax, box, h=4.0, n=9, half=5.0):
    t0 = time.time()
    axes = [np.arange(lo + h / 2, hi, h) for lo, hi in box]
    gx, gy, gz = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    ang = np.linspace(-half, half, n)
    d = ang[1] - ang[0]
    grid = np.array(np.meshgrid(ang, ang, ang, indexing="ij")).reshape(3, -1).T
    q = rot(grid[:, 0], grid[:, 1], grid[:, 2])
    centres = a[None, :, :] - np.einsum("mrc,ic->mir", q, b)
    r_cell = h * math.sqrt(3) / 2
    r_orient = np.linalg.norm(b, axis=1).max() * math.pi / 180 * 1.5 * d
    s = best_slack(pts, centres, rmin, rmax)
    cell = h ** 3
    return {
        "robot": "table4",
        "mode": "inclusive",
        "euler_range": f"{-half:g}:{half:g},{-half:g}:{half:g},{-half:g}:{half:g}",
        "box": [c for lh in box for c in lh],
        "cell_mm": h,
        "orientation_grid": f"{n}^3, spacing {d:g} deg, corners included",
        "orientation_margin_mm": r_orient,
        "cell_margin_mm": r_cell,
        "lower": float((s >= r_cell).sum() * cell),
        "upper": float((s >= -r_cell - r_orient).sum() * cell),
        "estimate": float((s >= 0).sum() * cell),
        "discretisation_error": cell,
        "seconds": round(time.time() - t0, 1),
    }


def main(h=2.0, n=17, half=5.0):
    t0 = time.time()
    a, b, rmin, rmax = load_robot(os.path.join(ROOT, "robots", "table4.toml"))
    box = [(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]
    axes = [np.arange(lo + h / 2, hi, h) for lo, hi in box]
    gx, gy, gz = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    cell = h ** 3
    ang = np.linspace(-half, half, n)
    d = ang[1] - ang[0]
    grid = np.array(np.meshgrid(ang, ang, ang, indexing="ij")).reshape(3, -1).T
    q = rot(grid[:, 0], grid[:, 1], grid[:, 2])
    centres = a[None, :, :] - np.einsum("mrc,ic->mir", q, b)
    r_cell = h * math.sqrt(3) / 2
    r_orient = np.linalg.norm(b, axis=1).max() * math.pi / 180 * 1.5 * d
    # Cheap filter: the 8 corners and the centre of the Euler box (a subset of the grid).
    corner_ids = [k for k, g in enumerate(grid) if all(abs(abs(v) - half) < 1e-12 or abs(v) < 1e-12 for v in g)
                  and sum(abs(v) < 1e-12 for v in g) in (0, 3)]
    s_quick = slack(pts, centres[corner_ids], rmin, rmax)
    keep = s_quick >= -r_cell
    s = np.full(len(pts), -np.inf)
    s[keep] = slack(pts[keep], centres, rmin, rmax)
    upper = float((s >= -r_cell).sum() * cell)
    lower = float((s >= r_cell + r_orient).sum() * cell)
    estimate = float((s >= 0).sum() * cell)
    case = {
        "robot": "table4",
        "mode": "total",
        "euler_range": f"{-half:g}:{half:g},{-half:g}:{half:g},{-half:g}:{half:g}",
        "box": [c for lh in box for c in lh],
        "cell_mm": h,
        "orientation_grid": f"{n}^3, spacing {d:g} deg, corners included",
        "orientation_margin_mm": r_orient,
        "cell_margin_mm": r_cell,
        "lower": lower,
        "upper": upper,
        "estimate": estimate,
        "discretisation_error": cell,
        "cells_evaluated_on_the_full_grid": int(keep.sum()),
        "seconds": round(time.time() - t0, 1),
    }
    doc = {
        "units": "mm^3",
        "method": "position cells x dense Euler grid with Lipschitz margins: [lower, upper] brackets vol(T) (total) or vol(I) (inclusive); see ref_total_workspace.py",
        "cases": [case, inclusive_case(a, b, rmin, rmax, box)],
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
