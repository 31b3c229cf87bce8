"""robust_msfs_set_joints.json: the robust MSFS of a family of robots (manufacturing tolerances)
over an orientation set S (an Euler-angle box) with passive-joint limits, independent of the
Rust code.  It combines ref_robust_msfs_set.py (strokes of a family over S) and
ref_msfs_set_limits.py (joint limits of one robot over S) with the same definitions.

The family (a `[tolerance]` table): every base coordinate within +-tb of its nominal value,
every platform coordinate within +-tp, every stroke bound within +-ts, each leg independently;
the orientation Q is common to all legs.  With x = c - (a_i - Q b_i) and G(Q) = [tb I, -tp Q],
a member (a, b) = (a_i + tb w_a, b_i + tp w_b), w in [-1, 1]^6, has the leg vector
  y = c - a + Q b = x - G(Q) w.
The robust MSFS over S is r* = max_c g(c), g(c) = min over Q in S, legs i, members of
  * strokes: dmin(c, C_i(Q)) - sup rho_min_i  and  inf rho_max_i - dmax(c, C_i(Q)),
    C_i(Q) = {a - Q b} = (a_i - Q b_i) + G(Q) [-1, 1]^6 (exactly as ref_robust_msfs_set.py:
    dmax by the 64 vertices, dmin by the KKT vertex fixed point / BVLS);
  * joint limits (alpha = 12 deg < 90 deg, the cones are convex): base joint: the distance of
    c to the positions where angle(y, e_z) > alpha, platform joint: where angle(y, Q u) > alpha
    (u = e_z; equivalently angle(Q^T y, u) with Q^T y = Q^T (c - a) + b), i.e. as in
    ref_msfs_set_limits.py  h(y, v) = sin(alpha) (y.v) - cos(alpha) |y_perp|  (= |y| sin(alpha -
    angle(y, v)), minus the signed distance of y to the cone's outside).  h is concave in y and
    y is affine in w, so the minimum over the members (a box in w) is attained at one of the 64
    vertices (a vertex of A_i with a vertex of B_i): enumerated, exact.
Method (exchange / semi-infinite programme, as the two scripts above):
  * inner problem per centre c and constraint (12 stroke ends, 12 joints): the worst orientation
    over the Euler box from a 9-per-angle grid (corners included) refined by L-BFGS-B (analytic
    Danskin gradients: worst member held fixed) from the 3 best grid points;
  * pieces: strokes (leg, end, orientation): dmin / dmax to the fixed zonotope; joints (leg,
    base/platform, orientation, worst vertex member): the smooth cone expression in c (every
    member within 1e-6 of the worst is added); outer problem SLSQP on the epigraph form over all
    pieces collected so far, then new worst pieces at the new centre, until the value settles;
  * start: best point of a 2 mm grid of centres near the home position (3^k orientation grid,
    strokes by a vertex bound, joints exact over the 64 members);
  * checks: g at the final centre from a finer orientation grid (21 per angle) + refinement from
    the 4 best (`r_star`), and by brute force on a 61-per-angle grid (41 with three free angles;
    `g_grid61`, >= r_star);
    random interior members never go below the vertex minimum of the active joints; a direct
    SLSQP distance (min |p - c| s.t. angle(l, v) >= alpha) for the active joints at their worst
    orientation and member; KKT multipliers (NNLS); a Lipschitz branch and bound over centre
    cells of the family's default region at the middle orientation of F = min over a finite set
    of pieces (collected ones, strokes at the 5^k grid orientations, joints at the 5^k grid with
    their worst member at the final centre; every piece >= g and 1-Lipschitz, dmin over- and
    dmax under-estimated by a vertex distance) gives `upper_bnb` >= r*; det J sign sampled on
    ball x S for the nominal and 6 random members.
Self-checks (assertions): with the tolerances set to 0 the case -2:2,-2:2,0:0 reproduces
`joints12_euler2` of msfs_set_limits.json (9.917488044737397) to 1e-7; robust < nominal;
the [-2, 2]^3 set gives a value <= the [-2, 2]^2 x {0} one.

Run from the repository root (numpy + scipy, about 2 min on one core):
    python3 scripts/reference/ref_robust_msfs_set_joints.py
"""
import json
import math
import os
import time
import tomllib

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")      # skinny matrix products: threads only cost time here
import numpy as np  # noqa: E402
from scipy.optimize import minimize, nnls  # noqa: E402

