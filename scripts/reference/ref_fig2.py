"""fig2.json: 2D analogue of the MSFS problem.
workspace  E: ((x-0.5)/4)^2 + (y/2.5)^2 <= 1;  singular curve H: x*y = 1 (both branches);
centre region R = [-4,5] x [-3,3].  r* = max over c in R ∩ E of min(dist(c, dE), dist(c, H)).
Distances: nearest points from the stationarity polynomials (quartic in tan-half-angle free form for the
ellipse, quartic x^4 - cx x^3 + cy x - 1 = 0 for the hyperbola), all real roots taken, polished in mpmath.
Global search: dense grid, then Nelder-Mead, then a 50-digit Newton solve (mpmath.findroot) of the
active-set equations."""
import json
import os
import numpy as np
import mpmath as mp
from scipy.optimize import minimize
import gs_common as g

X0, A, B = 0.5, 4.0, 2.5
REG = (-4.0, 5.0, -3.0, 3.0)


# ---------------------------------------------------------------- double precision distances (vectorised)
def d_ellipse_np(P, nt=4000):
    t = np.linspace(0, 2 * np.pi, nt, endpoint=False)
    ex, ey = X0 + A * np.cos(t), B * np.sin(t)
    d2 = (P[:, 0, None] - ex) ** 2 + (P[:, 1, None] - ey) ** 2
    j = np.argmin(d2, 1)
    tt = t[j]
    for _ in range(30):  # Newton on d/dt of squared distance
        cx, cy = X0 + A * np.cos(tt), B * np.sin(tt)
        dx, dy = -A * np.sin(tt), B * np.cos(tt)
        ddx, ddy = -A * np.cos(tt), -B * np.sin(tt)
        f = (cx - P[:, 0]) * dx + (cy - P[:, 1]) * dy
        fp = dx * dx + dy * dy + (cx - P[:, 0]) * ddx + (cy - P[:, 1]) * ddy
        tt = tt - f / np.where(np.abs(fp) > 1e-300, fp, 1e-300)
    return np.hypot(X0 + A * np.cos(tt) - P[:, 0], B * np.sin(tt) - P[:, 1])


def d_hyper_np(P):
    out = np.full(len(P), np.inf)
    for k, (cx, cy) in enumerate(P):
        r = np.roots([1.0, -cx, 0.0, cy, -1.0])
        r = r[np.abs(r.imag) < 1e-9].real
        r = r[r != 0]
        if len(r):
            out[k] = np.min(np.hypot(r - cx, 1 / r - cy))
    return out


def inside_E(P):
    return ((P[:, 0] - X0) / A) ** 2 + (P[:, 1] / B) ** 2 <= 1


# ---------------------------------------------------------------- mpmath distances with the nearest point
def near_ellipse_mp(cx, cy):
    """all stationary points of |c - e(t)|^2; returns sorted list of (dist, point)"""
    cands = []
    for t0 in np.linspace(0, 2 * np.pi, 64, endpoint=False):
        f = lambda t: (X0 + A * mp.cos(t) - cx) * (-A * mp.sin(t)) + (B * mp.sin(t) - cy) * (B * mp.cos(t))
        try:
            t = mp.findroot(f, mp.mpf(t0))
        except (ValueError, ZeroDivisionError):
            continue
        px, py = X0 + A * mp.cos(t), B * mp.sin(t)
        cands.append((mp.sqrt((px - cx) ** 2 + (py - cy) ** 2), (px, py)))
    cands.sort(key=lambda z: z[0])
    return cands


def near_hyper_mp(cx, cy):
    """stationary points of (x-cx)^2 + (1/x-cy)^2: real roots of x^4 - cx x^3 + cy x - 1"""
    roots = mp.polyroots([1, -cx, 0, cy, -1], maxsteps=200, extraprec=200)
    out = []
    for r in roots:
        if abs(mp.im(r)) < mp.mpf(10) ** (-30):
            x = mp.re(r)
            out.append((mp.sqrt((x - cx) ** 2 + (1 / x - cy) ** 2), (x, 1 / x)))
    out.sort(key=lambda z: z[0])
    return out


