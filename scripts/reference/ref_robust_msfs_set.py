"""robust_msfs_set.json: the robust MSFS (stroke part) of a family of robots (manufacturing
tolerances) over an orientation set S (an Euler-angle box), independent of the Rust code.

The family (a `[tolerance]` table): every base coordinate within +-tb of its nominal value,
every platform coordinate within +-tp, every stroke bound within +-ts, each leg independently;
the orientation Q is common to all legs. The robust MSFS over S is
  r* = max_c g(c),
  g(c) = min_{Q in S} min_i min( dmin(c, C_i(Q)) - sup rho_min_i , inf rho_max_i - dmax(c, C_i(Q)) ),
  C_i(Q) = { a - Q b : a in A_i, b in B_i } = (a_i - Q b_i) + G_i(Q) [-1, 1]^6,
  G_i(Q) = [tb I, -tp Q]  (a zonotope with 6 generators).
  * dmax: max over the 64 vertices w in {-1, 1}^6 of |x - G w|, x = c - (a_i - Q b_i) (a convex
    function on a box is maximal at a vertex): exact by enumeration.
  * dmin: the distance to the zonotope, min |x - G w| over w in [-1, 1]^6 (a convex QP). Far
    from the zonotope the minimiser is a vertex: w = sign(G^T r), r = x - G w, iterated to a fixed
    point with every |g_j . r| > 0 is the KKT point (exact). Otherwise scipy's bounded least
    squares (lsq_linear, BVLS). At the final centre every active dmin is cross-checked with BVLS
    and certified by the dual bound n.x - sum_j |g_j . n| <= dmin (n = r/|r|): primal - dual gap.
Method (exchange / semi-infinite programme, as in ref_msfs_set.py):
  * inner problem, per centre c and constraint (leg, stroke end): the worst orientation over the
    Euler box from a grid of 9 points per non-degenerate angle (corners included), refined by
    L-BFGS-B (analytic gradient, Danskin: the optimal vertex / nearest point held fixed) from the
    3 best grid points;
  * outer problem: SLSQP on the epigraph form  max t  s.t.  t <= f_p(c)  for every piece
    p = (leg, stroke end, orientation) collected so far (f_p with the orientation fixed:
    dmin/dmax to the fixed zonotope, gradient (c - z)/|c - z|), then new worst orientations at
    the new centre, until the value no longer moves;
  * start: best point of a 2 mm grid of centres near the home position (3^k orientation grid);
  * checks: g at the final centre from an independent finer orientation grid (21 points per
    angle) + refinement from the 4 best; KKT multipliers of the active pieces (NNLS on the
    gradients, sum 1); a Lipschitz branch and bound over centre cells of the default region at
    the middle orientation of F(c) = min over a finite set of pieces (the collected ones and the
    set's corners; F >= g, F is 1-Lipschitz; dmin is over-estimated and dmax under-estimated by
    a vertex distance, so the bound stays valid) gives an upper bound `upper_bnb` >= r*; det J sign sampled on
    ball x S for the nominal and 6 random members (the singular set is far: one sign).
Self-checks (assertions): the nominal Table IV robot over -2:2,-2:2,-2:2 reproduces case `euler2`
of msfs_set.json (21.064638625383225) to 1e-6; the family at the degenerate set 0:0,0:0,0:0 lies
in the bracket [best_found, upper] of case `a` of robust_msfs.json; robust <= nominal.

Run from the repository root (numpy + scipy, about 1.5 min):
    python3 scripts/reference/ref_robust_msfs_set.py
"""
import json
import math
import os
import time
import tomllib

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")      # skinny matrix products: threads only cost time here
import numpy as np  # noqa: E402
from scipy.optimize import lsq_linear, minimize, nnls  # noqa: E402

import gs_common as gc  # noqa: E402

ROOT = gc.ROOT
OUT = os.path.join(gc.DATA, "robust_msfs_set.json")
SIGNS64 = np.array([[s0, s1, s2, s3, s4, s5] for s0 in (-1, 1) for s1 in (-1, 1)
                    for s2 in (-1, 1) for s3 in (-1, 1) for s4 in (-1, 1) for s5 in (-1, 1)], float)


