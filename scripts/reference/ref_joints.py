"""joints.json: bracket of the volume of the workspace of `robots/table4-joints.toml` (Table IV
with passive-joint limits) at the identity orientation, inside the box x, y in [-150, 150],
z in [400, 560] (mm).

With l_i = p + b_i - a_i the leg vector at the identity, the workspace is
  W = { p : rho_min <= |l_i| <= rho_max, angle(l_i, u_i) <= alpha_i, angle(l_i, w_i) <= beta_i }
(u_i the base axis, w_i the platform axis; at the identity Q w_i = w_i).

Independent method (numpy only, no code shared with the Rust crate): a grid of position cells of
edge h, and at each cell centre
  * the stroke slack min_i min(rho_max - |l_i|, |l_i| - rho_min), 1-Lipschitz in p (mm);
  * each angle slack max_angle - acos(l.v / (|l| |v|)) (radians). Along a segment of length
    delta the direction of l turns by at most delta / min |l|, so over a cell of half-diagonal
    r = h*sqrt(3)/2 around a centre with |l_c| > r the angle changes by at most
    r / (|l_c| - r) rad.
A cell lies in W when every slack at its centre exceeds its margin (`lower`), and holds a point
of W only if every slack exceeds minus its margin (`upper`); `estimate` counts the centres in W
(midpoint rule). The bracket is rigorous up to the f64 rounding of the margins (far below one
cell volume); the inputs are read as the nearest doubles.
Run from the repository root:
    python3 scripts/reference/ref_joints.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
ROBOT = "robots/table4-joints.toml"
OUT = os.path.join(ROOT, "data", "reference", "joints.json")


def load(path):
    """Per leg: a - b (3,), stroke (2,), and a list of (axis, max angle in rad)."""
    with open(path, "rb") as f:
        d = tomllib.load(f)
    j = d.get("joints", {})
    legs = []
    for leg in d["legs"]:
        c = np.array(leg["base"], float) - np.array(leg["platform"], float)
        lim = []
        for kind in ("base", "platform"):
            spec = leg.get(kind + "_joint", {})
            ang = spec.get("max_angle", j.get(kind + "_max_angle"))
            if ang is None:
                continue
            axis = np.array(spec.get("axis", j.get(kind + "_axis", [0, 0, 1])), float)
            lim.append((axis / np.linalg.norm(axis), math.radians(float(ang))))
        legs.append((c, np.array(leg["stroke"], float), lim))
    return legs


def classify(pts, legs, r):
    """Boolean masks (surely in W, maybe in W) of the cells centred at pts (N, 3)."""
    sure = np.ones(len(pts), bool)
    maybe = np.ones(len(pts), bool)
    for c, (rmin, rmax), lim in legs:
        l = pts - c
        n = np.linalg.norm(l, axis=1)
        s = np.minimum(rmax - n, n - rmin)
        sure &= s >= r
        maybe &= s >= -r
        margin = r / (n - r)
        for v, a in lim:
            ang = np.arccos(np.clip(l @ v / n, -1.0, 1.0))
            sa = a - ang
            sure &= sa >= margin
            maybe &= sa >= -margin
    return sure, maybe


def estimate_mask(pts, legs):
    ok = np.ones(len(pts), bool)
    for c, (rmin, rmax), lim in legs:
        l = pts - c
        n = np.linalg.norm(l, axis=1)
        ok &= (n >= rmin) & (n <= rmax)
        for v, a in lim:
            ok &= np.arccos(np.clip(l @ v / n, -1.0, 1.0)) <= a
    return ok


def main(h=0.5):
    t0 = time.time()
    legs = load(os.path.join(ROOT, ROBOT))
    box = [(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]
    axes = [np.arange(lo + h / 2, hi, h) for lo, hi in box]
    r_cell = h * math.sqrt(3) / 2
    lower = upper = estimate = 0
    gx, gy = np.meshgrid(axes[0], axes[1], indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    for z in axes[2]:
        pts = np.concatenate([xy, np.full((len(xy), 1), z)], axis=1)
        sure, maybe = classify(pts, legs, r_cell)
        lower += int(sure.sum())
        upper += int(maybe.sum())
        estimate += int(estimate_mask(pts, legs).sum())
    cell = h ** 3
    doc = {
        "units": "mm^3",
        "method": "position cells with Lipschitz margins: stroke slack (1 mm/mm) and joint "
                  "angle slack (r / (|l| - r) rad over a cell); [lower, upper] brackets the "
                  "volume of W; see ref_joints.py",
        "robot": ROBOT,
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