import gs_common as gc  # noqa: E402
import ref_robust_msfs_set as rs  # noqa: E402
from ref_msfs_set_limits import cone_value, rot_euler as rots_fast  # noqa: E402

ROOT = gc.ROOT
OUT = os.path.join(gc.DATA, "robust_msfs_set_joints.json")
ROBOT = "data/reference/table4-joints-12-tolerances.toml"
S64 = rs.SIGNS64


# ----------------------------------------------------------------------------------- family
class JFamily(rs.Family):
    """the tolerance family of ref_robust_msfs_set.py plus the joint limits of the file"""

    def __init__(self, path, zero_tol=False):
        super().__init__(path, zero_tol)
        with open(os.path.join(ROOT, path), "rb") as f:
            d = tomllib.load(f)
        jt = d.get("joints", {})
        self.joints = []   # (leg, "base"/"platform", unit axis (base frame / moving frame), alpha rad)
        for i, l in enumerate(d["legs"]):
            for where in ("base", "platform"):
                own = l.get(where + "_joint", {})
                ax = own.get("axis", jt.get(where + "_axis", [0.0, 0.0, 1.0]))
                al = own.get("max_angle", jt.get(where + "_max_angle"))
                if al is not None:
                    ax = np.asarray(ax, float)
                    assert al < 90
                    self.joints.append((i, where, ax / np.linalg.norm(ax), math.radians(al)))
        self.ncon = 12 + len(self.joints)

    def cname(self, j):
        if j < 12:
            return rs.name(j)
        i, where, _, _ = self.joints[j - 12]
        return "leg%d_%s_joint" % (i + 1, where)


# ----------------------------------------------------------------------------------- joints
def joint_vertex_values(fam, k, c, Qs):
    """cone values (M, 64) of joint k at centre c for orientations Qs (M, 3, 3), every vertex
    member: y = x - G w, v = axis (base) or Q axis (platform)."""
    i, where, u, al = fam.joints[k]
    G = fam.gens(Qs)                                             # (M, 3, 6)
    x = c[None, :] - (fam.a[i][None, :] - Qs @ fam.b[i])         # (M, 3)
    Y = x[:, None, :] - np.einsum("mkj,vj->mvk", G, S64)         # (M, 64, 3)
    V = np.broadcast_to(u, x.shape) if where == "base" else Qs @ u
    return cone_value(Y, V[:, None, :], al)


def joints_grid(fam, c, Qs):
    return np.stack([joint_vertex_values(fam, k, c, Qs).min(axis=1)
                     for k in range(len(fam.joints))], axis=1)


def h_and_grad_y(y, v, al):
    yv = y @ v
    yp = y - yv * v
    n = np.linalg.norm(yp)
    return math.sin(al) * yv - math.cos(al) * n, yp, n


def joint_e(fam, k, c, e):
    """joint k at centre c, orientation e: value (min over the 64 members), gradient in e
    (Danskin, the worst member fixed) and the worst w."""
    i, where, u, al = fam.joints[k]
    Q, dQ = rs.rot_d(e)
    vals = joint_vertex_values(fam, k, c, Q[None])[0]
    m = int(np.argmin(vals))
    w = S64[m]
    a, b = fam.point(i, w, Q)
    y = c - a + Q @ b
    v = u if where == "base" else Q @ u
    val, yp, n = h_and_grad_y(y, v, al)
    grad = np.empty(3)
    for q, dq in enumerate(dQ):
        dy = dq @ b
        dv = np.zeros(3) if where == "base" else dq @ u
        dyv = dy @ v + y @ dv
        # |y_perp|^2 = |y|^2 - (y.v)^2
        dn = (y @ dy - (y @ v) * dyv) / n
        grad[q] = math.sin(al) * dyv - math.cos(al) * dn
    return float(vals[m]), grad, w