# ----------------------------------------------------------------------------------- family
class Family:
    def __init__(self, path, zero_tol=False):
        with open(os.path.join(ROOT, path), "rb") as f:
            d = tomllib.load(f)
        t = d.get("tolerance", {})
        self.tb, self.tp, self.ts = (0.0, 0.0, 0.0) if zero_tol else (
            float(t.get(k, 0.0)) for k in ("base", "platform", "stroke"))
        legs = d["legs"]
        self.a = np.array([l["base"] for l in legs], float)
        self.b = np.array([l["platform"] for l in legs], float)
        s = np.array([l["stroke"] for l in legs], float)
        self.rmin_sup = s[:, 0] + self.ts
        self.rmax_inf = s[:, 1] - self.ts
        self.rmax_sup = s[:, 1] + self.ts
        self.rmin_nom, self.rmax_nom = s[:, 0], s[:, 1]

    def gens(self, Q):
        """G (..., 3, 6) = [tb I, -tp Q] for Q (..., 3, 3)."""
        I = np.broadcast_to(np.eye(3), Q.shape)
        return np.concatenate([self.tb * I, -self.tp * Q], axis=-1)

    def point(self, i, w, Q):
        """a, b of the member of leg i given by w in [-1,1]^6."""
        return self.a[i] + self.tb * w[:3], self.b[i] + self.tp * w[3:]


def rot_d(e):
    """Q and dQ/de_k (per degree) for e = (phi, theta, psi) in degrees, Q = Rz Ry Rx."""
    phi, th, psi = np.radians(np.asarray(e, float))
    cx, sx, cy, sy, cz, sz = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    dRx = np.array([[0, 0, 0], [0, -sx, -cx], [0, cx, -sx]])
    dRy = np.array([[-sy, 0, cy], [0, 0, 0], [-cy, 0, -sy]])
    dRz = np.array([[-sz, -cz, 0], [cz, -sz, 0], [0, 0, 0]])
    k = math.pi / 180
    return Rz @ Ry @ Rx, [k * Rz @ Ry @ dRx, k * Rz @ dRy @ Rx, k * dRz @ Ry @ Rx]


def rots(E):
    return np.array([gc.rot(e) for e in E])


# ----------------------------------------------------------------------------------- distances
def dmin_vertex(x, G, iters=30):
    """Vectorised: x (..., 3), G (..., 3, 6). Returns (dist, w, ok): w = sign(G^T r) fixed point;
    ok where the fixed point was reached with every |g_j . r| > 1e-9 |r| |g_j| (then exact).
    dist is always the distance to a point of the zonotope (an upper bound of dmin)."""
    w = np.sign(np.einsum("...k,...kj->...j", x, G))
    for _ in range(iters):
        r = x - np.einsum("...kj,...j->...k", G, w)
        s = np.einsum("...k,...kj->...j", r, G)
        wn = np.sign(s)
        if np.array_equal(wn, w):
            break
        w = wn
    r = x - np.einsum("...kj,...j->...k", G, w)
    s = np.einsum("...k,...kj->...j", r, G)
    gn = np.linalg.norm(G, axis=-2)
    rn = np.linalg.norm(r, axis=-1)
    strict = (np.abs(s) > 1e-9 * rn[..., None] * gn) | (gn == 0)
    ok = np.all(strict & ((np.sign(s) == w) | (gn == 0)), axis=-1)
    return rn, w, ok


def dmin_bvls(x, G):
    if not np.any(G):
        return float(np.linalg.norm(x)), np.zeros(6)
    r = lsq_linear(G, x, bounds=(-1.0, 1.0), method="bvls", tol=1e-15, lsq_solver="exact")
    w = np.clip(r.x, -1, 1)
    return float(np.linalg.norm(x - G @ w)), w


def dmin_one(x, G):
    d, w, ok = dmin_vertex(x, G)
    if ok:
        return float(d), w
    return dmin_bvls(x, G)


def dmin_dual(x, G, w):
    """dual lower bound n.x - sum_j |g_j . n| with n = r/|r|, r = x - G w."""
    r = x - G @ w
    n = r / np.linalg.norm(r)
    return float(n @ x - np.sum(np.abs(n @ G)))


