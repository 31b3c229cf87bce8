"""det_samples.json: det J of Table IV at random points for four orientations, mpmath 50 digits.
Each point is stored with 3 decimals; the determinant is computed for the binary64 value of the stored
coordinates (exactly what a JSON reader obtains) and for Q built in 50-digit arithmetic from the degrees."""
import json
import os
import numpy as np
import mpmath as mp
import gs_common as g

EULERS = [[0.0, 0.0, 0.0], [10.0, 5.0, 0.0], [0.0, 0.0, 30.0], [20.0, -15.0, 40.0]]


def main():
    rob = g.table4()
    rng = np.random.default_rng(20240501)
    cases = []
    for e in EULERS:
        pts = np.column_stack([rng.uniform(-150, 150, 50), rng.uniform(-150, 150, 50), rng.uniform(0, 560, 50)])
        pts = np.round(pts, 3)
        dets, dstr, dnorm = [], [], []
        Q = g.rot(e)
        for p in pts:
            d = g.det_mp(rob, e, [float(v) for v in p], dps=50)
            dets.append(float(d))
            dstr.append(mp.nstr(d, 30))
            # scale of the determinant (product of row norms, Hadamard bound) for relative tolerances
            J = g.jac_np(rob, Q, p)
            dnorm.append(float(np.prod(np.linalg.norm(J, axis=1))))
        cases.append({"euler": e, "points": pts.tolist(), "det": dets, "det_str": dstr, "hadamard_bound": dnorm})
    out = {"robot": "table4",
           "note": "det of the unnormalised Jacobian, rows [l_i, (Q b_i) x l_i]; Q = Rz(psi) Ry(theta) Rx(phi), "
                   "euler = [phi, theta, psi] in degrees; det computed with mpmath at 50 digits; det_str has 30 "
                   "significant digits; hadamard_bound = product of row norms of J (upper bound of |det|)",
           "cases": cases}
    with open(os.path.join(g.DATA, "det_samples.json"), "w") as f:
        json.dump(out, f, indent=1)
    # self check against numpy
    for c in cases:
        Q = g.rot(c["euler"])
        err = max(abs(np.linalg.det(g.jac_np(rob, Q, np.array(p))) - d) / h
                  for p, d, h in zip(c["points"], c["det"], c["hadamard_bound"]))
        print("euler", c["euler"], "max |det_np - det_mp| / hadamard = %.2e" % err)


if __name__ == "__main__":
    main()