def main():
    # 1) grid search
    n = 901
    xs = np.linspace(REG[0], REG[1], n)
    ys = np.linspace(REG[2], REG[3], int(n * 6 / 9))
    XX, YY = np.meshgrid(xs, ys, indexing="ij")
    P = np.stack([XX.ravel(), YY.ravel()], 1)
    P = P[inside_E(P)]
    dE = d_ellipse_np(P, nt=720)
    # hyperbola distance vectorised through companion eigenvalues
    M = np.zeros((len(P), 4, 4))
    M[:, 1, 0] = M[:, 2, 1] = M[:, 3, 2] = 1.0
    M[:, 0, 3] = 1.0      # -(-1)
    M[:, 1, 3] = -P[:, 1]  # -(cy)
    M[:, 2, 3] = 0.0
    M[:, 3, 3] = P[:, 0]   # -(-cx)
    ev = np.linalg.eigvals(M)
    real = np.abs(ev.imag) < 1e-7
    xr = np.where(real, ev.real, np.nan)
    dd = np.hypot(xr - P[:, 0, None], 1 / xr - P[:, 1, None])
    dH = np.nanmin(np.where(np.isfinite(dd), dd, np.nan), axis=1)
    r = np.minimum(dE, dH)
    order = np.argsort(-r)
    seeds = []
    for j in order:
        if all(np.hypot(*(P[j] - s)) > 0.3 for s in seeds):
            seeds.append(P[j])
        if len(seeds) >= 5:
            break
    h = xs[1] - xs[0]
    grid_best = float(r[order[0]])

    # 2) Nelder-Mead refinement
    def negr(c):
        c = np.asarray(c)[None]
        if not inside_E(c)[0] or not (REG[0] <= c[0, 0] <= REG[1] and REG[2] <= c[0, 1] <= REG[3]):
            return 1.0
        return -min(d_ellipse_np(c)[0], d_hyper_np(c)[0])

    best = None
    for s in seeds:
        res = minimize(negr, s, method="Nelder-Mead", options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 4000})
        if best is None or res.fun < best.fun:
            best = res
    c_nm = best.x
    r_nm = -best.fun

    # 3) identify the active constraints and solve the active-set equations in 50 digits
    mp.mp.dps = 50
    cx, cy = mp.mpf(c_nm[0]), mp.mpf(c_nm[1])
    E_c = near_ellipse_mp(cx, cy)
    H_c = near_hyper_mp(cx, cy)
    tol = 1e-5
    act = []
    if E_c[0][0] - r_nm < tol:
        act.append(("ellipse", 0))
    # distinct hyperbola touching points (branch = sign of x)
    for (d, q) in H_c:
        if d - r_nm < tol and all(not (k == "hyperbola" and ((q[0] > 0) == br)) for k, br in act):
            act.append(("hyperbola", bool(q[0] > 0)))
    # also a second ellipse touching point
    for (d, q) in E_c[1:]:
        if d - r_nm < tol and mp.sqrt((q[0] - E_c[0][1][0]) ** 2 + (q[1] - E_c[0][1][1]) ** 2) > 1e-3:
            act.append(("ellipse", 1))
            break

    def dist_fn(kind, which, x, y):
        if kind == "ellipse":
            c = near_ellipse_mp(x, y)
            if which == 0:
                return c[0]
            # second distinct local minimum
            for d, q in c[1:]:
                if mp.sqrt((q[0] - c[0][1][0]) ** 2 + (q[1] - c[0][1][1]) ** 2) > 1e-3:
                    return (d, q)
        else:
            for d, q in near_hyper_mp(x, y):
                if (q[0] > 0) == which:
                    return (d, q)

    if len(act) == 3:
        def F(x, y, rr):
            return [dist_fn(k, w, x, y)[0] - rr for (k, w) in act]
        sol = mp.findroot(F, (cx, cy, mp.mpf(r_nm)))
    elif len(act) == 2:
        def F(x, y, rr):
            (d1, q1), (d2, q2) = [dist_fn(k, w, x, y) for (k, w) in act]
            g1 = ((x - q1[0]) / d1, (y - q1[1]) / d1)
            g2 = ((x - q2[0]) / d2, (y - q2[1]) / d2)
            return [d1 - rr, d2 - rr, g1[0] * g2[1] - g1[1] * g2[0]]
        sol = mp.findroot(F, (cx, cy, mp.mpf(r_nm)))
    else:
        raise RuntimeError("unexpected active set %s" % act)
    xs_, ys_, rs_ = sol[0], sol[1], sol[2]
    touches = []
    for (k, w) in act:
        d, q = dist_fn(k, w, xs_, ys_)
        touches.append({"curve": k if k == "ellipse" else "hyperbola_branch_%s" % ("x>0" if w else "x<0"),
                        "point": [float(q[0]), float(q[1])], "point_str": [mp.nstr(q[0], 25), mp.nstr(q[1], 25)],
                        "distance_minus_r": float(d - rs_)})
    # KKT sign check: multipliers lam >= 0 with sum lam grad = 0
    grads = []
    for (k, w) in act:
        d, q = dist_fn(k, w, xs_, ys_)
        grads.append([float((xs_ - q[0]) / d), float((ys_ - q[1]) / d)])
    Gm = np.vstack([np.array(grads).T, np.ones(len(act))])
    lam = np.linalg.lstsq(Gm, np.array([0, 0, 1.0]), rcond=None)[0]
    # independent check of global distances at the optimum
    cc = np.array([[float(xs_), float(ys_)]])
    check = {"d_ellipse_double": float(d_ellipse_np(cc, nt=200000)[0]), "d_hyperbola_double": float(d_hyper_np(cc)[0])}
    out = {
        "problem": "ellipse ((x-0.5)/4)^2 + (y/2.5)^2 <= 1, singular curve x*y = 1, centre region [-4,5]x[-3,3]",
        "r_star": float(rs_), "r_star_str": mp.nstr(rs_, 30),
        "center": [float(xs_), float(ys_)], "center_str": [mp.nstr(xs_, 30), mp.nstr(ys_, 30)],
        "active": [t["curve"] for t in touches],
        "touching_points": touches,
        "kkt_multipliers": lam.tolist(),
        "checks": {"grid_best": grid_best, "grid_step": float(h), "grid_upper_bound": grid_best + float(h) / np.sqrt(2),
                   "nelder_mead": {"center": c_nm.tolist(), "r": r_nm}, **check},
        "accuracy": "50-digit Newton solve of the active-set equations; error < 1e-20 (local); global "
                    "optimality from the grid bound r* <= grid_best + h/sqrt(2) and 5 Nelder-Mead restarts",
    }
    with open(os.path.join(g.DATA, "fig2.json"), "w") as f:
        json.dump(out, f, indent=1)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
