"""msfs.json: maximal singularity-free sphere (MSFS) reference cases.  See msfs_core.py for the method."""
import json
import os
import sys
import time
import numpy as np
from scipy.optimize import minimize
import gs_common as g
import msfs_core as m

# orientations of cases e / e2, chosen from the scan in ref_msfs_scan.py (see data/reference/README.md)
EULER_E = [30.0, -40.0, 30.0]
EULER_E2 = [25.0, 35.0, 0.0]


def slab_region(rob, euler, z0, z1):
    R = g.default_region(rob, g.rot(euler))
    R[4], R[5] = z0, z1
    return R


def cases():
    t4 = g.table4()
    return [
        ("a", "table4, identity, default region", t4, [0.0, 0.0, 0.0], None, False),
        ("b", "table4, identity, default x,y range, centre z in [510, 530]", t4, [0.0, 0.0, 0.0],
         slab_region(t4, [0, 0, 0], 510.0, 530.0), False),
        ("c", "as b, ball must lie inside the region", t4, [0.0, 0.0, 0.0],
         slab_region(t4, [0, 0, 0], 510.0, 530.0), True),
        ("d", "table4, euler (10,5,0), default region", t4, [10.0, 5.0, 0.0], None, False),
        ("e", "table4, orientation where the singular surface crosses W and is active", t4, EULER_E, None, False),
        ("e2", "table4, second orientation (tilt only) where the singular surface is active", t4, EULER_E2,
         None, False),
        ("f", "generic robot (robots/generic.toml), identity, default region", g.generic(), [0.0, 0.0, 0.0],
         None, False),
    ]


def canonical_centre_slab(pb, r_star, zc):
    """case c: the maximiser set is {c: z = zc, g_ws(c) >= r_star}; return the global maximiser of g_ws on the
    plane z = zc (dense 1 mm grid over the region, then SLSQP from the best grid points) as a canonical
    representative, and the value of g_ws there."""
    C = pb.C
    xs = np.arange(pb.lo[0], pb.hi[0], 1.0)
    ys = np.arange(pb.lo[1], pb.hi[1], 1.0)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), np.full(X.size, zc)], 1)
    gv = pb.gws(P)
    seeds = m.distinct([P[j] for j in np.argsort(-gv)[:5000]], 5.0)[:8]
    best = None
    for s0 in seeds:
        cons = []
        for i in range(6):
            cons.append({"type": "ineq", "fun": lambda v, i=i: np.linalg.norm([v[0], v[1], zc] - C[i]) - pb.robot.rmin[i] - v[2]})
            cons.append({"type": "ineq", "fun": lambda v, i=i: pb.robot.rmax[i] - np.linalg.norm([v[0], v[1], zc] - C[i]) - v[2]})
        res = minimize(lambda v: -v[2], [s0[0], s0[1], pb.gws(s0[None])[0]], method="SLSQP", constraints=cons,
                       options={"ftol": 1e-15, "maxiter": 500})
        if best is None or -res.fun > -best.fun:
            best = res
    cc = np.array([best.x[0], best.x[1], zc])
    return cc, float(pb.gws(cc[None])[0])


def main(which=None):
    out = []
    for (cid, desc, rob, euler, region, bir) in cases():
        if which and cid not in which:
            continue
        t0 = time.time()
        res, pb = m.solve_case(rob, euler, region, bir, delta_min=2e-5 if cid != "f" else 2e-4)
        res = {"id": cid, "description": desc, **res}
        if cid == "c":
            zc = 0.5 * (region[4] + region[5])
            cc, gmax = canonical_centre_slab(pb, res["r_star"], zc)
            res["maximizer_unique"] = False
            res["note"] = ("r* = (z1 - z0)/2 is attained by every centre with z = %.1f and g_ws >= r*; 'center' is "
                           "the canonical maximiser of g_ws on that plane (g_ws = %.9f there); the branch-and-bound "
                           "bracket is wide only because the maximiser set is a 2D patch" % (zc, gmax))
            res["center"] = cc.tolist()
            res["g_ws_at_center"] = gmax
            res["dist_region_faces_at_center"] = float(pb.greg(cc[None])[0])
            res["touching_points"] = [
                {"constraint": "region_z_lo", "point": [cc[0], cc[1], region[4]]},
                {"constraint": "region_z_hi", "point": [cc[0], cc[1], region[5]]}]
            res["active"] = ["region_z_lo", "region_z_hi"]
            res["kkt_multipliers"] = [{"constraint": "region_z_lo", "multiplier": 0.5},
                                      {"constraint": "region_z_hi", "multiplier": 0.5}]
            dz, _ = pb.dz_rays(cc, n=50000)
            res["dist_Z_at_center"] = {"rays": float(dz), "exact_plane_z_60.2": float(cc[2] - 60.2)}
            res["accuracy"]["bnb_upper_analytic"] = 0.5 * (region[5] - region[4])
        else:
            res["maximizer_unique"] = True
        if rob.name == "table4" and euler == [0.0, 0.0, 0.0]:
            # at identity det J = K (z - 60.2)^3 exactly: Z is the plane z = 60.2
            res["dist_Z_at_center"]["exact_plane_z_60.2"] = float(res["center"][2] - 60.2)
        # independent checks of the touching points
        Q = g.rot(euler)
        for tp in res["touching_points"]:
            pt = np.array(tp["point"])
            tp["dist_to_center_minus_r"] = float(np.linalg.norm(pt - np.array(res["center"])) - res["r_star"])
            if tp["constraint"] == "singularity":
                J = g.jac_np(rob, Q, pt)
                tp["det_mp50_over_hadamard"] = float(g.det_mp(rob, euler, pt.tolist()) / np.prod(np.linalg.norm(J, axis=1)))
            elif tp["constraint"].startswith("leg"):
                i = tp["leg"] - 1
                rho = np.linalg.norm(pt + Q @ rob.b[i] - rob.a[i])
                tp["leg_length_at_point"] = float(rho)
        if cid in ("e", "e2", "f"):
            r2, _ = m.solve_case(rob, euler, region, bir, delta_min=2e-5, ignore_singular=True, verbose=False)
            res["without_singularity"] = {
                "r_star": r2["r_star"], "center": r2["center"], "active": r2["active"],
                "dist_Z_at_that_center": r2["dist_Z_at_center"]["newton"],
                "note": "MSFS of the same case with the singular constraint ignored (largest ball in W)"}
        res["runtime_s"] = round(time.time() - t0, 1)
        out.append(res)
        print("case %s: r* = %.10f  centre = %s  active = %s  (%.0fs)" % (
            cid, res["r_star"], np.round(res["center"], 7).tolist(), res["active"], time.time() - t0), flush=True)
    path = os.path.join(g.DATA, "msfs.json")
    if which and os.path.exists(path):
        old = {c["id"]: c for c in json.load(open(path))["cases"]}
        for c in out:
            old[c["id"]] = c
        out = [old[k] for k in sorted(old)]
    doc = {
        "definition": "r* = sup over centres c in R ∩ W of min(g_ws(c), dist(c, Z) [, dist(c, faces of R) if "
                      "ball_in_region]); region = [x0, x1, y0, y1, z0, z1]; euler = [phi, theta, psi] deg, "
                      "Q = Rz(psi) Ry(theta) Rx(phi); lengths in mm",
        "half_stroke_bound": "r* <= min_i (rho_max_i - rho_min_i)/2",
        "cases": out,
    }
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:] or None)
