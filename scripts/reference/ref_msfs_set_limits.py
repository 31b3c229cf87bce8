"""msfs_set_limits.json: the MSFS over an orientation set S when passive-joint limits or leg
interference, not only the strokes, limit the ball (independent of the Rust code).

The quantity.  r*_S = max_c r_S(c),  r_S(c) = min over Q in S of min over the constraints of
  * strokes:  |c - C_i(Q)| - rho_min_i  and  rho_max_i - |c - C_i(Q)|,  C_i(Q) = a_i - Q b_i;
  * joint limits: with x = c - C_i(Q) (the leg vector l_i when the platform is at c) and the axis
    v (base: the fixed axis; platform: Q u), the distance from c to the outside of the cone
    { angle(x, v) <= alpha } is |x| sin(alpha - theta), theta = angle(x, v); for alpha < 90 deg
    this is  sin(alpha) (x.v) - cos(alpha) |x_perp|  (x_perp: the part of x normal to v), a
    smooth expression, 1-Lipschitz in c (it is minus the distance outside the cone);
  * interference of legs i, j (segments S_i = [a_i, p + Q b_i], D = (d_i + d_j)/2): the points
    of S_i, S_j at parameters s, t differ by (s - t) p + v(s, t), v = a_i - a_j + s (Q b_i - a_i)
    - t (Q b_j - a_j), so the interfering positions are the union over s != t of the balls
    B(-v/(s - t), D/|s - t|) and their distance from c is
    min_{s,t} (|(s - t) c + v| - D)/|s - t|  (as in ref_msfs_interference.py).
Every term is the (signed) distance from c to the infeasible set of one constraint at one Q,
so the ball B(c, r_S(c)) lies in the workspace at every orientation of S. The singular set is
not included: for each case det J is sampled on the final ball x S and keeps one sign
(`det_signs_sampled_on_ball`), so it is not active there (a sampling argument, not a proof).

The method (a semi-infinite max-min solved by exchange, as in ref_msfs_set.py):
  * inner problem: for a centre c and each constraint (12 strokes, 12 joints, 15 pairs), the worst
    orientation over S (and, for a pair, the worst (s, t)) from a dense grid (the box corners
    included; 9 x 9 (x 9) orientations, 21 x 21 (s, t)) refined by L-BFGS-B from the best grid
    points; each worst point gives a piece, a smooth function of c: a sphere distance
    |c - m| - R (strokes, and one ball of a pair), minus a sphere distance R - |c - m|, or a
    cone expression (joints);
  * outer problem: SLSQP on the epigraph form max t s.t. t <= f_p(c) for every piece collected so
    far (analytic gradients); new worst pieces at the new centre are added until the relaxed
    value and r_S at its centre agree (gap below 1e-10 mm) or the iteration stops;
  * start: the best centre of a coarse grid (r over a 3^k orientation grid, closed-form terms).
Checks and bounds:
  * `value`: r_S at the final centre with an independent finer inner problem (21 points per
    angle of the box, 41 x 41 (s, t), refined by L-BFGS-B from the 4 best): a lower estimate of
    r*_S (exact if the inner minimisation is global);
  * `upper`: every piece is 1-Lipschitz in c and r_S <= F = min over a finite set of pieces
    (finite subset of S, and of the (s, t) balls), so a branch and bound over cells of the centre
    box (bound F(cell centre) + half-diagonal) proves r*_S <= max F <= `upper`, up to rounding;
    the pieces are the collected ones plus strokes and joints at a 5^k grid of orientations;
    cells whose bound stays above the value get the worst pieces at their centre added (this
    only lowers F, so earlier bounds stay valid);
  * the centre lies in the default region at every grid orientation (so the region is not
    active), and det J keeps one sign on 4000 samples of ball x S.
  * for joints and pairs, the distance at the worst orientation is also computed directly:
    min |p - c| subject to the violated constraint itself (SLSQP, `direct_distance`).
Cases (a robot file and a set; `cli` gives the matching `gough msfs` flags):
  joints12_*: data/reference/table4-joints-12.toml (Table IV, 12 deg at both joints, axes e_z)
  over [-2, 2]^2 x {0}, [0, 3]^2 x {0} (Euler) and tilt <= 2 deg, torsion 0; legs_euler19_21:
  robots/table4-legs.toml (45 mm legs) over [19, 21]^2 x {0}.
Run from the repository root (writes data/reference/msfs_set_limits.json, about 1 min on one
core; the ids as arguments recompute some cases only):
    python3 scripts/reference/ref_msfs_set_limits.py [ids]
"""
import heapq
import json
import math
import os
import sys
import time
import tomllib

