"""msfs_scan.json: exploration of Table IV orientations for case e of msfs.json.

Part A (pure torsion): det J is fitted as a cubic around (0, 0, 60.2) for euler (0, 0, psi); every coefficient
except that of (z - 60.2)^3 vanishes (to rounding), i.e. det J = K(psi) (z - 60.2)^3: the singular set is the
plane z = 60.2, about 450 mm below the workspace, for every torsion angle (K(psi) = 0 only at |psi| = 90 deg,
where J is singular everywhere).  So torsion alone never brings Z into W.
Part B (tilts, with and without torsion): a quick MSFS solve (branch-and-bound to 0.01 mm, 3 local starts)
per orientation of a grid; reports r*, the active set and dist(c*, Z).
  python3 ref_msfs_scan.py          # default grid, a few minutes
  python3 ref_msfs_scan.py --wide   # the wider grid |phi| in {20..35}, theta in {0..35}, psi in {-45..45}
                                    # (336 orientations, about 30 minutes on one core)"""
import json
import os
import sys
import time
import numpy as np
import gs_common as g
import msfs_core as m


def torsion_part():
    rob = g.table4()
    out = []
    for psi in [0, 10, 20, 30, 40, 50, 60, 75, 85, 90]:
        P = g.DetPoly(rob, [0.0, 0.0, float(psi)], [0.0, 0.0, 60.2], verify=psi != 90)
        co = dict(zip(g.MONO, P.coef))
        K = co[(0, 0, 3)]
        others = max(abs(v) * 100.0 ** sum(mm) for mm, v in co.items() if mm != (0, 0, 3))
        out.append({"psi": psi, "K": K, "max_other_term_at_100mm": others,
                    "K_term_at_100mm": abs(K) * 1e6})
    return out


def grid(wide):
    if wide:
        return [[p, t, s] for p in [-35, -30, -25, -20, 20, 25, 30, 35] for t in [0, 10, 20, 25, 30, 35]
                for s in [-45, -30, -15, 0, 15, 30, 45]]
    pts = [[p, t, s] for p in [0, 10, 20, 30] for t in [0, 10, 20, 30] for s in [0, 30]]
    pts += [[25, 35, 0], [25, -35, 0], [35, 30, 30], [30, 30, 0], [30, -30, 0], [30, -40, 30], [30, -40, 45],
            [40, -30, -60], [-40, -30, -60], [20, 40, -15]]
    return pts


def write_compact(path, res):
    """JSON with one line per scan record"""
    with open(path, "w") as f:
        f.write("{\n")
        keys = list(res)
        for n, k in enumerate(keys):
            v = res[k]
            if isinstance(v, list) and v and isinstance(v[0], dict):
                f.write(' "%s": [\n' % k + ",\n".join("  " + json.dumps(x) for x in v) + "\n ]")
            else:
                f.write(' "%s": %s' % (k, json.dumps(v)))
            f.write(",\n" if n < len(keys) - 1 else "\n")
        f.write("}\n")


def main(wide=False):
    t0 = time.time()
    res = {"torsion": torsion_part(), "tilt_scan": []}
    rob = g.table4()
    for e in grid(wide):
        e = [float(v) for v in e]
        try:
            r, pb = m.solve_case(rob, e, None, False, verbose=False, delta_min=0.01, n_rays=20000, n_seeds=3)
            rec = {"euler": e, "r_star": round(r["r_star"], 7), "center": np.round(r["center"], 4).tolist(),
                   "active": r["active"], "dist_Z": round(r["dist_Z_at_center"]["newton"], 5),
                   "singularity_active": r["singularity_active"]}
        except RuntimeError as ex:
            rec = {"euler": e, "r_star": None, "note": str(ex)}
        res["tilt_scan"].append(rec)
        print(rec, flush=True)
    res["singular_active_orientations"] = [r["euler"] for r in res["tilt_scan"] if r.get("singularity_active")]
    res["settings"] = "per orientation: default region, B&B to 0.01 mm, 3 local starts, 20000 rays"
    name = "msfs_scan_wide.json" if wide else "msfs_scan.json"
    write_compact(os.path.join(g.DATA, name), res)
    print("singular active at", res["singular_active_orientations"], "(%.0f s)" % (time.time() - t0))


if __name__ == "__main__":
    main("--wide" in sys.argv)
