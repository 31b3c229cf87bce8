"""Reference values of the MSFS over an orientation set (independent of the Rust code).

r*_S = max_c min( g_T(c), dist(c, Z_S) ),  g_T(c) = min over Q in S of g_W(Q)(c),
g_W(Q)(c) = min_i min(|c - c_i(Q)| - rho_min_i, rho_max_i - |c - c_i(Q)|),  c_i(Q) = a_i - Q b_i.

Method (a semi-infinite programme solved by exchange):
  * inner problem, per centre c and constraint (leg, stroke end): the worst orientation over the
    Euler box, from a dense grid (corners included) refined by L-BFGS-B from the best grid points;
  * outer problem: SLSQP on the epigraph form  max t  s.t.  t <= f_p(c) for every piece
    p = (constraint, orientation) collected so far, then new worst orientations at the new centre
    are added, until the centre and the value no longer move;
  * start: the best point of a coarse grid of centres;
  * checks: g_T at the final centre from an independent finer orientation grid (21^3 points plus
    refinement), and the sign of det J sampled on the ball x orientations (the singular set is
    not active in these cases: det J keeps one sign).
The Fichter case is decided exactly: det J at psi = 90 deg (phi = theta = 0) vanishes on the
grid {0,1,2,3}^3 of positions, with rational arithmetic (fractions.Fraction), as in
ref_det_zero.py (det J has degree <= 3 per coordinate, so it is identically zero).

Run: python3 scripts/reference/ref_msfs_set.py   (writes data/reference/msfs_set.json, ~1 min)
"""
import json
import os
from fractions import Fraction

import numpy as np
from scipy.optimize import minimize

import gs_common as g

ROBOT = g.table4()


def rot(e):
    return g.rot(e)


def centres(Q):
    return ROBOT.a - (Q @ ROBOT.b.T).T


def slack(c, e, j):
    """slack of constraint j = 2 i + (0: rho_min, 1: rho_max) at centre c, orientation e."""
    i = j // 2
    ci = ROBOT.a[i] - rot(e) @ ROBOT.b[i]
    d = np.linalg.norm(np.asarray(c) - ci)
    return d - ROBOT.rmin[i] if j % 2 == 0 else ROBOT.rmax[i] - d


def grid(box, n):
    axes = [np.linspace(lo, hi, n) if hi > lo else np.array([lo]) for lo, hi in box]
    return np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T


def worst(c, box, j, n=9, starts=3):
    """orientation (Euler angles) minimising slack j at c over the box, and the value."""
    pts = grid(box, n)
    vals = np.array([slack(c, e, j) for e in pts])
    order = np.argsort(vals)[:starts]
    best_e, best_v = pts[order[0]], vals[order[0]]
    bounds = [(lo, hi) for lo, hi in box]
    for k in order:
        r = minimize(lambda e: slack(c, e, j), pts[k], method="L-BFGS-B", bounds=bounds,
                     options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 500})
        if r.fun < best_v:
            best_e, best_v = np.clip(r.x, [b[0] for b in box], [b[1] for b in box]), r.fun
    return best_e, float(slack(c, best_e, j))


def g_T(c, box, n=9):
    vals = [worst(c, box, j, n)[1] for j in range(12)]
    return min(vals), vals


def solve(box, c0, iters=30):
    c = np.asarray(c0, float)
    pieces = []
    t_prev = None
    for it in range(iters):
        for j in range(12):
            e, _ = worst(c, box, j)
            if not any(pj == j and np.allclose(pe, e, atol=1e-9) for pj, pe in pieces):
                pieces.append((j, e))
        x0 = np.concatenate([c, [min(slack(c, e, j) for j, e in pieces)]])
        cons = [{"type": "ineq", "fun": (lambda x, j=j, e=e: slack(x[:3], e, j) - x[3])}
                for j, e in pieces]
        r = minimize(lambda x: -x[3], x0, method="SLSQP", constraints=cons,
                     options={"ftol": 1e-15, "maxiter": 1000})
        c = r.x[:3]
        t, _ = g_T(c, box)
        if t_prev is not None and abs(t - t_prev) < 1e-12 and it > 2:
            break
        t_prev = t
    return c, t, pieces


def det_j(Q, p):
    rows = []
    for i in range(6):
        u = Q @ ROBOT.b[i]
        l = p + u - ROBOT.a[i]
        rows.append(np.concatenate([l, np.cross(u, l)]))
    return np.linalg.det(np.array(rows))