def joint_piece(fam, k, e, w):
    """the cone piece of joint k at orientation e for the member w: (C, v, alpha) with
    f(c) = sin(alpha) (c - C).v - cos(alpha) |(c - C)_perp|."""
    i, where, u, al = fam.joints[k]
    Q = gc.rot(e)
    a, b = fam.point(i, w, Q)
    return (a - Q @ b, u if where == "base" else Q @ u, al)


def cone_f(pc, c):
    C, v, al = pc
    x = c - C
    xv = x @ v
    xp = x - xv * v
    n = np.linalg.norm(xp)
    return math.sin(al) * xv - math.cos(al) * n, math.sin(al) * v - math.cos(al) * xp / n


# ----------------------------------------------------------------------------------- inner
def con_grid(fam, c, Qs):
    return np.hstack([rs.slacks_grid(fam, c, Qs), joints_grid(fam, c, Qs)])


def con_e(fam, c, j, e):
    if j < 12:
        return rs.slack_e(fam, c, j, e)
    return joint_e(fam, j - 12, c, e)


def worst_all(fam, c, box, n=9, starts=3):
    """worst orientation per constraint j (strokes 0..11, joints 12..): list of (e, value, w)."""
    E, Qs = rs.grid_rots(box, n)
    S = con_grid(fam, c, Qs)
    lo, hi = np.array([b[0] for b in box]), np.array([b[1] for b in box])
    free = [q for q in range(3) if hi[q] > lo[q]]
    bounds = [box[q] for q in free]
    res = []
    for j in range(fam.ncon):
        order = np.argsort(S[:, j])[:starts]
        best_e, best_v = E[order[0]], S[order[0], j]
        for k in order:
            if not free:
                break

            def fun(y, e0=E[k]):
                e = np.array(e0, float)
                e[free] = y
                v, g, _ = con_e(fam, c, j, e)
                return v, g[free]
            r = minimize(fun, E[k][free], jac=True, method="L-BFGS-B", bounds=bounds,
                         options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 500})
            ee = np.array(E[k], float)
            ee[free] = r.x
            ee = np.clip(ee, lo, hi)
            v = con_e(fam, c, j, ee)[0]
            if v < best_v:
                best_e, best_v = ee, v
        best_e = np.asarray(best_e, float)
        v, _, w = con_e(fam, c, j, best_e)
        res.append((best_e, float(v), w))
    return res


def g_val(fam, c, box, n=9, starts=3):
    w = worst_all(fam, c, box, n, starts)
    return min(v for _, v, _ in w), w


# ----------------------------------------------------------------------------------- exchange
class Pieces:
    def __init__(self, fam):
        self.fam = fam
        self.keys, self.fns, self.desc = [], [], []

    def add_stroke(self, j, e):
        key = ("s", j, tuple(np.round(e, 9)))
        if key not in self.keys:
            self.keys.append(key)
            self.fns.append(rs.piece(self.fam, j, e))
            self.desc.append((j, np.asarray(e, float), None))

    def add_joint(self, j, e, w):
        pc = joint_piece(self.fam, j - 12, e, w)
        key = ("j", j, tuple(np.round(e, 9)), tuple(np.round(pc[0], 9)))   # members with the same piece
        if key not in self.keys:
            self.keys.append(key)
            self.fns.append(lambda c, pc=pc: cone_f(pc, c))
            self.desc.append((j, np.asarray(e, float), np.asarray(w, float)))

    def add_worst(self, c, worst, tol=1e-6):
        fam = self.fam
        for j, (e, v, w) in enumerate(worst):
            if j < 12:
                self.add_stroke(j, e)
            else:
                vals = joint_vertex_values(fam, j - 12, c, gc.rot(e)[None])[0]
                for m in np.nonzero(vals <= vals.min() + tol)[0]:
                    self.add_joint(j, e, S64[m])


