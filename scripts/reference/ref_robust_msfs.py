"""robust_msfs.json: the robust maximal singularity-free sphere (stroke part) of a family of robots
(manufacturing tolerances) at the identity orientation, bracketed by a Lipschitz grid search.

The family: every base coordinate a_ik within +-tb of its nominal value, every platform coordinate
b_ik within +-tp, every stroke bound within +-ts (a `[tolerance]` table). The robust MSFS is
  r* = max_{c in R} g(c),
  g(c) = min_i min( dmin(c, C_i) - sup rho_min_i ,  inf rho_max_i - dmax(c, C_i) ),
the largest ball centred in the region R that lies in the workspace of every member: the legs
vary independently, and at the identity the shell centres c_i = a_i - b_i of leg i fill the box
  C_i = (a_i - b_i) + [-(tb + tp), tb + tp]^3,
so dmin (distance to the nearest point of the box: c clipped to it) and dmax (distance to the
farthest point: per coordinate the farther bound) have closed forms. The singular set plays no
part at the identity: det J = K (z - z0)^3 for every member is not used here; the cases are
chosen where the Rust code proves that det J = 0 does not meet the workspace near R (the
`singular_relevant` flag is checked by the test), so r* is the stroke part alone.

Lipschitz argument. dmin(., C) and dmax(., C) are 1-Lipschitz (distance to the nearest /
farthest point of a fixed set), so each term and their minimum g are 1-Lipschitz. For a cubic
cell of edge h and centre m, every c of the cell has |c - m| <= h sqrt(3)/2 =: r_h, hence
g(c) <= g(m) + r_h. The search keeps, level after level, the cells whose centre value plus
r_h reaches the best centre value found so far (`best`), and splits them in 8; a cell dropped
has g < best <= r* everywhere, so it cannot hold a maximiser. At the end
  best <= r* <= max over the kept cells of (g(m) + r_h) = `upper`,
with `best` attained at a listed centre (a lower bound: that centre's value). The cells cover
R (the grid starts from a cover of R whose cells are clipped to R, so no centre outside R is
used for `best`; the upper bound uses the unclipped cells, which is still valid). Rounding:
numpy f64 evaluation of sqrt/sum, relative error ~1e-15 of 500 mm, far below the margins.

Independent of the Rust code (numpy only). Run from the repository root:
    python3 scripts/reference/ref_robust_msfs.py
"""
import json
import math
import os
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "robust_msfs.json")

# Final cell edge (mm) and the largest number of cells kept at one level.
H_FINAL = 2e-6
MAX_CELLS = 4_000_000


def load_family(path):
    """Centre boxes (6, 3, 2), sup rho_min (6,), inf rho_max (6,) and the tolerances of a robot
    file whose values are numbers and whose [tolerance] table gives the half-widths."""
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
    return cbox, s[:, 0] + ts, s[:, 1] - ts, (tb, tp, ts)


def default_region(cbox, rmax_sup):
    """The box containing the upper workspace component of every member: the bounding box of
    the outer stroke balls (largest rho_max, centre boxes), cut at z >= the highest centre."""
    lo = np.max(cbox[:, :, 0] - rmax_sup[:, None], axis=0)
    hi = np.min(cbox[:, :, 1] + rmax_sup[:, None], axis=0)
    lo[2] = max(lo[2], np.max(cbox[:, 2, 1]))
    return np.stack([lo, hi], axis=1)


def g(pts, cbox, rmin_sup, rmax_inf):
    """Robust radius function at the points pts (N, 3)."""
    out = np.full(len(pts), np.inf)
    for i in range(6):
        lo, hi = cbox[i, :, 0], cbox[i, :, 1]
        dmin = np.linalg.norm(pts - np.clip(pts, lo, hi), axis=1)
        far = np.maximum(np.abs(pts - lo), np.abs(pts - hi))
        dmax = np.linalg.norm(far, axis=1)
        np.minimum(out, np.minimum(dmin - rmin_sup[i], rmax_inf[i] - dmax), out=out)
    return out


def search(cbox, rmin_sup, rmax_inf, region, h0=4.0):
    """Lipschitz branch and bound: returns best, its centre, upper, the final edge and cells."""
    axes = [np.arange(lo + h0 / 2, hi + h0 / 2, h0) for lo, hi in region]
    m = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    h = h0
    best, best_c = -np.inf, None
    levels = []
    while True:
        v = g(m, cbox, rmin_sup, rmax_inf)
        inside = np.all((m >= region[:, 0]) & (m <= region[:, 1]), axis=1)
        if np.any(inside):
            k = np.argmax(np.where(inside, v, -np.inf))
            if v[k] > best:
                best, best_c = float(v[k]), m[k].copy()
        r_h = h * math.sqrt(3) / 2
        keep = v + r_h >= best
        m, v = m[keep], v[keep]
        upper = float(np.max(v) + r_h)
        levels.append({"edge_mm": h, "cells": int(len(m)), "best": best, "upper": upper})
        if h <= H_FINAL or 8 * len(m) > MAX_CELLS:
            return best, best_c, upper, h, len(m), levels
        h /= 2
        off = np.array([[dx, dy, dz] for dx in (-1, 1) for dy in (-1, 1) for dz in (-1, 1)]) * (h / 2)
        m = (m[:, None, :] + off[None, :, :]).reshape(-1, 3)


def case(cid, robot_path, description):
    t0 = time.time()
    cbox, rmin_sup, rmax_inf, tol = load_family(os.path.join(ROOT, robot_path))
    region = default_region(cbox, rmax_inf + 2 * tol[2])
    best, c, upper, h, cells, levels = search(cbox, rmin_sup, rmax_inf, region)
    return {
        "id": cid,
        "description": description,
        "robot": robot_path,
        "tolerance": {"base": tol[0], "platform": tol[1], "stroke": tol[2]},
        "orientation": "identity",
        "euler": [0.0, 0.0, 0.0],
        "region": [float(x) for lh in region for x in lh],
        "best_found": best,
        "center": [float(x) for x in c],
        "upper": upper,
        "final_cell_edge_mm": h,
        "final_cells": int(cells),
        "half_stroke_bound": float(np.min(rmax_inf - rmin_sup) / 2),
        "levels": levels,
        "seconds": round(time.time() - t0, 1),
    }


def main():
    doc = {
        "method": "Lipschitz branch and bound on a cubic grid of the robust stroke radius "
                  "g(c) = min_i min(dmin(c, C_i) - sup rho_min_i, inf rho_max_i - dmax(c, C_i)), "
                  "C_i the box of shell centres of leg i over the family at the identity: "
                  "best_found <= r* <= upper; see ref_robust_msfs.py",
        "cases": [
            case("a", "robots/table4-tolerances.toml",
                 "Table IV family (base, platform +-0.5, stroke +-0.2), identity, default region"),
            case("b", "data/reference/table4-tolerances-b.toml",
                 "Table IV family (base +-1.0, platform +-0.3, stroke exact), identity, "
                 "default region"),
        ],
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    for cs in doc["cases"]:
        print(cs["id"], cs["best_found"], cs["upper"], cs["center"], cs["seconds"], "s")


if __name__ == "__main__":
    main()