def det_sign_check(c, r, box, n=4000, seed=1):
    rng = np.random.default_rng(seed)
    signs = set()
    for _ in range(n):
        v = rng.normal(size=3)
        v /= np.linalg.norm(v)
        p = c + r * rng.uniform() ** (1 / 3) * v
        e = [rng.uniform(lo, hi) for lo, hi in box]
        signs.add(np.sign(det_j(rot(e), p)))
    return sorted(int(s) for s in signs)


def fichter_exact():
    """det J at Rz(90 deg) (entries 0, +-1: exact) on the grid {0,1,2,3}^3, rationals."""
    s = g.TABLE4_STR
    a = [[Fraction(s["xa"][i]), Fraction(s["ya"][i]), Fraction(s["za"][i])] for i in range(6)]
    b = [[Fraction(s["xb"][i]), Fraction(s["yb"][i]), Fraction(s["zb"][i])] for i in range(6)]
    Q = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]

    def det(m):
        m = [row[:] for row in m]
        n, d = len(m), Fraction(1)
        for k in range(n):
            p = next((r for r in range(k, n) if m[r][k] != 0), None)
            if p is None:
                return Fraction(0)
            if p != k:
                m[k], m[p] = m[p], m[k]
                d = -d
            d *= m[k][k]
            for r in range(k + 1, n):
                f = m[r][k] / m[k][k]
                for cc in range(k, n):
                    m[r][cc] -= f * m[k][cc]
        return d

    values = []
    for x in range(4):
        for y in range(4):
            for z in range(4):
                rows = []
                for i in range(6):
                    u = [sum(Q[r][k] * b[i][k] for k in range(3)) for r in range(3)]
                    l = [Fraction(p) + u[r] - a[i][r] for r, p in enumerate((x, y, z))]
                    m = [u[1] * l[2] - u[2] * l[1], u[2] * l[0] - u[0] * l[2],
                         u[0] * l[1] - u[1] * l[0]]
                    rows.append(l + m)
                values.append(det(rows))
    return all(v == 0 for v in values)


def coarse_start(box):
    """best centre of a 1 mm grid near the platform's home position, g_T from a 3^3 grid of
    orientations (vectorised)."""
    xs = np.arange(-40.0, 40.01, 1.0)
    zs = np.arange(500.0, 560.01, 1.0)
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    g_min = np.full(len(P), np.inf)
    for e in grid(box, 3):
        C = centres(rot(e))
        d = np.linalg.norm(P[:, None, :] - C[None], axis=2)
        g_min = np.minimum(g_min, np.minimum(d - ROBOT.rmin, ROBOT.rmax - d).min(1))
    return P[np.argmax(g_min)]


def case(cid, spec):
    box = [tuple(map(float, r.split(":"))) for r in spec.split(",")]
    c0 = coarse_start(box)
    c, t, pieces = solve(box, c0)
    t_fine, vals = g_T(c, box, n=21)
    act = [("leg%d_rho_%s" % (j // 2 + 1, "min" if j % 2 == 0 else "max"))
           for j in range(12) if vals[j] - t_fine < 1e-7]
    signs = det_sign_check(c, t_fine, box)
    err = max(1e-7, abs(t - t_fine) * 10)
    print(cid, spec, "r* =", repr(t_fine), "centre", c.tolist(), "active", act, "det signs", signs)
    return {
        "id": cid,
        "robot": "table4",
        "euler_range": spec,
        "r_star": t_fine,
        "abs_err": err,
        "center": c.tolist(),
        "active": act,
        "g_T_exchange": t,
        "g_T_fine_grid": t_fine,
        "det_signs_sampled_on_ball": signs,
        "pieces": len(pieces),
    }


def main():
    cases = [
        case("euler5", "-5:5,-5:5,-5:5"),
        case("torsion20_30", "-5:5,-5:5,20:30"),
        case("euler2", "-2:2,-2:2,-2:2"),
    ]
    fz = fichter_exact()
    print("fichter: det J == 0 at psi = 90:", fz)
    cases.append({
        "id": "fichter",
        "robot": "table4",
        "euler_range": "-2:2,-2:2,85:95",
        "det_identically_zero": fz,
        "orientation": [0, 0, 90],
        "note": "det J vanishes on {0,1,2,3}^3 at Q = Rz(90 deg) in exact rationals: every pose "
                "of that orientation of the set is singular, no ball is admissible",
    })
    out = {
        "description": "MSFS over Euler-angle boxes of orientations, Table IV robot, default "
                       "region; see data/reference/README.md",
        "method": "exchange method (semi-infinite programme): dense orientation grid + L-BFGS-B "
                  "inner worst orientations, SLSQP epigraph outer problem; fine 21^3 grid check",
        "cases": cases,
    }
    with open(os.path.join(g.DATA, "msfs_set.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