def dmax_vertex(x, G):
    """x (..., 3), G (..., 3, 6) -> (dmax, w): enumerate the 64 vertices."""
    z = np.einsum("...kj,vj->...vk", G, SIGNS64)            # (..., 64, 3)
    d = np.linalg.norm(x[..., None, :] - z, axis=-1)
    k = np.argmax(d, axis=-1)
    return np.take_along_axis(d, k[..., None], -1)[..., 0], SIGNS64[k]


# ----------------------------------------------------------------------------------- slacks
def slacks_grid(fam, c, Qs):
    """slack (M, 12) of all constraints j = 2 i + end at centre c for orientations Qs (M,3,3)."""
    G = fam.gens(Qs)
    out = np.empty((len(Qs), 12))
    for i in range(6):
        x = c[None, :] - (fam.a[i][None, :] - Qs @ fam.b[i])
        dn, w, ok = dmin_vertex(x, G)
        for m in np.nonzero(~ok)[0]:
            dn[m] = dmin_bvls(x[m], G[m])[0]
        dx, _ = dmax_vertex(x, G)
        out[:, 2 * i] = dn - fam.rmin_sup[i]
        out[:, 2 * i + 1] = fam.rmax_inf[i] - dx
    return out


def slack_e(fam, c, j, e):
    """slack j at centre c, orientation e, with its gradient in e (Danskin) and the vertex/w."""
    i = j // 2
    Q, dQ = rot_d(e)
    G = fam.gens(Q)
    x = c - (fam.a[i] - Q @ fam.b[i])
    if j % 2 == 0:
        d, w = dmin_one(x, G)
    else:
        d, w = dmax_vertex(x, G)
    a, b = fam.point(i, w, Q)
    l = c - a + Q @ b
    grad = np.array([l @ (dk @ b) for dk in dQ]) / np.linalg.norm(l)
    if j % 2 == 0:
        return d - fam.rmin_sup[i], grad, w
    return fam.rmax_inf[i] - d, -grad, w


def piece(fam, j, e):
    """f_p(c) for the piece (j, e): value and gradient in c."""
    i = j // 2
    Q = gc.rot(e)
    G = fam.gens(Q)
    c0 = fam.a[i] - Q @ fam.b[i]

    def f(c):
        x = c - c0
        if j % 2 == 0:
            d, w = dmin_one(x, G)
            r = x - G @ w
            return d - fam.rmin_sup[i], r / d
        d, w = dmax_vertex(x, G)
        r = x - G @ w
        return fam.rmax_inf[i] - d, -r / d
    return f


def grid(box, n):
    axes = [np.linspace(lo, hi, n) if hi > lo else np.array([lo]) for lo, hi in box]
    return np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T


GRID_CACHE = {}


def grid_rots(box, n):
    key = (tuple(box), n)
    if key not in GRID_CACHE:
        E = grid(box, n)
        GRID_CACHE[key] = (E, rots(E))
    return GRID_CACHE[key]


def worst_all(fam, c, box, n=9, starts=3):
    """worst orientation per constraint j: list of (e, value)."""
    E, Qs = grid_rots(box, n)
    S = slacks_grid(fam, c, Qs)
    lo, hi = np.array([b[0] for b in box]), np.array([b[1] for b in box])
    bounds = [(a, b) for a, b in box]
    res = []
    for j in range(12):
        order = np.argsort(S[:, j])[:starts]
        best_e, best_v = E[order[0]], S[order[0], j]
        for k in order:
            r = minimize(lambda e: slack_e(fam, c, j, e)[:2], E[k], jac=True, method="L-BFGS-B",
                         bounds=bounds, options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 500})
            ee = np.clip(r.x, lo, hi)
            v = slack_e(fam, c, j, ee)[0]
            if v < best_v:
                best_e, best_v = ee, v
        res.append((np.asarray(best_e, float), float(best_v)))
    return res


def g_val(fam, c, box, n=9, starts=3):
    w = worst_all(fam, c, box, n, starts)
    return min(v for _, v in w), w


