"""MSFS (maximal singularity-free sphere) computation.

r(c) = min( g_ws(c), dist(c, Z) [, dist(c, faces of R)] ),  r* = sup_{c in R ∩ W} r(c).

Global part: Lipschitz branch-and-bound on cells of R (r is 1-Lipschitz, so on a cell with centre m and
half-diagonal delta, r <= r_hat(m) + delta, where r_hat uses an UPPER estimate of dist(m, Z) -- the distance
to points that lie on Z -- which keeps the bound valid).  Points of Z are sampled as a cloud (sign changes
of det J along the edges of a fine grid, projected onto Z by Newton), and distances are refined by a Newton
solve of the nearest-point (Lagrange) system started from the nearest cloud points.
Local part: SLSQP on the epigraph form  max t  s.t. t <= each constraint, then Newton on the KKT system of
the identified active set.  dist(c*, Z) is cross-checked by the ray method (smallest positive root of the
cubic det J(c* + s u) over a dense set of directions u)."""
import numpy as np
from scipy.optimize import minimize
from scipy.spatial import cKDTree
import gs_common as g


class Problem:
    def __init__(self, robot, euler, region=None, ball_in_region=False, verbose=True, ignore_singular=False):
        self.ignore_singular = ignore_singular
        self.robot = robot
        self.euler = list(map(float, euler))
        self.Q = g.rot(euler)
        self.C = g.shell_centres(robot, self.Q)
        self.region = np.array(g.default_region(robot, self.Q) if region is None else region, float)
        self.lo = self.region[0::2]
        self.hi = self.region[1::2]
        self.bir = ball_in_region
        self.verbose = verbose
        self.rbound = float(np.min(robot.rmax - robot.rmin) / 2)
        self.P = None
        self.cloud = None

    def log(self, *a):
        if self.verbose:
            print(*a, flush=True)

    # ------------------------------------------------------------------ workspace part
    def shell_vals(self, X):
        d = np.linalg.norm(X[:, None, :] - self.C[None], axis=2)
        return d - self.robot.rmin, self.robot.rmax - d  # (N,6) each

    def gws(self, X):
        a, b = self.shell_vals(X)
        return np.minimum(a.min(1), b.min(1))

    def greg(self, X):
        if not self.bir:
            return np.full(len(X), np.inf)
        return np.minimum((X - self.lo).min(1), (self.hi - X).min(1))

    # ------------------------------------------------------------------ singular surface
    def setup_singular(self, wbox, spacing=1.5):
        """wbox: (lo, hi) bounding box of the centres of interest; Z is sampled in wbox expanded by rbound."""
        lo = np.maximum(wbox[0] - self.rbound - 2 * spacing, -1e9)
        hi = wbox[1] + self.rbound + 2 * spacing
        orig = 0.5 * (lo + hi)
        self.P = g.DetPoly(self.robot, self.euler, orig, scale=50.0)
        gr = self.P.grad(orig[None])[0]
        self.sigma = float(np.linalg.norm(gr)) or 1.0
        n = np.maximum(np.ceil((hi - lo) / spacing).astype(int), 2) + 1
        xs = [np.linspace(lo[k], hi[k], n[k]) for k in range(3)]
        pts = []
        prev = None
        X, Y = np.meshgrid(xs[0], xs[1], indexing="ij")
        for iz, z in enumerate(xs[2]):
            V = self.P.eval(np.stack([X, Y, np.full_like(X, z)], -1))
            for (A, B, PA, PB) in ((V[:-1, :], V[1:, :], (X[:-1, :], Y[:-1, :]), (X[1:, :], Y[1:, :])),
                                   (V[:, :-1], V[:, 1:], (X[:, :-1], Y[:, :-1]), (X[:, 1:], Y[:, 1:]))):
                m = (A * B < 0)
                if m.any():
                    w = A[m] / (A[m] - B[m])
                    px = PA[0][m] + w * (PB[0][m] - PA[0][m])
                    py = PA[1][m] + w * (PB[1][m] - PA[1][m])
                    pts.append(np.stack([px, py, np.full_like(px, z)], 1))
            if prev is not None:
                m = prev[0] * V < 0
                if m.any():
                    w = prev[0][m] / (prev[0][m] - V[m])
                    pz = prev[1] + w * (z - prev[1])
                    pts.append(np.stack([X[m], Y[m], pz], 1))
            prev = (V, z)
        if pts:
            Pc = np.concatenate(pts)
            for _ in range(4):  # project onto Z
                val = self.P.eval(Pc)
                gg = self.P.grad(Pc)
                Pc = Pc - (val / np.maximum((gg * gg).sum(1), 1e-300))[:, None] * gg
            ok = np.abs(self.P.eval(Pc)) <= 1e-9 * self.sigma * 100
            Pc = Pc[ok & np.all(np.isfinite(Pc), 1)]
        else:
            Pc = np.zeros((0, 3))
        self.cloud = Pc
        self.tree = cKDTree(Pc) if len(Pc) else None
        self.zbox = (lo, hi)
        self.log("  Z cloud: %d points in box %s .. %s" % (len(Pc), np.round(lo, 1), np.round(hi, 1)))

    def newton_nearest(self, Cn, Q0, iters=40):
        """vectorised Newton on q - c = lam grad P(q), P(q) = 0.  Returns q, converged mask."""
        q = Q0.copy()
        s = self.sigma
        gq = self.P.grad(q) / s
        lam = ((q - Cn) * gq).sum(1) / np.maximum((gq * gq).sum(1), 1e-300)
        conv = np.zeros(len(q), bool)
        for it in range(iters):
            f = self.P.eval(q) / s
            gq = self.P.grad(q) / s
            H = self.P.hess(q) / s
            F = np.concatenate([q - Cn - lam[:, None] * gq, f[:, None]], 1)
            J = np.zeros((len(q), 4, 4))
            J[:, :3, :3] = np.eye(3)[None] - lam[:, None, None] * H
            J[:, :3, 3] = -gq
            J[:, 3, :3] = gq
            try:
                dx = np.linalg.solve(J, -F[..., None])[..., 0]
            except np.linalg.LinAlgError:
                dx = np.zeros_like(F)
                for k in range(len(q)):
                    dx[k] = np.linalg.lstsq(J[k], -F[k], rcond=None)[0]
            stepn = np.linalg.norm(dx[:, :3], axis=1)
            fac = np.minimum(1.0, 5.0 / np.maximum(stepn, 1e-300))  # trust region 5 mm
            q = q + fac[:, None] * dx[:, :3]
            lam = lam + fac * dx[:, 3]
            conv = (stepn < 1e-11 * (1 + np.linalg.norm(q, axis=1)))
            if conv.all():
                break
        f = self.P.eval(q) / s
        ok = np.all(np.isfinite(q), 1) & (np.abs(f) < 1e-8)
        return q, ok

    def dz_hat(self, X, newton=False, k=4):
        """upper estimate of dist(X, Z): distance to the nearest point of Z found"""
        if self.tree is None:
            return np.full(len(X), np.inf), np.full((len(X), 3), np.nan)
        k = min(k, len(self.cloud))
        d, idx = self.tree.query(X, k=k)
        d = d.reshape(len(X), k)
        idx = idx.reshape(len(X), k)
        best = d[:, 0].copy()
        bq = self.cloud[idx[:, 0]].copy()
        # outside of the sampled box the estimate is useless -> it is still an upper bound, fine
        if newton:
            for j in range(k):
                q, ok = self.newton_nearest(X, self.cloud[idx[:, j]])
                dd = np.where(ok, np.linalg.norm(q - X, axis=1), np.inf)
                better = dd < best
                best[better] = dd[better]
                bq[better] = q[better]
        return best, bq

    def dz_rays(self, c, n=200000, chunk=50000):
        """ray method: min over directions of the smallest positive root of P(c + s u)."""
        U = g.fib_sphere(n)
        best, bu = np.inf, None
        Pn = self.P
        for i in range(0, n, chunk):
            Uc = U[i:i + chunk]
            Cf = Pn.ray_coeffs(np.asarray(c, float)[None][0], Uc) / self.sigma
            s = g.smallest_pos_root_cubic(Cf)
            j = np.argmin(s)
            if s[j] < best:
                best, bu = s[j], Uc[j]
        if bu is None or not np.isfinite(best):
            return np.inf, None
        # refine the direction locally (2-parameter Nelder-Mead in the tangent plane of the best ray)
        e1 = np.cross(bu, [1.0, 0, 0] if abs(bu[0]) < 0.9 else [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(bu, e1)
        cc = np.asarray(c, float)

        def f(ab):
            u = bu + ab[0] * e1 + ab[1] * e2
            u = u / np.linalg.norm(u)
            return g.smallest_pos_root_cubic(Pn.ray_coeffs(cc, u[None]) / self.sigma)[0]

        from scipy.optimize import minimize as _min
        res = _min(f, np.zeros(2), method="Nelder-Mead",
                   options={"xatol": 1e-13, "fatol": 1e-13, "initial_simplex": [[0, 0], [1e-2, 0], [0, 1e-2]],
                            "maxiter": 2000})
        if res.fun < best:
            u = bu + res.x[0] * e1 + res.x[1] * e2
            bu, best = u / np.linalg.norm(u), float(res.fun)
        return best, cc + best * bu

    # ------------------------------------------------------------------ r(c)
    def r_hat(self, X, newton=False):
        d, q = self.dz_hat(X, newton=newton)
        return np.minimum(np.minimum(self.gws(X), self.greg(X)), d), d

    # ------------------------------------------------------------------ global branch and bound
    def bnb(self, h0=10.0, delta_min=2e-3, max_cells=400000, z_spacing=1.5):
        lo, hi = self.lo, self.hi
        n = np.maximum(np.ceil((hi - lo) / h0).astype(int), 1)
        hvec = (hi - lo) / n
        grids = np.meshgrid(*[lo[k] + (np.arange(n[k]) + 0.5) * hvec[k] for k in range(3)], indexing="ij")
        M = np.stack([gg.ravel() for gg in grids], 1)
        delta = 0.5 * np.linalg.norm(hvec)
        ub = np.minimum(self.gws(M), self.greg(M)) + delta
        keep = ub >= 0
        M = M[keep]
        if len(M) == 0:
            raise RuntimeError("empty workspace in region")
        wbox = (np.maximum(M.min(0) - hvec, lo), np.minimum(M.max(0) + hvec, hi))
        if self.ignore_singular:
            self.P = g.DetPoly(self.robot, self.euler, 0.5 * (wbox[0] + wbox[1]), scale=50.0)
            self.sigma = float(np.linalg.norm(self.P.grad(0.5 * (wbox[0] + wbox[1]))[None][0])) or 1.0
            self.cloud, self.tree = np.zeros((0, 3)), None
        else:
            self.setup_singular(wbox, spacing=z_spacing)
        LB, best_c = -np.inf, None
        level = 0
        while True:
            use_newton = delta < 4 * z_spacing
            g1 = np.minimum(self.gws(M), self.greg(M))
            pre = g1 + delta >= max(LB, 0.0)
            M, g1 = M[pre], g1[pre]
            if len(M) == 0:
                raise RuntimeError("workspace empty in region (no centre with g_ws >= 0)")
            d, _ = self.dz_hat(M, newton=use_newton)
            rh = np.minimum(g1, d)
            ub = rh + delta
            # lower bound from the best few centres, distance refined by Newton from several cloud starts
            order = np.argsort(-rh)[:20]
            dd, _ = self.dz_hat(M[order], newton=True, k=8)
            rv = np.minimum(g1[order], dd)
            j = np.argmax(rv)
            if rv[j] > LB:
                LB, best_c = rv[j], M[order][j].copy()
            keep = ub >= LB
            M, ub = M[keep], ub[keep]
            self.log("  level %2d delta=%.4g cells=%d  LB=%.9f  UB=%.9f" % (level, delta, len(M), LB, ub.max()))
            if delta <= delta_min or 8 * len(M) > max_cells:
                break
            # subdivide
            hvec = hvec / 2
            offs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * (hvec / 2)
            M = (M[:, None, :] + offs[None]).reshape(-1, 3)
            delta /= 2
            level += 1
        self.bnb_result = {"LB": float(LB), "UB": float(ub.max()), "delta": float(delta), "cells": int(len(M)),
                           "best_centre": best_c.tolist()}
        return M, ub, LB, best_c

    # ------------------------------------------------------------------ constraint functions for local work
    def constraint_list(self, c, dz_branches):
        """returns list of (kind, index, value, grad, hess) for all t-type constraints at c"""
        out = []
        for i in range(6):
            v = c - self.C[i]
            d = np.linalg.norm(v)
            u = v / d
            Hd = (np.eye(3) - np.outer(u, u)) / d
            out.append(("rho_min", i, d - self.robot.rmin[i], u, Hd))
            out.append(("rho_max", i, self.robot.rmax[i] - d, -u, -Hd))
        if self.bir:
            for k in range(3):
                e = np.zeros(3)
                e[k] = 1
                out.append(("region_lo", k, c[k] - self.lo[k], e, np.zeros((3, 3))))
                out.append(("region_hi", k, self.hi[k] - c[k], -e, np.zeros((3, 3))))
        for b, q0 in enumerate(dz_branches):
            q, ok = self.newton_nearest(c[None], q0[None])
            q = q[0]
            dz_branches[b] = q
            v = c - q
            d = np.linalg.norm(v)
            gr = v / d
            # Hessian of the distance function by central differences of its gradient
            hstep = 1e-4
            H = np.zeros((3, 3))
            for k in range(3):
                e = np.zeros(3)
                e[k] = hstep
                qp, _ = self.newton_nearest((c + e)[None], q[None])
                qm, _ = self.newton_nearest((c - e)[None], q[None])
                gp = (c + e - qp[0]) / np.linalg.norm(c + e - qp[0])
                gm = (c - e - qm[0]) / np.linalg.norm(c - e - qm[0])
                H[:, k] = (gp - gm) / (2 * hstep)
            H = 0.5 * (H + H.T)
            out.append(("singularity", b, d, gr, H))
        return out

    def local_opt(self, c0, dz_branches):
        """SLSQP on (c, t): max t s.t. f_j(c) >= t; centre bounds lo <= c <= hi."""
        branches = [q.copy() for q in dz_branches]

        def cons_f(x):
            c, t = x[:3], x[3]
            vals = [rec[2] - t for rec in self.constraint_list_fast(c, branches)]
            return np.array(vals)

        def cons_j(x):
            c = x[:3]
            rows = [np.concatenate([rec[3], [-1.0]]) for rec in self.constraint_list_fast(c, branches)]
            return np.array(rows)

        r0 = min(rec[2] for rec in self.constraint_list_fast(c0, branches))
        x0 = np.concatenate([c0, [r0]])
        bounds = [(self.lo[k], self.hi[k]) for k in range(3)] + [(None, None)]
        res = minimize(lambda x: -x[3], x0, jac=lambda x: np.array([0, 0, 0, -1.0]), method="SLSQP",
                       bounds=bounds, constraints=[{"type": "ineq", "fun": cons_f, "jac": cons_j}],
                       options={"ftol": 1e-15, "maxiter": 1000})
        return res.x[:3], res.x[3], branches

    def constraint_list_fast(self, c, branches):
        """like constraint_list without Hessians (for SLSQP)"""
        out = []
        v = c[None] - self.C
        d = np.linalg.norm(v, axis=1)
        u = v / d[:, None]
        for i in range(6):
            out.append(("rho_min", i, d[i] - self.robot.rmin[i], u[i]))
            out.append(("rho_max", i, self.robot.rmax[i] - d[i], -u[i]))
        if self.bir:
            for k in range(3):
                e = np.zeros(3)
                e[k] = 1
                out.append(("region_lo", k, c[k] - self.lo[k], e))
                out.append(("region_hi", k, self.hi[k] - c[k], -e))
        for b in range(len(branches)):
            q, ok = self.newton_nearest(c[None], branches[b][None])
            branches[b] = q[0]
            vv = c - q[0]
            dd = np.linalg.norm(vv)
            out.append(("singularity", b, dd, vv / dd))
        return out

    def kkt_polish(self, c, t, branches, tol=1e-6, iters=50):
        """Newton on the KKT system of the active set:
             f_j(c) = t (j in A),  h_k(c) = 0 (active centre bounds),  sum lam_j grad f_j + sum mu_k grad h_k = 0,
             sum lam_j = 1."""
        recs = self.constraint_list(c, branches)
        act = [j for j, r in enumerate(recs) if r[2] - t < tol * max(1, t)]
        cb = []  # active centre bounds (k, sign): h = c_k - lo_k (sign +1) or hi_k - c_k (sign -1)
        for k in range(3):
            if c[k] - self.lo[k] < 1e-7:
                cb.append((k, 1))
            if self.hi[k] - c[k] < 1e-7:
                cb.append((k, -1))
        na, nb = len(act), len(cb)
        # initial multipliers from least squares
        G = np.array([recs[j][3] for j in act]).T  # 3 x na
        Bm = np.array([[s if kk == k else 0 for kk in range(3)] for (k, s) in cb]).T.reshape(3, nb)
        A0 = np.vstack([np.hstack([G, Bm]), np.hstack([np.ones(na), np.zeros(nb)])])
        rhs = np.concatenate([np.zeros(3), [1.0]])
        lm = np.linalg.lstsq(A0, rhs, rcond=None)[0]
        lam, mu = lm[:na], lm[na:]
        x = np.concatenate([c, [t], lam, mu])
        resid = np.inf
        for it in range(iters):
            c, t, lam, mu = x[:3], x[3], x[4:4 + na], x[4 + na:]
            recs = self.constraint_list(c, branches)
            F = []
            Jr = []
            for jj, j in enumerate(act):
                F.append(recs[j][2] - t)
                row = np.zeros(4 + na + nb)
                row[:3] = recs[j][3]
                row[3] = -1
                Jr.append(row)
            for kk, (k, s) in enumerate(cb):
                F.append(s * (c[k] - (self.lo[k] if s > 0 else self.hi[k])))
                row = np.zeros(4 + na + nb)
                row[k] = s
                Jr.append(row)
            stat = np.zeros(3)
            Hs = np.zeros((3, 3))
            for jj, j in enumerate(act):
                stat += lam[jj] * recs[j][3]
                Hs += lam[jj] * recs[j][4]
            for kk, (k, s) in enumerate(cb):
                stat[k] += mu[kk] * s
            for r in range(3):
                F.append(stat[r])
                row = np.zeros(4 + na + nb)
                row[:3] = Hs[r]
                for jj, j in enumerate(act):
                    row[4 + jj] = recs[j][3][r]
                for kk, (k, s) in enumerate(cb):
                    if k == r:
                        row[4 + na + kk] = s
                Jr.append(row)
            F.append(lam.sum() - 1)
            row = np.zeros(4 + na + nb)
            row[4:4 + na] = 1
            Jr.append(row)
            F = np.array(F)
            resid = np.linalg.norm(F)
            if resid < 1e-13:
                break
            dx = np.linalg.lstsq(np.array(Jr), -F, rcond=None)[0]
            x = x + dx
            if np.linalg.norm(dx) < 1e-14:
                break
        c, t, lam, mu = x[:3], x[3], x[4:4 + na], x[4 + na:]
        recs = self.constraint_list(c, branches)
        return c, t, [(recs[j][0], recs[j][1]) for j in act], lam, cb, mu, resid


def distinct(points, sep):
    out = []
    for p in points:
        if all(np.linalg.norm(p - q) > sep for q in out):
            out.append(p)
    return out


def solve_case(robot, euler, region=None, ball_in_region=False, n_seeds=6, verbose=True, h0=10.0,
               z_spacing=1.5, n_rays=200000, delta_min=2e-3, ignore_singular=False):
    pb = Problem(robot, euler, region, ball_in_region, verbose, ignore_singular)
    pb.log("case %s euler=%s region=%s bir=%s" % (robot.name, euler, np.round(pb.region, 4).tolist(), ball_in_region))
    M, ub, LB, best_c = pb.bnb(h0=h0, z_spacing=z_spacing, delta_min=delta_min)
    rh, _ = pb.r_hat(M, newton=True)
    order = np.argsort(-rh)
    seeds = distinct([best_c] + [M[j] for j in order[:2000]], 0.5)[:n_seeds]
    best = None
    for s in seeds:
        branches = []
        if pb.tree is not None:
            d, idx = pb.tree.query(s, k=min(32, len(pb.cloud)))
            qs, ok = pb.newton_nearest(np.repeat(s[None], len(idx), 0), pb.cloud[np.atleast_1d(idx)])
            dd = np.linalg.norm(qs - s, axis=1)
            cand = [qs[j] for j in np.argsort(dd) if ok[j] and dd[j] <= dd[ok].min() + 3.0]
            branches = distinct(cand, 1.0)[:3]
        c, t, branches = pb.local_opt(np.array(s, float), branches)
        # honest re-evaluation of r at c
        dzn, qn = pb.dz_hat(c[None], newton=True, k=16)
        r = min(pb.gws(c[None])[0], pb.greg(c[None])[0], dzn[0])
        pb.log("   seed %s -> c=%s t=%.10f r=%.10f" % (np.round(s, 3), np.round(c, 6), t, r))
        if best is None or r > best[0]:
            best = (r, c, t, branches)
    r, c, t, branches = best
    c, t, active, lam, cb, mu, resid = pb.kkt_polish(c, t, branches)
    # final evaluation
    g_ws = float(pb.gws(c[None])[0])
    g_reg = float(pb.greg(c[None])[0])
    if pb.P is None:
        pb.P = g.DetPoly(robot, euler, c)
        pb.sigma = float(np.linalg.norm(pb.P.grad(c[None])[0])) or 1.0
    dz_ray, q_ray = pb.dz_rays(c, n=n_rays)
    if pb.tree is not None:
        dzn, qn = pb.dz_hat(c[None], newton=True, k=32)
        dz_newton, q_newton = float(dzn[0]), qn[0]
    else:
        qq, ok = pb.newton_nearest(c[None], q_ray[None]) if np.isfinite(dz_ray) else (None, [False])
        dz_newton = float(np.linalg.norm(qq[0] - c)) if ok[0] else float(dz_ray)
        q_newton = qq[0] if ok[0] else q_ray
    r_final = min(g_ws, g_reg) if pb.ignore_singular else min(g_ws, g_reg, dz_newton)
    # second check of dist(c, Z): sign of det J on two fine sphere shells around c
    U = g.fib_sphere(400000)
    shell = {}
    for name, rad in (("inner", dz_newton * (1 - 1e-6)), ("outer", dz_newton * (1 + 1e-4))):
        v = pb.P.eval(c[None] + rad * U)
        shell[name] = {"radius": float(rad), "n_points": len(U), "det_sign_changes": bool(v.min() < 0 < v.max())}
    # touching points
    touch = []
    for (kind, idx) in active:
        if kind in ("rho_min", "rho_max"):
            v = c - pb.C[idx]
            rho = robot.rmin[idx] if kind == "rho_min" else robot.rmax[idx]
            pt = pb.C[idx] + v / np.linalg.norm(v) * rho
            touch.append({"constraint": "leg%d_%s" % (idx + 1, kind), "leg": idx + 1, "point": pt.tolist()})
        elif kind.startswith("region"):
            pt = c.copy()
            pt[idx] = pb.lo[idx] if kind == "region_lo" else pb.hi[idx]
            touch.append({"constraint": "region_%s_%s" % ("xyz"[idx], kind[-2:]), "point": pt.tolist()})
        else:
            q = branches[idx]
            touch.append({"constraint": "singularity", "point": q.tolist(),
                          "det_at_point_rel": float(pb.P.eval(q[None])[0] / pb.sigma)})
    lam_map = [{"constraint": tp["constraint"], "multiplier": float(l)} for tp, l in zip(touch, lam)]
    res = {
        "robot": robot.name, "euler": list(map(float, euler)),
        "region": pb.region.tolist(), "ball_in_region": bool(ball_in_region),
        "r_star": float(r_final), "center": c.tolist(),
        "active": [tp["constraint"] for tp in touch],
        "touching_points": touch,
        "kkt_multipliers": lam_map,
        "active_centre_bounds": [("xyz"[k] + ("_lo" if s > 0 else "_hi")) for (k, s) in cb],
        "g_ws_at_center": g_ws, "dist_region_faces_at_center": (g_reg if np.isfinite(g_reg) else None),
        "dist_Z_at_center": {"newton": dz_newton, "rays": float(dz_ray), "n_rays": n_rays,
                             "nearest_point": np.asarray(q_newton).tolist(),
                             "sphere_shell_sign_check": shell},
        "singularity_active": bool(dz_newton - r_final < 1e-7) and not pb.ignore_singular,
        "singular_constraint_ignored": bool(pb.ignore_singular),
        "accuracy": {
            "kkt_residual": float(resid),
            "local_estimate_abs": float(max(resid, 1e-12) * 10),
            "bnb_lower": pb.bnb_result["LB"], "bnb_upper": pb.bnb_result["UB"],
            "bnb_final_cell_halfdiag": pb.bnb_result["delta"], "bnb_cells_left": pb.bnb_result["cells"],
            "z_cloud_points": int(len(pb.cloud)) if pb.cloud is not None else 0,
        },
        "bound_half_stroke": pb.rbound,
        "meets_half_stroke_bound": bool(r_final <= pb.rbound + 1e-12),
    }
    pb.log("  => r*=%.10f c=%s active=%s dZ(newton)=%.10f dZ(rays)=%.10f bnb=[%.6f, %.6f] kkt=%.1e" % (
        r_final, np.round(c, 8).tolist(), res["active"], dz_newton, dz_ray, pb.bnb_result["LB"],
        pb.bnb_result["UB"], resid))
    return res, pb
