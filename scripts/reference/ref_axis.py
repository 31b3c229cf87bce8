"""axis_span.json: axis span of the upper workspace component of Table IV at identity, and exact K
in det J = K (z - 60.2)^3 (exact rational arithmetic with the decimal inputs read as exact rationals)."""
import json
import os
import time
import sympy as sp
import mpmath as mp
from scipy.optimize import brentq
import gs_common as g


def exact_detJ_identity():
    s = g.TABLE4_STR
    R = sp.Rational
    x, y, z = sp.symbols("x y z")
    rows = []
    for i in range(6):
        a = [R(s["xa"][i]), R(s["ya"][i]), R(s["za"][i])]
        b = [R(s["xb"][i]), R(s["yb"][i]), R(s["zb"][i])]
        l = [x + b[0] - a[0], y + b[1] - a[1], z + b[2] - a[2]]  # Q = I
        m = [b[1] * l[2] - b[2] * l[1], b[2] * l[0] - b[0] * l[2], b[0] * l[1] - b[1] * l[0]]
        rows.append(l + m)
    M = sp.Matrix(rows)
    d = sp.expand(M.det(method="berkowitz"))
    return d, (x, y, z), M


def main():
    t0 = time.time()
    d, (x, y, z), M = exact_detJ_identity()
    z0 = sp.Rational("60.2")
    poly = sp.Poly(d, x, y, z)
    K = poly.coeff_monomial(z ** 3)
    residual = sp.expand(d - K * (z - z0) ** 3)
    assert residual == 0, "det J is not K (z-60.2)^3"
    Kn, Kd = sp.fraction(sp.nsimplify(K))
    with mp.workdps(40):
        Kdec = mp.nstr(mp.mpf(int(Kn)) / int(Kd), 30)
    checks = []
    for p in [("0", "0", "500"), ("10", "-20", "530"), ("-100.5", "37.25", "300"), ("3", "4", "60.2"), ("0", "0", "0")]:
        P = [sp.Rational(v) for v in p]
        val = M.subs({x: P[0], y: P[1], z: P[2]}).det(method="berkowitz")
        formula = K * (P[2] - z0) ** 3
        assert sp.simplify(val - formula) == 0
        with mp.workdps(30):
            checks.append({"p": [float(v) for v in P], "det_exact": str(sp.nsimplify(val)),
                           "det": float(val), "det_str": mp.nstr(mp.mpf(sp.fraction(val)[0]) / sp.fraction(val)[1], 25)})

    # axis span: leg i length^2 on the axis = h_i^2 + (z - 60.2)^2 with h_i^2 = |(c_x, c_y)|^2, exact
    s = g.TABLE4_STR
    h2 = []
    for i in range(6):
        cx = sp.Rational(s["xa"][i]) - sp.Rational(s["xb"][i])
        cy = sp.Rational(s["ya"][i]) - sp.Rational(s["yb"][i])
        h2.append(cx ** 2 + cy ** 2)
    rmin, rmax = sp.Rational("454.5"), sp.Rational("504.5")
    zlo_exact = z0 + sp.sqrt(max(rmin ** 2 - hh for hh in h2))
    zhi_exact = z0 + sp.sqrt(min(rmax ** 2 - hh for hh in h2))
    with mp.workdps(40):
        zlo = mp.mpf(sp.N(zlo_exact, 40).__str__())
        zhi = mp.mpf(sp.N(zhi_exact, 40).__str__())
    # independent check: root finding in double precision on the numeric model
    rob = g.table4()
    import numpy as np
    c = g.shell_centres(rob, g.rot([0, 0, 0]))

    def gws(zz):
        d = np.linalg.norm(c - np.array([0.0, 0.0, zz]), axis=1)
        return np.min(np.minimum(d - rob.rmin, rob.rmax - d))

    zmid = 535.0
    assert gws(zmid) > 0
    zlo_bq = brentq(gws, 400.0, zmid, xtol=1e-13, rtol=1e-15)
    zhi_bq = brentq(gws, zmid, 564.0, xtol=1e-13, rtol=1e-15)
    assert abs(zlo_bq - float(zlo)) < 1e-9 and abs(zhi_bq - float(zhi)) < 1e-9
    out = {
        "robot": "table4",
        "euler_deg": [0.0, 0.0, 0.0],
        "axis": "x = y = 0",
        "z_interval": [float(zlo), float(zhi)],
        "z_interval_str": [mp.nstr(zlo, 25), mp.nstr(zhi, 25)],
        "z_interval_exact": [str(zlo_exact), str(zhi_exact)],
        "z_interval_brentq_double": [zlo_bq, zhi_bq],
        "limiting_legs": {"z_lo": [i + 1 for i in range(6) if h2[i] == min(h2)] ,
                           "z_lo_bound": "rho_min", "z_hi": [i + 1 for i in range(6) if h2[i] == max(h2)],
                           "z_hi_bound": "rho_max"},
        "h2_exact": [str(v) for v in h2],
        "detJ_identity": {
            "formula": "det J(x,y,z) = K * (z - 60.2)^3 (identically in x, y; verified exactly)",
            "K": float(K),
            "K_str": Kdec,
            "K_num": str(Kn),
            "K_den": str(Kd),
            "checks": checks,
        },
    }
    with open(os.path.join(g.DATA, "axis_span.json"), "w") as f:
        json.dump(out, f, indent=1)
    print("axis span", out["z_interval_str"], "K", Kdec, Kn, "/", Kd, "time %.1fs" % (time.time() - t0))


if __name__ == "__main__":
    main()