# ----------------------------------------------------------------------------------- exchange
def solve(fam, box, c0, iters=40):
    c = np.asarray(c0, float)
    pieces, fns = [], []
    t_prev, hist = None, []
    for it in range(iters):
        for j, (e, _) in enumerate(worst_all(fam, c, box)):
            if not any(pj == j and np.allclose(pe, e, atol=1e-9) for pj, pe in pieces):
                pieces.append((j, e))
                fns.append(piece(fam, j, e))
        x0 = np.concatenate([c, [min(f(c)[0] for f in fns)]])
        cons = [{"type": "ineq",
                 "fun": (lambda x, f=f: f(x[:3])[0] - x[3]),
                 "jac": (lambda x, f=f: np.concatenate([f(x[:3])[1], [-1.0]]))} for f in fns]
        r = minimize(lambda x: -x[3], x0, jac=lambda x: np.array([0, 0, 0, -1.0]),
                     method="SLSQP", constraints=cons, options={"ftol": 1e-16, "maxiter": 1000})
        c, t_relax = r.x[:3], float(r.x[3])
        t, _ = g_val(fam, c, box)
        hist.append((t_relax, t))
        if t_prev is not None and abs(t - t_prev) < 1e-12 and abs(t_relax - t) < 1e-9 and it > 1:
            break
        t_prev = t
    return c, t, t_relax, pieces, fns, hist


def coarse_start(fam, box):
    xs = np.arange(-40.0, 40.01, 2.0)
    zs = np.arange(500.0, 560.01, 2.0)
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    gm = np.full(len(P), np.inf)
    for e in grid(box, 3):
        gm = np.minimum(gm, F_points(fam, P, [(j, e) for j in range(12)]))
    return P[np.argmax(gm)]


def F_points(fam, P, pcs):
    """min over the pieces pcs of f_p at points P (N,3), over-estimated: dmin by a vertex
    distance (>= dmin), dmax by one vertex distance (<= dmax); exact far from the zonotopes."""
    out = np.full(len(P), np.inf)
    for j, e in pcs:
        i = j // 2
        Q = gc.rot(e)
        G = fam.gens(Q)
        x = P - (fam.a[i] - Q @ fam.b[i])
        if j % 2 == 0:   # two sign-fixed-point steps: some vertex of the zonotope
            w = np.sign(x @ G)
            w = np.sign((x - w @ G.T) @ G)
            d = np.linalg.norm(x - w @ G.T, axis=1) - fam.rmin_sup[i]
        else:       # the vertex w = -sign(G^T x): a lower bound of dmax (exact far away)
            w = -np.sign(x @ G)
            d = fam.rmax_inf[i] - np.linalg.norm(x - w @ G.T, axis=1)
        np.minimum(out, d, out=out)
    return out


def region(fam, Q):
    """default region at Q for the family: bounding box of the outer balls of every member
    (largest rho_max, zonotope bounding boxes), cut at z >= the highest shell centre."""
    c = fam.a - fam.b @ Q.T
    half = fam.tb + fam.tp * np.abs(Q).sum(axis=1)
    lo = np.max(c - half - fam.rmax_sup[:, None], axis=0)
    hi = np.min(c + half + fam.rmax_sup[:, None], axis=0)
    lo[2] = max(lo[2], np.max(c[:, 2] + half[2]))
    return np.stack([lo, hi], axis=1)


def bnb_upper(fam, pcs, reg, best, h0=16.0, h_final=2e-6, max_cells=3_000_000):
    """Lipschitz branch and bound of F = min over pcs (1-Lipschitz, F >= g): r* <= upper."""
    axes = [np.arange(lo + h0 / 2, hi + h0 / 2, h0) for lo, hi in reg]
    m = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    h = h0
    off1 = np.array([[dx, dy, dz] for dx in (-1, 1) for dy in (-1, 1) for dz in (-1, 1)], float)
    while True:
        v = np.concatenate([F_points(fam, m[k:k + 200000], pcs) for k in range(0, len(m), 200000)])
        r_h = h * math.sqrt(3) / 2
        keep = v + r_h >= best
        m, v = m[keep], v[keep]
        upper = float(np.max(v) + r_h) if len(m) else best
        if h <= h_final or 8 * len(m) > max_cells or not len(m):
            return upper, h, int(len(m))
        h /= 2
        m = (m[:, None, :] + off1[None] * (h / 2)).reshape(-1, 3)