import numpy as np
from scipy.optimize import minimize

from ref_interference import segment_distance

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "data", "reference", "msfs_set_limits.json")


# ------------------------------------------------------------------------------- orientations
def rot_euler(E):
    """E (N, 3) degrees (phi, theta, psi) -> (N, 3, 3), Q = Rz(psi) Ry(theta) Rx(phi)."""
    E = np.radians(np.atleast_2d(np.asarray(E, float)))
    cx, sx = np.cos(E[:, 0]), np.sin(E[:, 0])
    cy, sy = np.cos(E[:, 1]), np.sin(E[:, 1])
    cz, sz = np.cos(E[:, 2]), np.sin(E[:, 2])
    Q = np.empty((len(E), 3, 3))
    Q[:, 0, 0] = cz * cy
    Q[:, 0, 1] = cz * sy * sx - sz * cx
    Q[:, 0, 2] = cz * sy * cx + sz * sx
    Q[:, 1, 0] = sz * cy
    Q[:, 1, 1] = sz * sy * sx + cz * cx
    Q[:, 1, 2] = sz * sy * cx - cz * sx
    Q[:, 2, 0] = -sy
    Q[:, 2, 1] = cy * sx
    Q[:, 2, 2] = cy * cx
    return Q


def rz(a):
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(np.shape(a) + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def ry(a):
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(np.shape(a) + (3, 3))
    R[..., 0, 0], R[..., 0, 2], R[..., 2, 0], R[..., 2, 2], R[..., 1, 1] = c, s, -s, c, 1.0
    return R


def rot_tilt(E):
    """E (N, 3) degrees (azimuth a, tilt t, torsion s) -> Rz(a) Ry(t) Rz(s - a)."""
    E = np.radians(np.atleast_2d(np.asarray(E, float)))
    return rz(E[:, 0]) @ ry(E[:, 1]) @ rz(E[:, 2] - E[:, 0])


class OrientationSet:
    """A box of 3 parameters and the map to rotation matrices (Euler box or tilt-and-torsion)."""

    def __init__(self, kind, box):
        self.kind = kind
        self.box = [(float(lo), float(hi)) for lo, hi in box]
        self.rot = rot_euler if kind == "euler" else rot_tilt
        self.free = [k for k, (lo, hi) in enumerate(self.box) if hi > lo]

    def grid(self, n):
        axes = []
        for k, (lo, hi) in enumerate(self.box):
            if hi <= lo:
                axes.append(np.array([lo]))
            elif self.kind == "tilt" and k == 0:
                axes.append(np.linspace(lo, hi, 4 * n, endpoint=False))  # azimuth: periodic
            else:
                axes.append(np.linspace(lo, hi, n))
        return np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T

    def mid(self):
        m = np.array([(lo + hi) / 2 for lo, hi in self.box])
        if self.kind == "tilt":
            m[:2] = 0.0
        return m

    def bounds(self):
        if self.kind == "tilt":  # periodic azimuth: let the local search wander
            return [(None, None)] + self.box[1:]
        return self.box

    def clip(self, e):
        e = np.array(e, float)
        for k, (lo, hi) in enumerate(self.box):
            if self.kind == "tilt" and k == 0:
                continue
            e[k] = min(max(e[k], lo), hi)
        return e


# ------------------------------------------------------------------------------- the robot
class Robot:
    def __init__(self, rel):
        self.file = rel
        with open(os.path.join(ROOT, rel), "rb") as f:
            d = tomllib.load(f)
        legs = d["legs"]
        self.a = np.array([l["base"] for l in legs], float)
        self.b = np.array([l["platform"] for l in legs], float)
        s = np.array([l["stroke"] for l in legs], float)
        self.rmin, self.rmax = s[:, 0], s[:, 1]
        jt = d.get("joints", {})
        self.joints = []  # (leg, "base"/"platform", unit axis, alpha rad)
        for i, l in enumerate(legs):
            for where in ("base", "platform"):
                own = l.get(where + "_joint", {})
                ax = own.get("axis", jt.get(where + "_axis", [0.0, 0.0, 1.0]))
                al = own.get("max_angle", jt.get(where + "_max_angle"))
                if al is not None:
                    ax = np.asarray(ax, float)
                    self.joints.append((i, where, ax / np.linalg.norm(ax), math.radians(al)))
        diam = [l.get("diameter", d.get("leg_diameter")) for l in legs]
        self.pairs = [(i, j, 0.5 * (diam[i] + diam[j])) for i in range(6) for j in range(i + 1, 6)
                      if diam[i] is not None and diam[j] is not None]
        # constraint list: ("stroke", i, 0/1) | ("joint", k) | ("pair", k)
        self.cons = [("stroke", i, e) for i in range(6) for e in (0, 1)]
        self.cons += [("joint", k) for k in range(len(self.joints))]
        self.cons += [("pair", k) for k in range(len(self.pairs))]

    def name(self, con):
        if con[0] == "stroke":
            return "leg %d at rho_%s" % (con[1] + 1, "min" if con[2] == 0 else "max")
        if con[0] == "joint":
            i, where, _, _ = self.joints[con[1]]
            return "leg %d %s joint" % (i + 1, where)
        i, j, _ = self.pairs[con[1]]
        return "legs %d-%d interference" % (i + 1, j + 1)


# pieces: ("sph", m, R, sign): sign * (|c - m| - R)  |  ("cone", C, v, alpha)
def piece_eval(pc, c):
    if pc[0] == "sph":
        _, m, R, sg = pc
        return sg * (np.linalg.norm(c - m) - R)
    _, C, v, al = pc
    x = c - C
    xv = x @ v
    return math.sin(al) * xv - math.cos(al) * np.linalg.norm(x - xv * v)


def piece_grad(pc, c):
    if pc[0] == "sph":
        _, m, R, sg = pc
        d = c - m
        return sg * d / np.linalg.norm(d)
    _, C, v, al = pc
    x = c - C
    xp = x - (x @ v) * v
    return math.sin(al) * v - math.cos(al) * xp / np.linalg.norm(xp)


def cone_value(X, V, al):
    """sin(al) (x.v) - cos(al) |x_perp|, broadcast over the leading axes; -|x| beyond 90 deg."""
    xv = np.sum(X * V, axis=-1)
    xp = np.linalg.norm(X - xv[..., None] * V, axis=-1)
    f = math.sin(al) * xv - math.cos(al) * xp
    n = np.linalg.norm(X, axis=-1)
    return np.where(xv < -math.sin(al) * n, -n, f)


class Problem:
    def __init__(self, robot, oset):
        self.R, self.S = robot, oset
        ng = 9
        self.Eg = oset.grid(ng)
        self.ST = self._st(21)
        self.ST_fine = self._st(41)

    @staticmethod
    def _st(n):
        g = np.linspace(0.0, 1.0, n)
        S, T = np.meshgrid(g, g, indexing="ij")
        k = S != T
        return np.stack([S[k], T[k]], 1)

    # ---- values of one constraint at centre c over orientations E (N, 3) [and (s, t)]
    def con_values(self, con, c, E, ST=None):
        R = self.R
        Q = self.S.rot(E)
        if con[0] == "stroke":
            i, e = con[1], con[2]
            C = R.a[i] - Q @ R.b[i]
            n = np.linalg.norm(c - C, axis=1)
            return n - R.rmin[i] if e == 0 else R.rmax[i] - n
        if con[0] == "joint":
            i, where, u, al = R.joints[con[1]]
            C = R.a[i] - Q @ R.b[i]
            V = np.broadcast_to(u, C.shape) if where == "base" else Q @ u
            return cone_value(c - C, V, al)
        i, j, D = R.pairs[con[1]]
        ui, uj = Q @ R.b[i], Q @ R.b[j]
        ST = self.ST if ST is None else ST
        s, t = ST[:, 0][None, :, None], ST[:, 1][None, :, None]
        v = (R.a[i] - R.a[j])[None, None, :] + s * (ui - R.a[i])[:, None, :] \
            - t * (uj - R.a[j])[:, None, :]
        d = s - t
        f = (np.linalg.norm(d * c + v, axis=2) - D) / np.abs(d[..., 0])
        return f  # (N, M)

    def piece(self, con, e, st=None):
        R = self.R
        Q = self.S.rot(e)[0]
        if con[0] == "stroke":
            i, k = con[1], con[2]
            C = R.a[i] - Q @ R.b[i]
            return ("sph", C, R.rmin[i], 1.0) if k == 0 else ("sph", C, R.rmax[i], -1.0)
        if con[0] == "joint":
            i, where, u, al = R.joints[con[1]]
            C = R.a[i] - Q @ R.b[i]
            return ("cone", C, u if where == "base" else Q @ u, al)
        i, j, D = R.pairs[con[1]]
        s, t = st
        v = R.a[i] - R.a[j] + s * (Q @ R.b[i] - R.a[i]) - t * (Q @ R.b[j] - R.a[j])
        return ("sph", -v / (s - t), D / abs(s - t), 1.0)

    def worst(self, con, c, fine=False):
        """(value, orientation, (s, t) or None) minimising constraint con at c over S."""
        S = self.S
        E = S.grid(21) if fine else self.Eg
        nst = 4 if fine else 3
        if con[0] == "pair":
            ST = self.ST_fine if fine else self.ST
            F = self.con_values(con, c, E, ST)
            flat = np.argsort(F, axis=None)[: 40 * nst]
            starts, seen = [], set()
            for f in flat:
                a, b = np.unravel_index(f, F.shape)
                key = (a // 2, b // 8)
                if key in seen:
                    continue
                seen.add(key)
                starts.append((F[a, b], np.concatenate([E[a], ST[b]])))
                if len(starts) >= nst:
                    break
            bnds = S.bounds() + [(0.0, 1.0), (0.0, 1.0)]

            def fun(x):
                if abs(x[3] - x[4]) < 1e-12:
                    return 1e9
                return float(self.con_values(con, c, x[None, :3], x[None, 3:])[0, 0])
        else:
            F = self.con_values(con, c, E)
            order = np.argsort(F)[:nst]
            starts = [(F[k], E[k]) for k in order]
            bnds = S.bounds()

            def fun(x):
                return float(self.con_values(con, c, x[None, :3])[0])
        best_v, best_x = starts[0]
        for v0, x0 in starts:
            free = [k for k in range(len(x0)) if bnds[k][0] is None or bnds[k][1] > bnds[k][0]]
            if not free:
                continue

            def g(y, x0=x0, free=free):
                x = np.array(x0, float)
                x[free] = y
                return fun(x)

            r = minimize(g, x0[free], method="L-BFGS-B", bounds=[bnds[k] for k in free],
                         options={"ftol": 1e-15, "gtol": 1e-11, "maxiter": 500})
            if r.fun < best_v:
                x = np.array(x0, float)
                x[free] = r.x
                best_v, best_x = r.fun, x
        e = S.clip(best_x[:3])
        st = tuple(best_x[3:]) if con[0] == "pair" else None
        val = fun(np.concatenate([e, st]) if st else e)
        return float(val), e, st

    def r_S(self, c, fine=False):
        out = [(self.worst(con, c, fine), con) for con in self.R.cons]
        return min(w[0][0] for w in out), out

    # ---- outer problem
    def epigraph(self, pieces, c0):
        x0 = np.concatenate([c0, [min(piece_eval(p, c0) for p in pieces)]])
        cons = [{"type": "ineq",
                 "fun": lambda x, p=p: piece_eval(p, x[:3]) - x[3],
                 "jac": lambda x, p=p: np.concatenate([piece_grad(p, x[:3]), [-1.0]])}
                for p in pieces]
        r = minimize(lambda x: -x[3], x0, jac=lambda x: np.array([0, 0, 0, -1.0]),
                     method="SLSQP", constraints=cons, options={"ftol": 1e-16, "maxiter": 2000})
        return r.x[:3], float(min(piece_eval(p, r.x[:3]) for p in pieces))

    def exchange(self, c0, iters=40, log=None):
        c = np.asarray(c0, float)
        pieces, keys = [], []
        hist = []
        for it in range(iters):
            rs, worsts = self.r_S(c)
            for (v, e, st), con in worsts:
                key = (con, tuple(np.round(e, 9)), None if st is None else tuple(np.round(st, 9)))
                if key not in keys:
                    keys.append(key)
                    pieces.append(self.piece(con, e[None], st))
            c_new, t_relax = self.epigraph(pieces, c)
            rs_new, _ = self.r_S(c_new)
            hist.append((it, t_relax, rs_new))
            if log:
                log("  exchange %d: relaxed %.12f  r_S %.12f  pieces %d" %
                    (it, t_relax, rs_new, len(pieces)))
            c = c_new
            if t_relax - rs_new < 1e-10:
                break
        return c, rs_new, t_relax, pieces, hist

    # ---- closed-form coarse values at many centres (strokes and joints; pairs by (s, t) grid)
    def r_grid(self, P, E, pairs=True):
        R = self.R
        out = np.full(len(P), np.inf)
        Q = self.S.rot(E)
        ST = self._st(11)
        for q in Q:
            C = R.a - R.b @ q.T
            n = np.linalg.norm(P[:, None, :] - C[None], axis=2)
            out = np.minimum(out, np.minimum(n - R.rmin, R.rmax - n).min(1))
            for i, where, u, al in R.joints:
                v = u if where == "base" else q @ u
                out = np.minimum(out, cone_value(P - C[i], v[None], al))
            if pairs:
                for i, j, D in R.pairs:
                    s, t = ST[:, 0][:, None], ST[:, 1][:, None]
                    v = R.a[i] - R.a[j] + s * (q @ R.b[i] - R.a[i]) - t * (q @ R.b[j] - R.a[j])
                    m, rad = -v / (s - t), D / np.abs(s - t[:, 0:1])
                    for k in range(len(m)):
                        out = np.minimum(out, np.linalg.norm(P - m[k], axis=1) - rad[k])
        return out

    def centre_box(self):
        """box containing W(Q_mid) (upper component): lo = max(C - rho_max), hi = min(C + rho_max)"""
        q = self.S.rot(self.S.mid()[None])[0]
        C = self.R.a - self.R.b @ q.T
        lo = np.max(C - self.R.rmax[:, None], axis=0)
        hi = np.min(C + self.R.rmax[:, None], axis=0)
        lo[2] = max(lo[2], C[:, 2].max())
        return lo, hi

    def default_region_contains(self, c):
        ok = True
        for q in self.S.rot(self.S.grid(5)):
            C = self.R.a - self.R.b @ q.T
            lo = np.max(C - self.R.rmax[:, None], axis=0)
            hi = np.min(C + self.R.rmax[:, None], axis=0)
            lo[2] = max(lo[2], C[:, 2].max())
            ok &= bool(np.all(c > lo) and np.all(c < hi))
        return ok

    # ---- upper bound: Lipschitz branch and bound on F = min over a finite set of pieces
    def upper_bound(self, pieces, value, gap=1e-9, max_cells=400000, log=None):
        P = list(pieces)
        # strokes and joints at a 5^k grid of orientations
        for e in self.S.grid(5):
            for con in self.R.cons:
                if con[0] != "pair":
                    P.append(self.piece(con, e[None]))
        lo, hi = self.centre_box()
        packs = self._pack(P)

        def F(X):
            return self._F(packs, X)
        mid, half = (lo + hi) / 2, (hi - lo) / 2
        heap = [(-(F(mid[None])[0] + np.linalg.norm(half)), 0, tuple(mid), tuple(half))]
        best = -np.inf
        cells, added, tick = 0, 0, 0
        while heap:
            negb, _, m, h = heapq.heappop(heap)
            if -negb <= max(best, value) + gap:
                heapq.heappush(heap, (negb, 0, m, h))
                break
            cells += 1
            if cells > max_cells:
                heapq.heappush(heap, (negb, 0, m, h))
                break
            m, h = np.array(m), np.array(h)
            hn = np.linalg.norm(h)
            # a cell that keeps a high bound at a small size: add the worst pieces at its centre
            if hn < 2.0 and -negb > value + max(10 * hn, 1e-3) and added < 60:
                rs, worsts = self.r_S(m)
                for (v, e, st), con in worsts:
                    if v < -negb - hn:
                        P.append(self.piece(con, e[None], st))
                packs = self._pack(P)
                added += 1
                best = max(best, rs)
                fm = F(m[None])[0]
                if fm + hn > max(best, value) + gap:
                    tick += 1
                    heapq.heappush(heap, (-(fm + hn), tick, tuple(m), tuple(h)))
                continue
            k = int(np.argmax(h))
            h2 = h.copy()
            h2[k] /= 2
            kids = np.array([m, m])
            kids[0, k] -= h2[k]
            kids[1, k] += h2[k]
            vals = F(kids)
            hn2 = np.linalg.norm(h2)
            for kc, kv in zip(kids, vals):
                if kv + hn2 > max(best, value) + gap:
                    tick += 1
                    heapq.heappush(heap, (-(kv + hn2), tick, tuple(kc), tuple(h2)))
        upper = max(value + gap, -heap[0][0]) if heap else value + gap
        if log:
            log("  branch and bound: %d cells, %d pieces, %d refinements, upper %.12f" %
                (cells, len(P), added, upper))
        return float(upper), cells, len(P), cells <= max_cells

    @staticmethod
    def _pack(P):
        sph = [p for p in P if p[0] == "sph"]
        cone = [p for p in P if p[0] == "cone"]
        Ms = np.array([p[1] for p in sph]).reshape(-1, 3)
        Rs = np.array([p[2] for p in sph])
        Gs = np.array([p[3] for p in sph])
        Cc = np.array([p[1] for p in cone]).reshape(-1, 3)
        Vc = np.array([p[2] for p in cone]).reshape(-1, 3)
        Ac = np.array([p[3] for p in cone])
        return Ms, Rs, Gs, Cc, Vc, Ac

    @staticmethod
    def _F(packs, X):
        Ms, Rs, Gs, Cc, Vc, Ac = packs
        out = np.full(len(X), np.inf)
        if len(Ms):
            n = np.linalg.norm(X[:, None, :] - Ms[None], axis=2)
            out = np.minimum(out, (Gs * (n - Rs)).min(1))
        if len(Cc):
            Y = X[:, None, :] - Cc[None]
            xv = np.sum(Y * Vc[None], axis=2)
            xp = np.linalg.norm(Y - xv[..., None] * Vc[None], axis=2)
            f = np.sin(Ac) * xv - np.cos(Ac) * xp
            out = np.minimum(out, f.min(1))
        return out

    # ---- direct check of a joint / pair distance at one orientation
    def direct(self, con, e, c, starts=12):
        """min |p - c| over the infeasible positions of constraint con at orientation e, by SLSQP
        on the constraint itself (angle(l, v) >= alpha, or segment distance <= D; the segment
        distance by case analysis, ref_interference.py), from several starts near c."""
        R = self.R
        Q = self.S.rot(np.asarray(e)[None])[0]
        if con[0] == "joint":
            i, where, u, al = R.joints[con[1]]
            v = u if where == "base" else Q @ u

            def viol(p):  # >= 0 on the infeasible set
                l = p + Q @ R.b[i] - R.a[i]
                return math.acos(min(1.0, l @ v / np.linalg.norm(l))) - al
        else:
            i, j, D = R.pairs[con[1]]
            ui, uj = Q @ R.b[i], Q @ R.b[j]

            def viol(p):
                p = np.atleast_2d(p)
                return D - float(segment_distance(R.a[i][None], p + ui, R.a[j][None], p + uj)[0])
        best = math.inf
        rng = np.random.default_rng(1)
        for k in range(starts):
            x0 = c + rng.normal(size=3) * 10.0
            r = minimize(lambda p: float(np.sum((p - c) ** 2)), x0, method="SLSQP",
                         constraints=[{"type": "ineq", "fun": viol}],
                         options={"ftol": 1e-15, "maxiter": 500})
            if viol(r.x) >= -1e-9:
                best = min(best, float(np.linalg.norm(r.x - c)))
        return best

    # ---- det J sign on ball x S
    def det_signs(self, c, r, n=4000, seed=1):
        """signs of det J at n samples of ball x S (half on the sphere, a quarter of the
        orientations from the 5^k grid, corners included), and the range of det J over them
        relative to det J at (c, the set's middle orientation)."""
        rng = np.random.default_rng(seed)
        R = self.R

        def det(p, q):
            u = R.b @ q.T
            l = p + u - R.a
            return np.linalg.det(np.hstack([l, np.cross(u, l)]))
        E = np.array([[rng.uniform(lo, hi) for lo, hi in self.S.box] for _ in range(n)])
        G = self.S.grid(5)
        E[: n // 4] = G[rng.integers(0, len(G), n // 4)]
        Q = self.S.rot(E)
        d0 = det(c, self.S.rot(self.S.mid()[None])[0])
        ratios = []
        for k in range(n):
            v = rng.normal(size=3)
            v /= np.linalg.norm(v)
            p = c + r * (rng.uniform() ** (1 / 3) if k % 2 else 1.0) * v
            ratios.append(det(p, Q[k]) / d0)
        ratios = np.array(ratios)
        return sorted({int(np.sign(d0 * x)) for x in ratios}), [float(ratios.min()), float(ratios.max())]


def start_centre(pb, pairs):
    """best centre of a coarse grid: 8 mm over the centre box screened by the strokes at the
    set's middle orientation, then the full r over a 3^k orientation grid on the best 4000,
    then a 1 mm grid around the best."""
    lo, hi = pb.centre_box()
    E = pb.S.grid(3)
    axes = [np.arange(l, u + 1e-9, 8.0) for l, u in zip(lo, hi)]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    C = pb.R.a - pb.R.b @ pb.S.rot(pb.S.mid()[None])[0].T
    v = np.full(len(P), np.inf)
    for i in range(6):
        n = np.linalg.norm(P - C[i], axis=1)
        v = np.minimum(v, np.minimum(n - pb.R.rmin[i], pb.R.rmax[i] - n))
    P = P[np.argsort(-v)[:4000]]
    best = P[int(np.argmax(pb.r_grid(P, E, pairs=pairs)))]
    axes = [np.arange(b - 6.0, b + 6.0 + 1e-9, 1.0) for b in best]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    return P[int(np.argmax(pb.r_grid(P, E, pairs=pairs)))]


def solve(case, log):
    t0 = time.time()
    rob = Robot(case["robot"])
    oset = OrientationSet(case["kind"], case["box"])
    pb = Problem(rob, oset)
    c0 = case.get("start")
    if c0 is None:
        c0 = start_centre(pb, bool(rob.pairs))
    log("%s: start %s" % (case["id"], np.round(c0, 3).tolist()))
    c, rs, t_relax, pieces, hist = pb.exchange(c0, log=log)
    value, worsts = pb.r_S(c, fine=True)
    log("  fine check: r_S %.12f (exchange %.12f)" % (value, rs))
    upper, cells, npieces, complete = pb.upper_bound(pieces, value, log=log)
    active, worst_or = [], {}
    for (v, e, st), con in worsts:
        if v - value < 1e-6:
            nm = rob.name(con)
            active.append(nm)
            w = {"orientation": [float(x) for x in e], "slack_minus_value": float(v - value)}
            if st is not None:
                w["s_t"] = [float(x) for x in st]
            if oset.kind == "tilt":
                q = oset.rot(e[None])[0]
                w["euler"] = [math.degrees(math.atan2(q[2, 1], q[2, 2])),
                              -math.degrees(math.asin(q[2, 0])),
                              math.degrees(math.atan2(q[1, 0], q[0, 0]))]
            if con[0] != "stroke":
                w["direct_distance"] = pb.direct(con, e, c)
            worst_or[nm] = w
    signs, dratio = pb.det_signs(c, value)
    in_region = pb.default_region_contains(c)
    err = max(abs(value - rs), abs(value - t_relax), upper - value)
    out = {
        "id": case["id"],
        "robot": case["robot"],
        "cli": case["cli"],
        ("euler_range" if oset.kind == "euler" else "tilt_torsion"): (
            [list(b) for b in oset.box] if oset.kind == "euler"
            else {"tilt_max": oset.box[1][1], "torsion": list(oset.box[2])}),
        "value": value,
        "upper": upper,
        "center": [float(x) for x in c],
        "active": active,
        "worst_orientations": worst_or,
        "orientation_parameters": ("euler (phi, theta, psi) deg" if oset.kind == "euler"
                                   else "(azimuth a, tilt t, torsion s) deg, Q = Rz(a) Ry(t) Rz(s - a)"),
        "exchange_value": rs,
        "exchange_relaxed_value": t_relax,
        "exchange_iterations": len(hist),
        "pieces": len(pieces),
        "bnb_cells": cells,
        "bnb_pieces": npieces,
        "bnb_complete": complete,
        "centre_in_default_region": in_region,
        "det_signs_sampled_on_ball": signs,
        "det_ratio_range_on_ball": dratio,
        "accuracy": ("value = r_S(centre) from the fine inner problem (a lower estimate of r*_S); "
                     "upper from the branch and bound on finitely many pieces (r*_S <= upper); "
                     "max(|value - exchange|, upper - value) = %.1e mm" % err),
        "abs_err": float(max(err, 1e-9)),
        "seconds": round(time.time() - t0, 1),
    }
    for k in ("note",):
        if k in case:
            out[k] = case[k]
    log("  %s value %.12f upper %.12f centre %s active %s det %s (%.1f s)" %
        (case["id"], value, upper, np.round(c, 9).tolist(), active, signs, out["seconds"]))
    return out


J12 = "data/reference/table4-joints-12.toml"
LEGS = "robots/table4-legs.toml"
CASES = [
    {"id": "joints12_euler2", "robot": J12, "kind": "euler", "box": [(-2, 2), (-2, 2), (0, 0)],
     "cli": "--robot %s --euler-range=-2:2,-2:2,0:0" % J12},
    {"id": "joints12_euler03", "robot": J12, "kind": "euler", "box": [(0, 3), (0, 3), (0, 0)],
     "cli": "--robot %s --euler-range=0:3,0:3,0:0" % J12},
    {"id": "joints12_tilt2", "robot": J12, "kind": "tilt", "box": [(0, 360), (0, 2), (0, 0)],
     "cli": "--robot %s --tilt-max 2 --torsion 0:0" % J12},
    {"id": "legs_euler19_21", "robot": LEGS, "kind": "euler", "box": [(19, 21), (19, 21), (0, 0)],
     "cli": "--robot %s --euler-range=19:21,19:21,0:0" % LEGS},
]


def main():
    ids = sys.argv[1:]
    log = lambda s: print(s, flush=True)
    prev = {}
    if os.path.exists(OUT):
        with open(OUT) as f:
            prev = {c["id"]: c for c in json.load(f)["cases"]}
    for case in CASES:
        if not ids or case["id"] in ids:
            prev[case["id"]] = solve(case, log)
    doc = {
        "units": "mm, deg",
        "description": "MSFS over orientation sets with passive-joint limits or leg interference; "
                       "see ref_msfs_set_limits.py and data/reference/README.md",
        "method": "exchange method (grid + L-BFGS-B worst orientations per constraint, SLSQP "
                  "epigraph outer problem), fine-grid check at the final centre, Lipschitz "
                  "branch and bound over finitely many pieces for the upper bound",
        "cases": [prev[c["id"]] for c in CASES if c["id"] in prev],
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
