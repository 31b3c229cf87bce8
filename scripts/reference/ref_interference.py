"""interference.json: bracket of the volume of the workspace of `robots/table4-legs.toml` (Table IV
with 45 mm legs and the leg interference check) at the orientation euler (20, 20, 0) deg,
inside the box x, y in [-150, 150], z in [400, 560] (mm).

With S_i(p) = [a_i, p + Q b_i] the segment of leg i, the workspace is
  W = { p : rho_min <= |p + Q b_i - a_i| <= rho_max, dist(S_i(p), S_j(p)) >= D for i < j }
(D = 45 mm, the mean of the two diameters).

Independent method (numpy only, no code shared with the Rust crate): a grid of position cells of
edge h, and at each cell centre
  * the stroke slack min_i min(rho_max - |l_i|, |l_i| - rho_min), 1-Lipschitz in p (mm);
  * each pair's slack dist(S_i, S_j) - D. The points of S_i are a_i + s (p + Q b_i - a_i), so a
    move dp of p moves the difference of two of them, at parameters s and t, by (s - t) dp:
    the segment distance is 1-Lipschitz in p too.
The segment distance is the smaller of the four endpoint-to-segment distances and, when the
closest points of the two lines lie inside both segments, the line-to-line distance (case
analysis, not the clamped closest-point iteration). A cell lies in W when every slack at its
centre is at least the half-diagonal r = h*sqrt(3)/2 (`lower`), and holds a point of W only if
every slack is at least -r (`upper`); `estimate` counts the centres in W (midpoint rule). The
bracket is rigorous up to the f64 rounding of the slacks (far below one cell volume).
Run from the repository root:
    python3 scripts/reference/ref_interference.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
ROBOT = "robots/table4-legs.toml"
EULER = (20.0, 20.0, 0.0)
OUT = os.path.join(ROOT, "data", "reference", "interference.json")


def rotation(euler_deg):
    phi, th, psi = np.radians(np.asarray(euler_deg, float))
    rx = np.array([[1, 0, 0], [0, np.cos(phi), -np.sin(phi)], [0, np.sin(phi), np.cos(phi)]])
    ry = np.array([[np.cos(th), 0, np.sin(th)], [0, 1, 0], [-np.sin(th), 0, np.cos(th)]])
    rz = np.array([[np.cos(psi), -np.sin(psi), 0], [np.sin(psi), np.cos(psi), 0], [0, 0, 1]])
    return rz @ ry @ rx


def load(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    legs = d["legs"]
    a = np.array([l["base"] for l in legs], float)
    b = np.array([l["platform"] for l in legs], float)
    stroke = np.array([l["stroke"] for l in legs], float)
    diam = [l.get("diameter", d.get("leg_diameter")) for l in legs]
    return a, b, stroke, diam


def dot(u, v):
    return np.einsum("ij,ij->i", u, v)


def point_segment(x, a, b):
    d = b - a
    t = np.clip(dot(x - a, d) / dot(d, d), 0.0, 1.0)
    return np.linalg.norm(x - (a + t[:, None] * d), axis=1)


def segment_distance(p1, q1, p2, q2):
    """Distance between the segments [p1, q1] and [p2, q2] (arrays (N, 3))."""
    m = np.minimum.reduce([
        point_segment(p1, p2, q2), point_segment(q1, p2, q2),
        point_segment(p2, p1, q1), point_segment(q2, p1, q1),
    ])
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, b = dot(d1, d1), dot(d2, d2), dot(d1, d2)
    c, f = dot(d1, r), dot(d2, r)
    den = a * e - b * b
    with np.errstate(all="ignore"):
        s = (b * f - c * e) / den
        t = (a * f - b * c) / den
    inside = (den > 1e-12 * a * e) & (s > 0) & (s < 1) & (t > 0) & (t < 1)
    x = p1 + np.where(inside, s, 0.0)[:, None] * d1
    y = p2 + np.where(inside, t, 0.0)[:, None] * d2
    return np.where(inside, np.minimum(m, np.linalg.norm(x - y, axis=1)), m)


def slack(pts, a, u, stroke, diam):
    """The smallest constraint slack (mm) at each point (N, 3)."""
    s = np.full(len(pts), np.inf)
    for i in range(6):
        n = np.linalg.norm(pts + u[i] - a[i], axis=1)
        s = np.minimum(s, np.minimum(stroke[i, 1] - n, n - stroke[i, 0]))
    for i in range(6):
        for j in range(i + 1, 6):
            if diam[i] is None or diam[j] is None:
                continue
            big = s > -10.0  # pairs only where the strokes leave the point possible
            if not big.any():
                continue
            q = pts[big]
            d = segment_distance(np.broadcast_to(a[i], q.shape), q + u[i],
                                 np.broadcast_to(a[j], q.shape), q + u[j])
            s[big] = np.minimum(s[big], d - 0.5 * (diam[i] + diam[j]))
    return s


def main(h=0.5):
    t0 = time.time()
    a, b, stroke, diam = load(os.path.join(ROOT, ROBOT))
    u = (rotation(EULER) @ b.T).T
    box = [(-150.0, 150.0), (-150.0, 150.0), (400.0, 560.0)]
    axes = [np.arange(lo + h / 2, hi, h) for lo, hi in box]
    r_cell = h * math.sqrt(3) / 2
    lower = upper = estimate = 0
    gx, gy = np.meshgrid(axes[0], axes[1], indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    for z in axes[2]:
        pts = np.concatenate([xy, np.full((len(xy), 1), z)], axis=1)
        s = slack(pts, a, u, stroke, diam)
        lower += int((s >= r_cell).sum())
        upper += int((s >= -r_cell).sum())
        estimate += int((s >= 0).sum())
    cell = h ** 3
    doc = {
        "units": "mm^3",
        "method": "position cells with Lipschitz margins (stroke slack and segment distance "
                  "slack, both 1-Lipschitz in p); [lower, upper] brackets the volume of W; see "
                  "ref_interference.py",
        "robot": ROBOT,
        "orientation": {"euler_deg": list(EULER)},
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