# ----------------------------------------------------------------------------------- checks
def det_sign_check(fam, c, r, box, members=6, n=1500, seed=1):
    rng = np.random.default_rng(seed)
    signs = set()
    for k in range(members + 1):
        if k == 0:
            A, B = fam.a, fam.b
        else:
            A = fam.a + rng.uniform(-fam.tb, fam.tb, (6, 3)) if fam.tb else fam.a
            B = fam.b + rng.uniform(-fam.tp, fam.tp, (6, 3)) if fam.tp else fam.b
        rob = gc.Robot("member", A, B, fam.rmin_nom, fam.rmax_nom)
        for _ in range(n):
            v = rng.normal(size=3)
            v /= np.linalg.norm(v)
            p = c + r * rng.uniform() ** (1 / 3) * v
            e = [rng.uniform(lo, hi) for lo, hi in box]
            signs.add(int(np.sign(np.linalg.det(gc.jac_np(rob, gc.rot(e), p)))))
    return sorted(signs)


def name(j):
    return "leg%d_rho_%s" % (j // 2 + 1, "min" if j % 2 == 0 else "max")


def run_case(cid, robot, spec, zero_tol=False, full=True):
    t0 = time.time()
    fam = Family(robot, zero_tol)
    box = [tuple(map(float, s.split(":"))) for s in spec.split(",")]
    mid = gc.rot([(lo + hi) / 2 for lo, hi in box])
    reg = region(fam, mid)
    c0 = coarse_start(fam, box)
    c, t, t_relax, pieces, fns, hist = solve(fam, box, c0)
    # independent finer orientation grid at the final centre
    t_fine, wf = g_val(fam, c, box, n=21, starts=4)
    r_star = t_fine
    # active pieces: (leg, end) whose worst value is within 1e-7, with orientation and vertex
    active = []
    for j, (e, v) in enumerate(wf):
        if v - r_star < 1e-7:
            active.append((j, e, v))
    # also other orientations of the same (leg, end) among collected pieces that are active
    for (j, e), f in zip(pieces, fns):
        v = f(c)[0]
        if v - r_star < 1e-7 and not any(aj == j and np.allclose(ae, e, atol=1e-6)
                                         for aj, ae, _ in active):
            active.append((j, e, v))
    act_out, grads = [], []
    for j, e, v in active:
        i = j // 2
        Q = gc.rot(e)
        G = fam.gens(Q)
        x = c - (fam.a[i] - Q @ fam.b[i])
        val, _, w = slack_e(fam, c, j, e)
        entry = {"constraint": name(j), "euler": [float(q) for q in e], "slack": float(val),
                 "base_sign": [int(s) for s in np.sign(w[:3]) * (fam.tb > 0)],
                 "platform_sign": [int(s) for s in np.sign(w[3:]) * (fam.tp > 0)]}
        if j % 2 == 0:
            d_v, w_v, ok = dmin_vertex(x, G)
            d_b, w_b = dmin_bvls(x, G)
            entry["dmin_vertex_kkt"] = float(d_v)
            entry["dmin_vertex_is_kkt"] = bool(ok)
            entry["dmin_bvls_minus_vertex"] = float(d_b - d_v)
            entry["dmin_primal_dual_gap"] = float(d_v - dmin_dual(x, G, w_v))
            r = x - G @ w_v
            grads.append(r / np.linalg.norm(r))
        else:
            d, w = dmax_vertex(x, G)
            r = x - G @ w
            grads.append(-r / np.linalg.norm(r))
        act_out.append(entry)
    # KKT multipliers: sum lambda_p grad_p = 0, sum lambda_p = 1, lambda >= 0
    Gm = np.vstack([np.array(grads).T, np.ones(len(grads))])
    lam, res = nnls(Gm, np.array([0, 0, 0, 1.0]))
    for entry, l in zip(act_out, lam):
        entry["kkt_multiplier"] = float(l)
    in_region = bool(all(np.all((c >= region(fam, gc.rot(e))[:, 0]) & (c <= region(fam, gc.rot(e))[:, 1]))
                         for e in grid(box, 5)))
    out = {
        "id": cid, "robot": robot,
        "tolerance": {"base": fam.tb, "platform": fam.tp, "stroke": fam.ts},
        "euler_range": spec,
        "region": [float(v) for lh in reg for v in lh],
        "r_star": r_star, "center": [float(v) for v in c],
        "active": act_out,
        "g_exchange": t, "g_relaxed_exchange": t_relax, "g_fine_grid": t_fine,
        "kkt_residual": float(res), "pieces": len(pieces), "exchange_iterations": len(hist),
        "center_in_default_region_5grid": in_region,
    }
    if full:
        corners = [(j, e) for e in grid(box, 2) for j in range(12)]
        ub, h, cells = bnb_upper(fam, pieces + corners, reg, r_star - 1e-9)
        out["upper_bnb"] = ub
        out["global_bracket"] = [r_star, ub]
        out["bnb_final_edge_mm"] = h
        out["bnb_final_cells"] = cells
        out["det_signs_sampled_on_ball"] = det_sign_check(fam, c, r_star, box)
        out["half_stroke_bound"] = float(np.min(fam.rmax_inf - fam.rmin_sup) / 2)
    out["abs_err"] = max(1e-8, 10 * abs(t_relax - t_fine), 10 * abs(t - t_fine))
    out["seconds"] = round(time.time() - t0, 1)
    print(cid, spec, "r* =", repr(r_star), "relaxed", repr(t_relax), "centre", c.tolist(),
          "active", [(a["constraint"], a["euler"]) for a in act_out],
          "upper", out.get("upper_bnb"), "det", out.get("det_signs_sampled_on_ball"),
          "%.1fs" % out["seconds"], flush=True)
    return out


def main():
    t0 = time.time()
    tol_robot = "robots/table4-tolerances.toml"
    with open(os.path.join(gc.DATA, "msfs_set.json")) as f:
        nominal_ref = next(cs for cs in json.load(f)["cases"] if cs["id"] == "euler2")["r_star"]
    with open(os.path.join(gc.DATA, "robust_msfs.json")) as f:
        ra = next(cs for cs in json.load(f)["cases"] if cs["id"] == "a")

    deg = run_case("degenerate_identity_tol", tol_robot, "0:0,0:0,0:0", full=False)
    assert ra["best_found"] - 1e-7 <= deg["r_star"] <= ra["upper"] + 1e-7, (deg["r_star"], ra)
    c3 = run_case("euler2_nominal", tol_robot, "-2:2,-2:2,-2:2", zero_tol=True)
    assert abs(c3["r_star"] - nominal_ref) < 1e-6, (c3["r_star"], nominal_ref)
    c1 = run_case("euler2_tol", tol_robot, "-2:2,-2:2,0:0")
    c2 = run_case("euler2psi_tol", tol_robot, "-2:2,-2:2,-2:2")
    assert c2["r_star"] < c3["r_star"]
    assert c2["r_star"] <= c1["r_star"] + 1e-9
    c3["robot"] = "robots/table4-tolerances.toml with the tolerances set to 0 (= Table IV)"
    c3["msfs_set_euler2_reference"] = nominal_ref
    c3["diff_to_reference"] = c3["r_star"] - nominal_ref
    deg["robust_msfs_a_bracket"] = [ra["best_found"], ra["upper"]]
    doc = {
        "description": "Robust MSFS (stroke part) of the Table IV tolerance family over Euler-angle "
                       "boxes of orientations: r* = max_c min over Q in S, legs i of "
                       "min(dmin(c, C_i(Q)) - sup rho_min_i, inf rho_max_i - dmax(c, C_i(Q))), "
                       "C_i(Q) = {a - Q b : a in A_i, b in B_i}; see data/reference/README.md",
        "method": "exchange method (semi-infinite programme): pieces (leg, stroke end, "
                  "orientation); inner worst orientation from a 9-per-angle grid + L-BFGS-B, "
                  "outer SLSQP epigraph; dmax by the 64 vertices, dmin by the KKT vertex fixed "
                  "point (BVLS fallback, dual-bound certificate); check on a 21-per-angle grid; "
                  "Lipschitz branch and bound over a finite piece set for upper_bnb; "
                  "see ref_robust_msfs_set.py",
        "cases": [c1, c2, c3],
        "checks": {"degenerate_identity": deg,
                   "robust_below_nominal": bool(c2["r_star"] < c3["r_star"])},
        "seconds": round(time.time() - t0, 1),
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print("total %.1fs" % (time.time() - t0))


if __name__ == "__main__":
    main()