def solve(fam, box, c0, iters=40):
    c = np.asarray(c0, float)
    P = Pieces(fam)
    t_prev, hist = None, []
    t, worst = g_val(fam, c, box)
    for it in range(iters):
        P.add_worst(c, worst)
        x0 = np.concatenate([c, [min(f(c)[0] for f in P.fns)]])
        cons = [{"type": "ineq",
                 "fun": (lambda x, f=f: f(x[:3])[0] - x[3]),
                 "jac": (lambda x, f=f: np.concatenate([f(x[:3])[1], [-1.0]]))} for f in P.fns]
        r = minimize(lambda x: -x[3], x0, jac=lambda x: np.array([0, 0, 0, -1.0]),
                     method="SLSQP", constraints=cons, options={"ftol": 1e-16, "maxiter": 1000})
        c, t_relax = r.x[:3], float(min(f(r.x[:3])[0] for f in P.fns))
        t, worst = g_val(fam, c, box)
        hist.append((t_relax, t))
        print("  exchange %d: relaxed %.12f  g %.12f  pieces %d" % (it, t_relax, t, len(P.fns)),
              flush=True)
        if t_prev is not None and abs(t - t_prev) < 1e-12 and abs(t_relax - t) < 1e-9:
            break
        if abs(t_relax - t) < 1e-11:
            break
        t_prev = t
    return c, t, t_relax, P, hist


def coarse_start(fam, box):
    xs = np.arange(-30.0, 30.01, 2.0)
    zs = np.arange(510.0, 570.01, 2.0)
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    gm = np.full(len(P), np.inf)
    for e in rs.grid(box, 3):
        gm = np.minimum(gm, rs.F_points(fam, P, [(j, e) for j in range(12)]))
        gm = np.minimum(gm, joints_points(fam, P, e))
    return P[np.argmax(gm)]


def joints_points(fam, P, e, members=None):
    """min over the joints (and over the 64 members, or the given member per joint) at
    orientation e at the points P (N, 3)."""
    Q = gc.rot(e)
    G = fam.gens(Q)
    Z = S64 @ G.T                                                 # (64, 3)
    out = np.full(len(P), np.inf)
    for k, (i, where, u, al) in enumerate(fam.joints):
        x = P - (fam.a[i] - Q @ fam.b[i])
        v = u if where == "base" else Q @ u
        Zk = Z if members is None else (members[k] @ G.T)[None]
        for z in Zk:
            np.minimum(out, cone_value(x - z, v[None], al), out=out)
    return out


# ----------------------------------------------------------------------------------- bounds
def bnb_upper(fam, stroke_pcs, cones, reg, best, h0=16.0, h_final=2e-6, max_cells=3_000_000):
    """Lipschitz branch and bound of F = min(stroke pieces (F_points), cone pieces): every
    piece >= g and 1-Lipschitz (stroke pieces: a vertex distance, see ref_robust_msfs_set.py),
    so max F over the region <= max over kept cells of F(centre) + half-diagonal."""
    Cc = np.array([p[0] for p in cones])
    Vc = np.array([p[1] for p in cones])
    Ac = np.array([p[2] for p in cones])
    sa, ca = np.sin(Ac), np.cos(Ac)

    def F(X):
        out = rs.F_points(fam, X, stroke_pcs)
        for k in range(len(Cc)):
            Y = X - Cc[k]
            xv = Y @ Vc[k]
            xp = np.linalg.norm(Y - xv[:, None] * Vc[k], axis=1)
            np.minimum(out, sa[k] * xv - ca[k] * xp, out=out)
        return out
    axes = [np.arange(lo + h0 / 2, hi + h0 / 2, h0) for lo, hi in reg]
    m = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    h = h0
    off1 = np.array([[dx, dy, dz] for dx in (-1, 1) for dy in (-1, 1) for dz in (-1, 1)], float)
    levels = 0
    while True:
        v = np.concatenate([F(m[k:k + 50000]) for k in range(0, len(m), 50000)])
        r_h = h * math.sqrt(3) / 2
        keep = v + r_h >= best
        m, v = m[keep], v[keep]
        levels += 1
        upper = float(np.max(v) + r_h) if len(m) else best
        if h <= h_final or 8 * len(m) > max_cells or not len(m):
            return upper, h, int(len(m))
        h /= 2
        m = (m[:, None, :] + off1[None] * (h / 2)).reshape(-1, 3)


