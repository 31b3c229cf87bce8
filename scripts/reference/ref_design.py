"""Reference values for design optimisation of the semi-regular hexapod family (independent of the
Rust code).

Family (leg i = 0..5):
  base angle      th_b,i = 30 - 120 floor(i/2) + (h_b if i even else -h_b),  a_i = (R_b cos, R_b sin, z_b)
  platform angle  th_p,i = 90 - 120 ceil(i/2)  + (-h_p if i even else +h_p), b_i = (R_p cos, R_p sin, z_p)
  stroke [rho_min, rho_max] for every leg.
Objective: the MSFS over the tilt set S = { Rz(a) Ry(t) Rz(-a) : a in [0, 360), t in [0, t_max] }
(a rotation by t about the horizontal axis k(a) = (-sin a, cos a, 0)), centre in the box R:
  r*_S = max_{c in R} min( g_T(c), dist(c, Z_S) ),
  g_T(c) = min_{Q in S} min_i min(|c - c_i(Q)| - rho_min, rho_max - |c - c_i(Q)|),  c_i(Q) = a_i - Q b_i.

Method (semi-infinite programme by exchange, as in ref_msfs_set.py, for the tilt set):
  * inner problem: |c - c_i(Q)|^2 = |c - a_i|^2 + |b_i|^2 + 2 (c - a_i).(Q b_i), so the worst
    orientation of (leg i, rho_min) minimises and that of (leg i, rho_max) maximises
    (c - a_i).(Q b_i) over S; it is taken from a grid in (a, t) (2 deg x 0.5 deg, t = 0 and
    t = t_max included) and refined by L-BFGS-B (analytic gradient, t bounded, a free) from the
    best grid points;
  * outer problem: SLSQP on the epigraph form  max s  s.t.  s <= f_p(c)  over every piece
    p = (constraint, orientation) collected so far, c in R; the worst orientations at the new
    centre are added, until (relaxed value) - g_T(new centre) < 1e-10 mm. The relaxed value is
    an upper bound of the local maximum and g_T(centre) a lower bound;
  * start: the best points of a 10 mm grid of centres over R (g_T from a coarse orientation grid),
    several distinct seeds per design;
  * checks: g_T at the final centre from a finer orientation grid (0.25 deg x 0.05 deg plus
    refinement; this value is r_star), and independently from the trigonometric form: at fixed t,
    (c - a_i).(Q b_i) is a trigonometric polynomial of degree 2 in a, whose extrema are the roots
    of a quartic (401 values of t, 0 and t_max included); the sign of det J sampled on the ball x
    random orientations of S (one sign: the singular set is not active; a sampling argument, not
    a proof).
  * upper bound: g_T <= g_S' for a finite S' in S (the pieces, the worst orientations found and a
    30 deg x 5 deg grid), and g_S' is 1-Lipschitz, so a branch and bound over cells of R (10 mm,
    split in 8 while the bound g_S'(cell centre) + half-diagonal reaches the value found, down to
    half-diagonals below 1e-9 mm) proves r*_S <= upper_bound (up to rounding), independently of
    the inner solver and of the seeds;
  abs_err = 10 x max(1e-9, exchange gap, |exchange - fine grid|, |fine grid - trigonometric|,
  upper_bound - r_star).
The maximum over the continuous square of (R_b, R_p): L-BFGS-B with bounds on r*(R_b, R_p) (every
evaluation a full exchange solve, finite-difference gradient) from the best grid design and from
the centre of the square; one-sided slopes at the maximiser.

Run: python3 scripts/reference/ref_design.py   (writes data/reference/design_grid.json, ~5 min)
"""
import json
import math
import os
import sys
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")          # one core

import numpy as np
import scipy
from scipy.optimize import minimize

import gs_common as g

TABLE4_PARAMS = dict(base_radius=136.013, base_half_angle=17.102, platform_radius=78.924,
                     platform_half_angle=22.34, base_z=23.1, platform_z=-37.1)
STROKE = (454.5, 504.5)
TILT_MAX = 10.0
REGION = np.array([[-250.0, 250.0], [-250.0, 250.0], [300.0, 700.0]])
BASE_RADII = [120.0 + 5 * k for k in range(9)]
PLATFORM_RADII = [60.0 + 5 * k for k in range(9)]


