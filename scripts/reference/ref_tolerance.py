"""tolerance.json: bracket of the volume of the *robust* workspace of the Table IV family
`robots/table4-tolerances.toml` at the identity orientation, inside the box x, y in [-150, 150],
z in [400, 560] (mm).

The family: every base coordinate a_ik within +-0.5 mm of its nominal value, every platform
coordinate b_ik within +-0.5 mm, rho_min in [454.3, 454.7], rho_max in [504.3, 504.7]. The robust
workspace is the set of positions in the workspace of every member:
  R = { p : rho_min <= |p - c| <= rho_max for every leg, every c = a - b and every stroke },
and at the identity c = a - b ranges over the box C_i = (a_i - b_i) + [-1, 1]^3 (a and b vary
independently). So p is in R iff, for every leg,
  max_{c in C_i} |p - c| <= 504.3   (farthest point of a box: per coordinate, the farther bound)
  min_{c in C_i} |p - c| >= 454.7   (nearest point of a box: p clipped to the box).

Independent method (numpy only, no code shared with the Rust crate), as in
ref_total_workspace.py: a grid of position cells of edge h, and the slack
  s(p) = min_i min(504.3 - far_i(p), near_i(p) - 454.7)
at each cell centre. near_i and far_i (distances to the nearest and farthest point of a set)
are 1-Lipschitz in p, so s is:
  * a cell holds a point of R only if s(centre) >= -h*sqrt(3)/2: those cells' volume is `upper`;
  * a cell whose centre has s >= h*sqrt(3)/2 lies in R: those cells' volume is `lower`;
  * `estimate`: cells whose centre has s >= 0 (a midpoint-rule estimate).
The bracket is rigorous up to the f64 rounding of the margins (far below one cell volume); the
decimal inputs are read as the nearest doubles (the Rust code rounds the family outward by an ulp,
which changes the volume by far less than one cell).
Run from the repository root:
    python3 scripts/reference/ref_tolerance.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "tolerance.json")


def load_family(path):
    """Centre boxes (6, 3, 2) and stroke intervals (6, 2, 2) of a robot file whose values are
    numbers (no explicit intervals) and whose [tolerance] table gives the half-widths."""
    with open(path, "rb") as f:
        d = tomllib.load(f)
    t = d.get("tolerance", {})
    tb, tp, ts = (float(t.get(k, 0.0)) for k in ("base", "platform", "stroke"))
    a = np.array([leg["base"] for leg in d["legs"]], float)
    b = np.array([leg["platform"] for leg in d["legs"]], float)
    s = np.array([leg["stroke"] for leg in d["legs"]], float)
    c = a - b
    half = tb + tp
    cbox = np.stack([c - half, c + half], axis=2)
    stroke = np.stack([s - ts, s + ts], axis=2)
    return cbox, stroke, (tb, tp, ts)


def slack(pts, cbox, stroke):
    """min over legs of min(inf rho_max - far, near - sup rho_min); pts (N, 3)."""
    out = np.full(len(pts), np.inf)
    for i in range(6):
        lo, hi = cbox[i, :, 0], cbox[i, :, 1]
        near = np.linalg.norm(pts - np.clip(pts, lo, hi), axis=1)
        far_pt = np.where(np.abs(pts - lo) > np.abs(pts - hi), lo, hi)
        far = np.linalg.norm(pts - far_pt, axis=1)
        rmin_sup = stroke[i, 0, 1]
        rmax_inf = stroke[i, 1, 0]
        np.minimum(out, np.minimum(rmax_inf - far, near - rmin_sup), out=out)
    return out


def main(h=0.5):
    t0 = time.time()
    cbox, stroke, tol = load_family(os.path.join(ROOT, "robots", "table4-tolerances.toml"))
    box = [(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]
    axes = [np.arange(lo + h / 2, hi, h) for lo, hi in box]
    r_cell = h * math.sqrt(3) / 2
    lower = upper = estimate = 0
    gx, gy = np.meshgrid(axes[0], axes[1], indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    for z in axes[2]:
        pts = np.concatenate([xy, np.full((len(xy), 1), z)], axis=1)
        s = slack(pts, cbox, stroke)
        lower += int((s >= r_cell).sum())
        upper += int((s >= -r_cell).sum())
        estimate += int((s >= 0).sum())
    cell = h ** 3
    doc = {
        "units": "mm^3",
        "method": "position cells with Lipschitz margins on the robust stroke slack "
                  "(nearest / farthest point of each centre box): [lower, upper] brackets the "
                  "volume of the robust workspace; see ref_tolerance.py",
        "robot": "robots/table4-tolerances.toml",
        "tolerance": {"base": tol[0], "platform": tol[1], "stroke": tol[2]},
        "orientation": "identity",
        "box": [c for lh in box for c in lh],
        "cell_mm": h,
        "cell_margin_mm": r_cell,
        "lower": float(lower * cell),
        "upper": float(upper * cell),
        "estimate": float(estimate * cell),
        "discretisation_error": cell,
        "seconds": round(time.time() - t0, 1),
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