def direct_joint(fam, k, e, w, c, starts=12):
    """min |p - c| s.t. angle(l, v) >= alpha for the member w at orientation e (SLSQP)."""
    i, where, u, al = fam.joints[k]
    Q = gc.rot(e)
    a, b = fam.point(i, w, Q)
    v = u if where == "base" else Q @ u

    def viol(p):
        l = p + Q @ b - a
        return math.acos(min(1.0, l @ v / np.linalg.norm(l))) - al
    best = math.inf
    rng = np.random.default_rng(1)
    for _ in range(starts):
        x0 = c + rng.normal(size=3) * 10.0
        r = minimize(lambda p: float(np.sum((p - c) ** 2)), x0, method="SLSQP",
                     constraints=[{"type": "ineq", "fun": viol}],
                     options={"ftol": 1e-15, "maxiter": 500})
        if viol(r.x) >= -1e-9:
            best = min(best, float(np.linalg.norm(r.x - c)))
    return best


def interior_member_check(fam, k, e, c, n=20000, seed=2):
    """min over n random members w in [-1, 1]^6 (and the box faces) minus the vertex minimum
    of joint k at (c, e): >= 0 (concavity)."""
    rng = np.random.default_rng(seed)
    i, where, u, al = fam.joints[k]
    Q = gc.rot(e)
    G = fam.gens(Q)
    W = rng.uniform(-1, 1, (n, 6))
    W[: n // 2] = np.where(rng.uniform(size=(n // 2, 6)) < 0.5, np.sign(W[: n // 2]), W[: n // 2])
    x = c - (fam.a[i] - Q @ fam.b[i])
    v = u if where == "base" else Q @ u
    vals = cone_value(x[None] - W @ G.T, v[None], al)
    vmin = joint_vertex_values(fam, k, c, Q[None])[0].min()
    return float(vals.min() - vmin)


# ----------------------------------------------------------------------------------- a case
def run_case(cid, spec, zero_tol=False, full=True):
    t0 = time.time()
    fam = JFamily(ROBOT, zero_tol)
    box = [tuple(map(float, s.split(":"))) for s in spec.split(",")]
    mid = gc.rot([(lo + hi) / 2 for lo, hi in box])
    reg = rs.region(fam, mid)
    c0 = coarse_start(fam, box)
    print(cid, "start", c0.tolist(), flush=True)
    c, t, t_relax, P, hist = solve(fam, box, c0)
    t_fine, wf = g_val(fam, c, box, n=21, starts=4)
    r_star = t_fine
    # brute force: a 61-per-angle grid (41 for three free angles), no refinement (>= g(c))
    nb = 61 if sum(hi > lo for lo, hi in box) <= 2 else 41
    Qb = rots_fast(rs.grid(box, nb))
    assert np.allclose(Qb[::997], rs.rots(rs.grid(box, nb)[::997]), atol=1e-15)
    g61 = float(min(np.min(con_grid(fam, c, Qb[k:k + 4000])) for k in range(0, len(Qb), 4000)))
    # active constraints
    active, grads = [], []
    for j, (e, v, w) in enumerate(wf):
        if v - r_star < 1e-7:
            active.append((j, e, v, w))
    for (j, e, w), f in zip(P.desc, P.fns):
        v = f(c)[0]
        if v - r_star < 1e-7 and not any(aj == j and np.allclose(ae, e, atol=1e-6)
                                         for aj, ae, _, _ in active):
            active.append((j, e, con_e(fam, c, j, e)[0], con_e(fam, c, j, e)[2]))
    act_out = []
    for j, e, v, w in active:
        entry = {"constraint": fam.cname(j), "euler": [float(q) for q in e],
                 "slack": float(v), "slack_minus_r_star": float(v - r_star),
                 "base_sign": [int(s) for s in np.sign(w[:3]) * (fam.tb > 0)],
                 "platform_sign": [int(s) for s in np.sign(w[3:]) * (fam.tp > 0)]}
        if j < 12:
            i = j // 2
            Q = gc.rot(e)
            G = fam.gens(Q)
            x = c - (fam.a[i] - Q @ fam.b[i])
            if j % 2 == 0:
                d_v, w_v, ok = rs.dmin_vertex(x, G)
                d_b, _ = rs.dmin_bvls(x, G)
                entry["dmin_vertex_is_kkt"] = bool(ok)
                entry["dmin_bvls_minus_vertex"] = float(d_b - d_v)
                r = x - G @ w_v
                grads.append(r / np.linalg.norm(r))
            else:
                d, wv = rs.dmax_vertex(x, G)
                r = x - G @ wv
                grads.append(-r / np.linalg.norm(r))
        else:
            k = j - 12
            pc = joint_piece(fam, k, e, w)
            grads.append(cone_f(pc, c)[1])
            entry["direct_distance"] = direct_joint(fam, k, e, w, c)
            entry["interior_members_minus_vertex_min"] = interior_member_check(fam, k, e, c)
            vals = np.sort(joint_vertex_values(fam, k, c, gc.rot(e)[None])[0])
            entry["second_best_member_gap"] = float(vals[1] - vals[0])
        act_out.append(entry)
    Gm = np.vstack([np.array(grads).T, np.ones(len(grads))])
    lam, res = nnls(Gm, np.array([0, 0, 0, 1.0]))
    for entry, l in zip(act_out, lam):
        entry["kkt_multiplier"] = float(l)
    in_region = bool(all(np.all((c >= rs.region(fam, gc.rot(e))[:, 0]) &
                                (c <= rs.region(fam, gc.rot(e))[:, 1])) for e in rs.grid(box, 5)))
    out = {
        "id": cid, "robot": ROBOT,
        "tolerance": {"base": fam.tb, "platform": fam.tp, "stroke": fam.ts},
        "joints": "12 deg at base (axis e_z) and platform (axis e_z in the moving frame)",
        "euler_range": spec,
        "cli": "--robot %s --euler-range=%s" % (ROBOT, spec),
        "region": [float(v) for lh in reg for v in lh],
        "r_star": r_star, "center": [float(v) for v in c],
        "active": act_out,
        "g_exchange": t, "g_relaxed_exchange": t_relax, "g_fine_grid": t_fine,
        "g_grid61": g61,
        "kkt_residual": float(res), "pieces": len(P.fns), "exchange_iterations": len(hist),
        "center_in_default_region_5grid": in_region,
    }
    if full:
        E5 = rs.grid(box, 5)
        stroke_pcs = [(j, d[1]) for d in P.desc for j in [d[0]] if j < 12]
        stroke_pcs += [(j, e) for e in E5 for j in range(12)]
        cones = [joint_piece(fam, d[0] - 12, d[1], d[2]) for d in P.desc if d[0] >= 12]
        for e in E5:
            Q = gc.rot(e)[None]
            for k in range(len(fam.joints)):
                w = S64[int(np.argmin(joint_vertex_values(fam, k, c, Q)[0]))]
                cones.append(joint_piece(fam, k, e, w))
        ub, h, cells = bnb_upper(fam, stroke_pcs, cones, reg, r_star - 1e-9)
        out["upper_bnb"] = ub
        out["global_bracket"] = [r_star, ub]
        out["bnb_final_edge_mm"] = h
        out["bnb_final_cells"] = cells
        out["bnb_pieces"] = len(stroke_pcs) + len(cones)
        out["det_signs_sampled_on_ball"] = rs.det_sign_check(fam, c, r_star, box)
    out["abs_err"] = max(1e-8, 10 * abs(t_relax - t_fine), 10 * abs(t - t_fine),
                         max(0.0, r_star - g61))
    out["seconds"] = round(time.time() - t0, 1)
    print(cid, spec, "r* =", repr(r_star), "relaxed", repr(t_relax), "g61", g61,
          "centre", c.tolist(), "upper", out.get("upper_bnb"),
          "det", out.get("det_signs_sampled_on_ball"), "%.1fs" % out["seconds"], flush=True)
    for a in act_out:
        print("   ", a["constraint"], a["euler"], a["slack_minus_r_star"], a["kkt_multiplier"],
              a.get("direct_distance"), a.get("interior_members_minus_vertex_min"), flush=True)
    return out


def main():
    t0 = time.time()
    with open(os.path.join(gc.DATA, "msfs_set_limits.json")) as f:
        nom_ref = next(cs for cs in json.load(f)["cases"] if cs["id"] == "joints12_euler2")
    nominal_ref = nom_ref["value"]
    c0 = run_case("euler2_nominal", "-2:2,-2:2,0:0", zero_tol=True, full=False)
    assert abs(c0["r_star"] - nominal_ref) < 1e-7, (c0["r_star"], nominal_ref)
    c1 = run_case("euler2_tol", "-2:2,-2:2,0:0")
    assert c1["r_star"] < c0["r_star"]
    c2 = run_case("euler2psi_tol", "-2:2,-2:2,-2:2")
    assert c2["r_star"] <= c1["r_star"] + 1e-9
    c0["robot"] = ROBOT + " with the tolerances set to 0 (= data/reference/table4-joints-12.toml)"
    c0["msfs_set_limits_joints12_euler2_reference"] = nominal_ref
    c0["diff_to_reference"] = c0["r_star"] - nominal_ref
    doc = {
        "units": "mm, deg",
        "description": "Robust MSFS of the table4-joints-12-tolerances family over Euler-angle "
                       "boxes: r* = max_c min over Q in S, legs, members of min(stroke slacks "
                       "(dmin - sup rho_min, inf rho_max - dmax to the zonotope C_i(Q)), "
                       "joint-limit distances sin(alpha) y.v - cos(alpha) |y_perp| of the leg "
                       "vector y = c - a + Q b, v = e_z (base) or Q e_z (platform)); see "
                       "data/reference/README.md",
        "method": "exchange method: pieces (constraint, orientation, worst member); inner worst "
                  "orientation from a 9-per-angle grid + L-BFGS-B (Danskin gradients), outer "
                  "SLSQP epigraph; strokes as ref_robust_msfs_set.py; joint minimum over the "
                  "members exact at the 64 vertex pairs (concave in y, y affine in the member); "
                  "check on a 21-per-angle grid (+ refinement) and a 61-per-angle brute grid; "
                  "Lipschitz branch and bound over finitely many pieces for upper_bnb; see "
                  "ref_robust_msfs_set_joints.py",
        "cases": [c1, c2, c0],
        "checks": {"nominal_reproduces_msfs_set_limits": bool(abs(c0["diff_to_reference"]) < 1e-7),
                   "robust_below_nominal": bool(c1["r_star"] < c0["r_star"]),
                   "psi_set_below": bool(c2["r_star"] <= c1["r_star"] + 1e-9)},
        "seconds": round(time.time() - t0, 1),
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print("total %.1fs" % (time.time() - t0))


if __name__ == "__main__":
    main()