# ------------------------------------------------------------------------------------ geometry
def semi_regular(base_radius, base_half_angle, platform_radius, platform_half_angle, base_z, platform_z):
    i = np.arange(6)
    thb = np.radians(30.0 - 120.0 * (i // 2) + np.where(i % 2 == 0, base_half_angle, -base_half_angle))
    thp = np.radians(90.0 - 120.0 * np.ceil(i / 2) + np.where(i % 2 == 0, -platform_half_angle,
                                                               platform_half_angle))
    a = np.stack([base_radius * np.cos(thb), base_radius * np.sin(thb), np.full(6, base_z)], 1)
    b = np.stack([platform_radius * np.cos(thp), platform_radius * np.sin(thp), np.full(6, platform_z)], 1)
    return a, b


def tilt_matrix(a_deg, t_deg):
    """Rz(a) Ry(t) Rz(-a), explicitly."""
    a, t = math.radians(a_deg), math.radians(t_deg)

    def rz(x):
        return np.array([[math.cos(x), -math.sin(x), 0], [math.sin(x), math.cos(x), 0], [0, 0, 1]])

    ry = np.array([[math.cos(t), 0, math.sin(t)], [0, 1, 0], [-math.sin(t), 0, math.cos(t)]])
    return rz(a) @ ry @ rz(-a)


def rotate(b, a, t):
    """Q(a, t) b for Q = rotation by t about k = (-sin a, cos a, 0) (Rodrigues); a, t in radians,
    broadcast: a, t of shape (N,), b of shape (6, 3) -> (N, 6, 3)."""
    a = np.asarray(a, float)[:, None, None]
    t = np.asarray(t, float)[:, None, None]
    k = np.concatenate([-np.sin(a), np.cos(a), np.zeros_like(a)], 2)   # (N,1,3)
    kxb = np.cross(k, b[None])
    kb = (k * b[None]).sum(2, keepdims=True)
    return b[None] * np.cos(t) + kxb * np.sin(t) + k * kb * (1 - np.cos(t))


def rotate_one(bi, a, t):
    """Q(a, t) bi and its derivatives with respect to a and t (radians)."""
    ca, sa, ct, st = math.cos(a), math.sin(a), math.cos(t), math.sin(t)
    k = np.array([-sa, ca, 0.0])
    kp = np.array([-ca, -sa, 0.0])
    kxb, kpxb = np.cross(k, bi), np.cross(kp, bi)
    kb, kpb = k @ bi, kp @ bi
    q = bi * ct + kxb * st + k * kb * (1 - ct)
    qa = kpxb * st + (kp * kb + k * kpb) * (1 - ct)
    qt = -bi * st + kxb * ct + k * kb * st
    return q, qa, qt


class Design:
    def __init__(self, base_radius, platform_radius, base_half_angle=TABLE4_PARAMS["base_half_angle"],
                 platform_half_angle=TABLE4_PARAMS["platform_half_angle"], base_z=TABLE4_PARAMS["base_z"],
                 platform_z=TABLE4_PARAMS["platform_z"], stroke=STROKE, tilt_max=TILT_MAX, points=None):
        self.params = dict(base_radius=float(base_radius), base_half_angle=float(base_half_angle),
                           platform_radius=float(platform_radius), platform_half_angle=float(platform_half_angle),
                           base_z=float(base_z), platform_z=float(platform_z))
        # points = (a, b) replaces the family's joint centres (used for robots/table4.toml)
        self.a, self.b = semi_regular(**self.params) if points is None else map(np.asarray, points)
        self.rmin, self.rmax = float(stroke[0]), float(stroke[1])
        self.tmax = math.radians(tilt_max)
        self.grids = {}

    # orientation grids (a, t) in radians with the rotated platform points
    def grid(self, da_deg, dt_deg):
        key = (da_deg, dt_deg)
        if key not in self.grids:
            na = int(round(360.0 / da_deg))
            nt = int(round(math.degrees(self.tmax) / dt_deg)) + 1
            A, T = np.meshgrid(np.radians(np.arange(na) * da_deg), np.linspace(0.0, self.tmax, nt), indexing="ij")
            A, T = A.ravel(), T.ravel()
            keep = (T > 0) | (A == 0)           # t = 0 is one orientation
            A, T = A[keep], T[keep]
            self.grids[key] = (A, T, rotate(self.b, A, T))
        return self.grids[key]

    def slack(self, c, i, kind, q):
        d = np.linalg.norm(c - self.a[i] + q)
        return d - self.rmin if kind == 0 else self.rmax - d

    def worst(self, c, grid=(2.0, 0.5), starts=3):
        """for the 12 constraints j = 2 i + kind (kind 0: rho_min, 1: rho_max): the worst
        orientation (a, t) in S at centre c, its rotated platform point and the slack."""
        A, T, QB = self.grid(*grid)
        V = c[None, :] - self.a                          # (6,3)
        W = np.einsum("nij,ij->ni", QB, V)               # (N,6)  v_i . Q b_i
        out = []
        for i in range(6):
            for kind in (0, 1):
                s = 1.0 if kind == 0 else -1.0            # minimise s * v.Qb
                vals = s * W[:, i]
                order = np.argsort(vals)
                cand, seen = [], []
                for n in order[:200]:
                    if all(abs(math.remainder(A[n] - A[m], 2 * math.pi)) > 0.2 or abs(T[n] - T[m]) > 0.05
                           for m in seen):
                        seen.append(n)
                        cand.append(n)
                    if len(cand) >= starts:
                        break
                best = (vals[order[0]], A[order[0]], T[order[0]])
                vi = V[i]
                bi = self.b[i]

                def f(x):
                    q, qa, qt = rotate_one(bi, x[0], x[1])
                    return s * (vi @ q), np.array([s * (vi @ qa), s * (vi @ qt)])

                for n in cand:
                    r = minimize(f, [A[n], T[n]], jac=True, method="L-BFGS-B",
                                 bounds=[(None, None), (0.0, self.tmax)],
                                 options={"ftol": 1e-16, "gtol": 1e-13, "maxiter": 200})
                    if r.fun < best[0]:
                        best = (r.fun, r.x[0], min(max(r.x[1], 0.0), self.tmax))
                _, aw, tw = best
                q = rotate_one(bi, aw, tw)[0]
                out.append((i, kind, aw, tw, q, self.slack(c, i, kind, q)))
        return out

    def g_T(self, c, grid=(2.0, 0.5), starts=3):
        w = self.worst(np.asarray(c, float), grid, starts)
        return min(x[5] for x in w), w

    def g_T_trig(self, c, nt=401):
        """independent check of g_T(c): at fixed t, f(a) = (c - a_i).(Q(a, t) b_i) is a trigonometric
        polynomial of degree 2 in a (Rodrigues form), so its extrema over a are the real angles of
        the roots of the quartic z^2 f'(a) (z = e^{ia}); t runs over a grid of nt values (0 and
        t_max included)."""
        c = np.asarray(c, float)
        ts = np.linspace(0.0, self.tmax, nt)
        a8 = 2 * np.pi * np.arange(8) / 8
        A8, T8 = np.meshgrid(a8, ts, indexing="ij")
        QB = rotate(self.b, A8.ravel(), T8.ravel()).reshape(8, nt, 6, 3)
        V = c[None, :] - self.a
        F = np.einsum("mtij,ij->mti", QB, V)                     # (8, nt, 6), exact samples
        Fh = np.fft.fft(F, axis=0) / 8                            # f(a) = sum_k Fh[k] e^{ika}, |k| <= 2
        f1, f2 = Fh[1], Fh[2]                                     # f = f0 + 2 Re(f1 z + f2 z^2)
        # f'(a) = 2 Re(i f1 z + 2 i f2 z^2) = sum_{k=-2..2} d_k z^k, d_1 = i f1, d_2 = 2 i f2, d_-k = conj
        d2, d1 = 2j * f2, 1j * f1
        coeffs = np.stack([d2, d1, np.zeros_like(d1), np.conj(d1), np.conj(d2)], -1)   # z^4..z^0
        best = {}
        f0 = Fh[0].real
        for it in range(nt):
            for i in range(6):
                cf = coeffs[it, i]
                if np.abs(cf).max() < 1e-12 * (abs(f0[it, i]) + 1):
                    cand = np.array([0.0])                       # t = 0: f is constant in a
                else:
                    z = np.roots(cf)
                    cand = np.concatenate([np.angle(z), a8])     # stationary angles (+ samples)
                zc = np.exp(1j * cand)
                vals = f0[it, i] + 2 * (f1[it, i] * zc + f2[it, i] * zc ** 2).real
                for kind, sg in ((0, 1.0), (1, -1.0)):
                    v = (sg * vals).min()
                    key = (i, kind)
                    if key not in best or v < best[key]:
                        best[key] = v
        vv = (V * V).sum(1) + (self.b * self.b).sum(1)
        out = []
        for i in range(6):
            dmin = math.sqrt(vv[i] + 2 * best[(i, 0)])
            dmax = math.sqrt(vv[i] - 2 * best[(i, 1)])
            out += [dmin - self.rmin, self.rmax - dmax]
        return min(out), out

    # -------------------------------------------------------------------------- outer problem
    def coarse_seeds(self, n_seeds=3, step=10.0):
        xs = np.arange(REGION[0, 0], REGION[0, 1] + 1e-9, step)
        ys = np.arange(REGION[1, 0], REGION[1, 1] + 1e-9, step)
        zs = np.arange(REGION[2, 0], REGION[2, 1] + 1e-9, step)
        X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
        P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
        C0 = self.a - self.b                             # identity: g_T <= g_ws(identity)
        d = np.linalg.norm(P[:, None, :] - C0[None], axis=2)
        gi = np.minimum(d - self.rmin, self.rmax - d).min(1)
        P = P[gi > 0]
        A, T, QB = self.grid(30.0, 5.0)
        gt = np.full(len(P), np.inf)
        for n in range(len(A)):
            Cn = self.a - QB[n]
            d = np.linalg.norm(P[:, None, :] - Cn[None], axis=2)
            gt = np.minimum(gt, np.minimum(d - self.rmin, self.rmax - d).min(1))
        order = np.argsort(-gt)
        seeds = []
        for n in order:
            if gt[n] <= 0 and seeds:
                break
            if all(np.linalg.norm(P[n] - q) > 25.0 for q in seeds):
                seeds.append(P[n])
            if len(seeds) >= n_seeds:
                break
        return seeds, float(gt[order[0]]) if len(order) else -np.inf

    def exchange(self, c0, iters=60, tol=1e-10):
        c = np.asarray(c0, float)
        lo, hi = REGION[:, 0], REGION[:, 1]
        pieces = []                                       # (i, kind, a, t, q)
        gT, w = self.g_T(c)
        hist = []
        t_relax = np.inf
        for it in range(iters):
            for (i, kind, aw, tw, q, v) in w:
                if not any(p[0] == i and p[1] == kind and np.linalg.norm(p[4] - q) < 1e-9 for p in pieces):
                    pieces.append((i, kind, aw, tw, q))
            I = np.array([p[0] for p in pieces])
            K = np.array([p[1] for p in pieces])
            Cp = self.a[I] - np.array([p[4] for p in pieces])    # shell centres of the pieces
            sg = np.where(K == 0, 1.0, -1.0)
            off = np.where(K == 0, -self.rmin, self.rmax)

            def cons(x):
                d = np.linalg.norm(x[:3] - Cp, axis=1)
                return sg * d + off - x[3]

            def cons_jac(x):
                v = x[:3] - Cp
                d = np.linalg.norm(v, axis=1)
                return np.hstack([sg[:, None] * v / d[:, None], -np.ones((len(Cp), 1))])

            x0 = np.concatenate([c, [min(cons(np.concatenate([c, [0.0]])))]])
            r = minimize(lambda x: -x[3], x0, jac=lambda x: np.array([0, 0, 0, -1.0]), method="SLSQP",
                         constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
                         bounds=[(lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2]), (None, None)],
                         options={"ftol": 1e-16, "maxiter": 500})
            xn = r.x
            t_relax = float(min(xn[3], cons(np.concatenate([xn[:3], [0.0]])).min()))
            cn = np.clip(xn[:3], lo, hi)
            gn, wn = self.g_T(cn)
            hist.append((t_relax, gn))
            c, gT, w = cn, gn, wn
            if t_relax - gT < tol and it >= 1:
                break
        return c, gT, t_relax, pieces, len(hist)

    def upper_bound(self, r_lo, orientations, h0=10.0, delta_stop=1e-9, max_cells=400000):
        """r* <= max_c g_S'(c) for any finite S' in S (a minimum over fewer orientations), and
        g_S' is 1-Lipschitz: on a cell with centre m and half-diagonal delta, g_S' <= g_S'(m) + delta.
        Branch and bound over cells of R (edge h0, split in 8) dropping cells whose bound is below
        r_lo, down to delta < delta_stop; returns the upper bound of r* and the cells per level.
        orientations: list of (a, t) in radians (S' = these plus a 30 deg x 5 deg grid)."""
        A, T, QB = self.grid(30.0, 5.0)
        if orientations:
            oa, ot = np.array(orientations, float).T
            QB = np.concatenate([QB, rotate(self.b, oa, ot)])
        Cs = self.a[None] - QB                                 # (M,6,3) shell centres

        def gS(X):
            out = np.empty(len(X))
            for k in range(0, len(X), 4000):
                Y = X[k:k + 4000]
                d = np.sqrt(((Y[:, None, None, :] - Cs[None]) ** 2).sum(-1))   # (n,M,6)
                out[k:k + 4000] = np.minimum(d - self.rmin, self.rmax - d).min(axis=(1, 2))
            return out

        n = np.round((REGION[:, 1] - REGION[:, 0]) / h0).astype(int)
        h = (REGION[:, 1] - REGION[:, 0]) / n
        axes = [REGION[k, 0] + h[k] * (np.arange(n[k]) + 0.5) for k in range(3)]
        M = np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T
        levels = []
        while True:
            delta = 0.5 * float(np.linalg.norm(h))
            ub = gS(M) + delta
            keep = ub >= r_lo
            M, ub = M[keep], ub[keep]
            levels.append(int(len(M)))
            if delta < delta_stop or 8 * len(M) > max_cells:
                return float(ub.max()), delta, levels
            h = h / 2
            off = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * (h / 2)
            M = (M[:, None, :] + off[None]).reshape(-1, 3)

    def det_signs(self, c, r, n=4000, seed=1):
        rng = np.random.default_rng(seed)
        v = rng.normal(size=(n, 3))
        v /= np.linalg.norm(v, axis=1)[:, None]
        P = c[None] + r * rng.uniform(size=(n, 1)) ** (1 / 3) * v
        aa = rng.uniform(0, 2 * math.pi, n)
        tt = self.tmax * np.sqrt(rng.uniform(size=n))     # uniform on the spherical cap (small angle)
        tt[: n // 4] = self.tmax                          # a quarter on the boundary circle t = t_max
        QB = rotate(self.b, aa, tt)                       # (n,6,3)
        L = P[:, None, :] + QB - self.a[None]
        J = np.concatenate([L, np.cross(QB, L)], 2)
        dets = np.linalg.det(J)
        return sorted(set(int(s) for s in np.sign(dets))), float(np.abs(dets).min() / np.abs(dets).max())

    def solve(self, seeds=None, n_seeds=3, final_check=True):
        if seeds is None:
            seeds, _ = self.coarse_seeds(n_seeds)
        best = None
        for s in seeds:
            c, gT, t_relax, pieces, nit = self.exchange(s)
            if best is None or gT > best[1]:
                best = (c, gT, t_relax, pieces, nit)
        c, gT, t_relax, pieces, nit = best
        res = {"r_star_exchange": gT, "relaxed_upper": t_relax, "center": c, "pieces": len(pieces),
               "iterations": nit, "seeds": [np.asarray(s).tolist() for s in seeds]}
        if final_check:
            g_fine, wf = self.g_T(c, grid=(0.25, 0.05), starts=6)
            act = []
            for (i, kind, aw, tw, q, v) in wf:
                if v - g_fine < 1e-6:
                    act.append({"constraint": "leg%d_rho_%s" % (i + 1, "min" if kind == 0 else "max"),
                                "tilt_azimuth": math.degrees(aw) % 360.0, "tilt": math.degrees(tw),
                                "slack_minus_r": v - g_fine})
            g_trig, _ = self.g_T_trig(c)
            ub, ub_delta, ub_levels = self.upper_bound(
                min(gT, g_fine, g_trig), [(p[2], p[3]) for p in pieces] + [(x[2], x[3]) for x in wf])
            signs, rel = self.det_signs(c, g_fine)
            gap = max(t_relax - gT, 0.0)
            res.update({"r_star": g_fine, "g_T_fine_grid": g_fine, "g_T_trig_check": g_trig, "active": act,
                        "upper_bound": ub, "upper_bound_cell_halfdiag": ub_delta,
                        "upper_bound_cells_per_level": ub_levels,
                        "abs_err": 10 * max(1e-9, gap, abs(gT - g_fine), abs(g_fine - g_trig), ub - g_fine),
                        "det_signs_sampled_on_ball": signs, "det_min_over_max_abs": rel})
        return res


# ------------------------------------------------------------------------------------ checks
def check_family():
    a, b = semi_regular(**TABLE4_PARAMS)
    t4 = g.table4()
    err = max(np.abs(a - t4.a).max(), np.abs(b - t4.b).max())
    assert err < 0.01, err
    # the Rodrigues form equals Rz(a) Ry(t) Rz(-a)
    rng = np.random.default_rng(3)
    for _ in range(20):
        ad, td = rng.uniform(0, 360), rng.uniform(0, TILT_MAX)
        Q = tilt_matrix(ad, td)
        q = rotate(b, np.radians([ad]), np.radians([td]))[0]
        assert np.abs(q - b @ Q.T).max() < 1e-12
        q1, qa, qt = rotate_one(b[0], math.radians(ad), math.radians(td))
        h = 1e-6
        qa_fd = (rotate_one(b[0], math.radians(ad) + h, math.radians(td))[0]
                 - rotate_one(b[0], math.radians(ad) - h, math.radians(td))[0]) / (2 * h)
        qt_fd = (rotate_one(b[0], math.radians(ad), math.radians(td) + h)[0]
                 - rotate_one(b[0], math.radians(ad), math.radians(td) - h)[0]) / (2 * h)
        assert np.abs(qa - qa_fd).max() < 1e-6 and np.abs(qt - qt_fd).max() < 1e-6
    return float(err)


def member(rb, rp, seeds=None, final_check=True, **kw):
    d = Design(rb, rp, **kw)
    return d.solve(seeds=seeds, final_check=final_check)


def jsonable(res):
    out = {}
    for k, v in res.items():
        out[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return out


def main():
    t_start = time.time()
    fam_err = check_family()
    print("family reproduces Table IV: max coordinate difference %.2e mm" % fam_err, flush=True)

    # 3. the Table IV member
    t4 = member(TABLE4_PARAMS["base_radius"], TABLE4_PARAMS["platform_radius"])
    print("table4 member: r* = %.10f  err %.1e  centre %s  active %s  det signs %s" % (
        t4["r_star"], t4["abs_err"], np.round(t4["center"], 6).tolist(),
        [a["constraint"] for a in t4["active"]], t4["det_signs_sampled_on_ball"]), flush=True)

    # 1. the grid
    nb, npf = len(BASE_RADII), len(PLATFORM_RADII)
    R = np.zeros((nb, npf))
    E = np.zeros((nb, npf))
    cells = [[None] * npf for _ in range(nb)]
    for ib, rb in enumerate(BASE_RADII):
        for ip, rp in enumerate(PLATFORM_RADII):
            t0 = time.time()
            res = member(rb, rp)
            R[ib, ip], E[ib, ip] = res["r_star"], res["abs_err"]
            cells[ib][ip] = res
            print("R_b=%5.1f R_p=%5.1f  r*=%.10f err=%.1e gap=%.1e c=%s act=%s det=%s (%.1fs, %d it)" % (
                rb, rp, res["r_star"], res["abs_err"], res["relaxed_upper"] - res["r_star_exchange"],
                np.round(res["center"], 4).tolist(), [a["constraint"] for a in res["active"]],
                res["det_signs_sampled_on_ball"], time.time() - t0, res["iterations"]), flush=True)

    # 2. maximum over the continuous square
    ib, ip = np.unravel_index(np.argmax(R), R.shape)
    best_grid = (BASE_RADII[ib], PLATFORM_RADII[ip], R[ib, ip])
    print("best grid design", best_grid, flush=True)
    lo = np.array([BASE_RADII[0], PLATFORM_RADII[0]])
    hi = np.array([BASE_RADII[-1], PLATFORM_RADII[-1]])
    cache = {}

    def neg_r(x):
        x = np.clip(x, lo, hi)
        key = (round(x[0], 12), round(x[1], 12))
        if key not in cache:
            near = cells[int(round((x[0] - lo[0]) / 5))][int(round((x[1] - lo[1]) / 5))]
            res = member(x[0], x[1], seeds=[near["center"]], final_check=False)
            cache[key] = res["r_star_exchange"]
            print("   opt eval R_b=%.6f R_p=%.6f r=%.10f" % (x[0], x[1], cache[key]), flush=True)
        return -cache[key]

    runs = []
    for x0 in (np.array(best_grid[:2], float), 0.5 * (lo + hi)):
        opt = minimize(neg_r, x0, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                       options={"eps": 1e-4, "ftol": 1e-15, "gtol": 1e-9, "maxiter": 100})
        runs.append({"start": x0.tolist(), "end": np.clip(opt.x, lo, hi).tolist(), "r_star": float(-opt.fun),
                     "evaluations": int(opt.nfev), "message": str(opt.message)})
        print("L-BFGS-B from %s -> %s r=%.10f (%d evaluations)" % (x0, opt.x, -opt.fun, opt.nfev), flush=True)
    xm = np.array(max(runs, key=lambda r: r["r_star"])["end"])
    if -neg_r(xm) < best_grid[2]:
        xm = np.array(best_grid[:2], float)
    at_corner = bool(all(min(abs(xm[k] - lo[k]), abs(xm[k] - hi[k])) < 1e-6 for k in range(2)))
    on_edge = [bool(min(abs(xm[k] - lo[k]), abs(xm[k] - hi[k])) < 1e-6) for k in range(2)]
    mres = member(xm[0], xm[1], seeds=[cells[ib][ip]["center"]])
    # one-sided derivatives at the maximiser (finite differences into the square)
    slopes = {}
    for k, name in enumerate(("base_radius", "platform_radius")):
        h = 1e-3
        step = np.zeros(2)
        step[k] = -h if xm[k] >= hi[k] - 1e-9 else h
        slopes[name] = (-neg_r(xm + step) - mres["r_star_exchange"]) / step[k]
    # monotonicity of the grid values
    mono = {"increasing_in_base_radius": bool(np.all(np.diff(R, axis=0) > 0)),
            "decreasing_in_platform_radius": bool(np.all(np.diff(R, axis=1) < 0))}
    print("max: R_b=%.8f R_p=%.8f r*=%.10f corner=%s edge=%s slopes %s grid %s" % (
        xm[0], xm[1], mres["r_star"], at_corner, on_edge, slopes, mono), flush=True)

    # the Table IV robot with the coordinates of robots/table4.toml (2 decimals)
    t4r = g.table4()
    t4f = member(0.0, 0.0, points=(t4r.a, t4r.b))
    print("robots/table4.toml: r* = %.10f  err %.1e  centre %s" % (
        t4f["r_star"], t4f["abs_err"], np.round(t4f["center"], 6).tolist()), flush=True)

    runtime = time.time() - t_start
    out = {
        "description": "MSFS over the tilt set (tilt <= 10 deg in every direction, no torsion) of the "
                       "semi-regular hexapod family over a grid of base and platform radii; "
                       "see data/reference/README.md",
        "family": {
            "definition": "leg i = 0..5: th_b = 30 - 120 floor(i/2) + (h_b if i even else -h_b), "
                          "a_i = (R_b cos th_b, R_b sin th_b, z_b); th_p = 90 - 120 ceil(i/2) + "
                          "(-h_p if i even else +h_p), b_i = (R_p cos th_p, R_p sin th_p, z_p); angles in deg",
            "fixed": {"base_half_angle": TABLE4_PARAMS["base_half_angle"],
                      "platform_half_angle": TABLE4_PARAMS["platform_half_angle"],
                      "base_z": TABLE4_PARAMS["base_z"], "platform_z": TABLE4_PARAMS["platform_z"],
                      "stroke": list(STROKE)},
            "base_radius_range": [BASE_RADII[0], BASE_RADII[-1]],
            "platform_radius_range": [PLATFORM_RADII[0], PLATFORM_RADII[-1]],
            "table4_max_coordinate_difference": fam_err,
        },
        "orientation": {"tilt_max": TILT_MAX, "torsion": [0, 0],
                        "set": "Rz(a) Ry(t) Rz(-a), a in [0, 360), t in [0, tilt_max]"},
        "region": REGION.tolist(),
        "ball_in_region": False,
        "grid": {
            "base_radius": BASE_RADII,
            "platform_radius": PLATFORM_RADII,
            "layout": "r_star[i][j] is the design (base_radius[i], platform_radius[j])",
            "r_star": R.tolist(),
            "abs_err": E.tolist(),
            "upper_bound": [[cells[i][j]["upper_bound"] for j in range(npf)] for i in range(nb)],
            "centers": [[np.asarray(cells[i][j]["center"]).tolist() for j in range(npf)] for i in range(nb)],
            "active": [[[a["constraint"] for a in cells[i][j]["active"]] for j in range(npf)] for i in range(nb)],
            "det_signs_sampled_on_ball": [[cells[i][j]["det_signs_sampled_on_ball"] for j in range(npf)]
                                          for i in range(nb)],
            "max_abs_diff_fine_grid_vs_trigonometric": float(max(
                abs(cells[i][j]["r_star"] - cells[i][j]["g_T_trig_check"]) for i in range(nb) for j in range(npf))),
            "all_active_at_tilt_max": bool(all(abs(a["tilt"] - TILT_MAX) < 1e-9 for i in range(nb)
                                               for j in range(npf) for a in cells[i][j]["active"])),
            "n_active": [[len(cells[i][j]["active"]) for j in range(npf)] for i in range(nb)],
            "max_exchange_gap": float(max(cells[i][j]["relaxed_upper"] - cells[i][j]["r_star_exchange"]
                                          for i in range(nb) for j in range(npf))),
        },
        "max": {
            "base_radius": float(xm[0]), "platform_radius": float(xm[1]),
            "r_star": mres["r_star"], "abs_err": mres["abs_err"], "upper_bound": mres["upper_bound"],
            "center": np.asarray(mres["center"]).tolist(),
            "active": mres["active"], "at_corner": at_corner,
            "on_edge": {"base_radius": on_edge[0], "platform_radius": on_edge[1]},
            "one_sided_slopes_into_square": slopes,
            "best_grid_point": {"base_radius": best_grid[0], "platform_radius": best_grid[1],
                                "r_star": float(best_grid[2])},
            "optimiser": "L-BFGS-B with bounds (finite-difference gradient, step 1e-4), from the best grid "
                         "point and from the centre of the square",
            "optimiser_runs": runs,
            "grid_monotonicity": mono,
            "det_signs_sampled_on_ball": mres["det_signs_sampled_on_ball"],
        },
        "table4": {"params": TABLE4_PARAMS, "stroke": list(STROKE), **{k: jsonable(t4)[k] for k in (
            "r_star", "abs_err", "upper_bound", "center", "active", "relaxed_upper", "r_star_exchange",
            "det_signs_sampled_on_ball", "pieces", "iterations")},
                   "rounded_coordinates": {
                       "note": "the same method for the 2-decimal coordinates of robots/table4.toml",
                       **{k: jsonable(t4f)[k] for k in ("r_star", "abs_err", "upper_bound", "center", "active",
                                                        "det_signs_sampled_on_ball")}}},
        "method": "exchange method (semi-infinite programme): worst orientation per constraint from a "
                  "2 x 0.5 deg (a, t) grid refined by L-BFGS-B, SLSQP epigraph outer problem over the "
                  "collected pieces until relaxed value - g_T < 1e-10; r_star = g_T at the final centre "
                  "from a 0.25 x 0.05 deg grid plus refinement, checked by the trigonometric-quartic "
                  "form; upper_bound from a Lipschitz branch and bound over R with a finite orientation "
                  "subset; abs_err = 10 x max(1e-9, gap, |exchange - fine|, |fine - trigonometric|, "
                  "upper_bound - r_star); "
                  "singular set checked inactive by sampling the sign of det J (4000 points)",
        "provenance": "scripts/reference/ref_design.py (Python %s, numpy %s, scipy %s); run time %.0f s on one "
                      "core" % (sys.version.split()[0], np.__version__, scipy.__version__, runtime),
    }
    with open(os.path.join(g.DATA, "design_grid.json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print("done in %.0f s" % runtime, flush=True)


if __name__ == "__main__":
    if len(sys.argv) > 2:   # quick look at one design: ref_design.py R_b R_p
        r = member(float(sys.argv[1]), float(sys.argv[2]))
        print({k: (np.round(v, 10).tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()})
    else:
        main()
