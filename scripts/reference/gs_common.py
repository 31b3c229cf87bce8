"""Shared model code for the Gough-Stewart reference data (independent Python implementation).

Conventions (contract with the Rust code):
  * leg i: base point a_i (fixed frame), platform point b_i (moving frame), stroke [rho_min_i, rho_max_i]
  * euler = (phi, theta, psi) in degrees, Q = Rz(psi) @ Ry(theta) @ Rx(phi)
  * l_i = p + Q b_i - a_i, rho_i = |l_i|, shell centres c_i = a_i - Q b_i
  * J row i = [l_i^T, ((Q b_i) x l_i)^T]  (unnormalised)
"""
import os
import tomllib
import numpy as np
import mpmath as mp

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
DATA = os.path.join(ROOT, "data", "reference")

# Table IV robot, decimal inputs kept as strings so they can be used as exact rationals.
TABLE4_STR = {
    "xa": ["92.58", "132.58", "40.00", "-40.00", "-132.58", "-92.58"],
    "ya": ["99.64", "30.36", "-130.00", "-130.00", "30.36", "99.64"],
    "za": ["23.10"] * 6,
    "xb": ["30.00", "78.22", "48.22", "-48.22", "-78.22", "-30.00"],
    "yb": ["73.00", "-10.52", "-62.48", "-62.48", "-10.52", "73.00"],
    "zb": ["-37.10"] * 6,
    "rmin": ["454.5"] * 6,
    "rmax": ["504.5"] * 6,
}


class Robot:
    def __init__(self, name, a, b, rmin, rmax):
        self.name = name
        self.a = np.asarray(a, float)
        self.b = np.asarray(b, float)
        self.rmin = np.asarray(rmin, float)
        self.rmax = np.asarray(rmax, float)


def table4():
    s = TABLE4_STR
    a = np.array([[float(s["xa"][i]), float(s["ya"][i]), float(s["za"][i])] for i in range(6)])
    b = np.array([[float(s["xb"][i]), float(s["yb"][i]), float(s["zb"][i])] for i in range(6)])
    return Robot("table4", a, b, [float(v) for v in s["rmin"]], [float(v) for v in s["rmax"]])


def load_toml(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    legs = d["legs"]
    assert len(legs) == 6
    a = [l["base"] for l in legs]
    b = [l["platform"] for l in legs]
    rmin = [l["stroke"][0] for l in legs]
    rmax = [l["stroke"][1] for l in legs]
    return Robot(d["name"], a, b, rmin, rmax)


def generic():
    return load_toml(os.path.join(ROOT, "robots", "generic.toml"))


def robot_by_name(name):
    return {"table4": table4, "generic": generic}[name]()


# ----------------------------------------------------------------------------------- rotations
def rot(euler_deg):
    phi, th, psi = np.radians(np.asarray(euler_deg, float))
    cx, sx = np.cos(phi), np.sin(phi)
    cy, sy = np.cos(th), np.sin(th)
    cz, sz = np.cos(psi), np.sin(psi)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def rot_mp(euler_deg):
    """Rotation matrix in mpmath (current mp.dps), euler given as floats/strings in degrees."""
    phi, th, psi = [mp.radians(mp.mpf(v)) for v in euler_deg]
    cx, sx = mp.cos(phi), mp.sin(phi)
    cy, sy = mp.cos(th), mp.sin(th)
    cz, sz = mp.cos(psi), mp.sin(psi)
    Rx = mp.matrix([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = mp.matrix([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = mp.matrix([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz * Ry * Rx


def shell_centres(robot, Q):
    return robot.a - robot.b @ Q.T


def default_region(robot, Q):
    c = shell_centres(robot, Q)
    lo = np.max(c - robot.rmax[:, None], axis=0)
    hi = np.min(c + robot.rmax[:, None], axis=0)
    lo[2] = max(lo[2], np.max(c[:, 2]))
    return np.array([lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]])


# ----------------------------------------------------------------------------------- Jacobian
def jac_np(robot, Q, p):
    qb = robot.b @ Q.T
    l = p[None, :] + qb - robot.a
    m = np.cross(qb, l)
    return np.hstack([l, m])


def det_mp(robot, euler, p, dps=50, a=None, b=None):
    """det J in mpmath.  a, b may be given as 6x3 lists of exact strings / mpf."""
    with mp.workdps(dps):
        Q = rot_mp(euler)
        A = a if a is not None else robot.a.tolist()
        B = b if b is not None else robot.b.tolist()
        P = [mp.mpf(v) for v in p]
        M = mp.matrix(6, 6)
        for i in range(6):
            qb = [sum(Q[r, k] * mp.mpf(B[i][k]) for k in range(3)) for r in range(3)]
            l = [P[r] + qb[r] - mp.mpf(A[i][r]) for r in range(3)]
            m = [qb[1] * l[2] - qb[2] * l[1], qb[2] * l[0] - qb[0] * l[2], qb[0] * l[1] - qb[1] * l[0]]
            for k in range(3):
                M[i, k] = l[k]
                M[i, 3 + k] = m[k]
        return _det_lu(M)


def _det_lu(M):
    """determinant by Gaussian elimination with partial pivoting (returns 0 for exactly singular input)"""
    n = M.rows
    A = [[M[i, j] for j in range(n)] for i in range(n)]
    det = mp.mpf(1)
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(A[i][k]))
        if A[p][k] == 0:
            return mp.mpf(0)
        if p != k:
            A[k], A[p] = A[p], A[k]
            det = -det
        det *= A[k][k]
        for i in range(k + 1, n):
            f = A[i][k] / A[k][k]
            if f != 0:
                for j in range(k + 1, n):
                    A[i][j] -= f * A[k][j]
    return det


# ----------------------------------------------------------------------------------- cubic polynomial det J(p)
MONO = [(i, j, k) for d in range(4) for i in range(d, -1, -1) for j in range(d - i, -1, -1) for k in [d - i - j]]
# 20 monomials x^i y^j z^k, i+j+k <= 3, ordered by degree


class DetPoly:
    """det J(p) at fixed Q as an exact-degree-3 polynomial, stored around an origin o:
    P(p) = sum coef[m] * (p-o)^MONO[m].  Coefficients obtained by interpolation in mpmath (50 digits)
    on the principal lattice (unisolvent for degree 3) and verified at extra random points."""

    def __init__(self, robot, euler, origin, scale=50.0, dps=50, verify=True):
        self.origin = np.asarray(origin, float)
        o = self.origin
        with mp.workdps(dps):
            rows, vals = [], []
            for (i, j, k) in MONO:
                u = (i * scale, j * scale, k * scale)
                p = [mp.mpf(o[q]) + mp.mpf(u[q]) for q in range(3)]
                vals.append(det_mp(robot, euler, p, dps))
                rows.append([mp.mpf(u[0]) ** a * mp.mpf(u[1]) ** b * mp.mpf(u[2]) ** c for (a, b, c) in MONO])
            A = mp.matrix(rows)
            coef = mp.lu_solve(A, mp.matrix(vals))
            self.coef_mp = [coef[m] for m in range(20)]
            self.coef = np.array([float(c) for c in self.coef_mp])
            if verify:
                rng = np.random.default_rng(1)
                for _ in range(3):
                    u = rng.uniform(-2 * scale, 2 * scale, 3)
                    d1 = det_mp(robot, euler, [mp.mpf(o[q]) + mp.mpf(u[q]) for q in range(3)], dps)
                    d2 = sum(self.coef_mp[m] * mp.mpf(u[0]) ** a * mp.mpf(u[1]) ** b * mp.mpf(u[2]) ** c
                             for m, (a, b, c) in enumerate(MONO))
                    assert abs(d1 - d2) <= mp.mpf(10) ** (-30) * (abs(d1) + 1e10), (d1, d2)
        self._build_derivs()

    def _build_derivs(self):
        idx = {m: n for n, m in enumerate(MONO)}
        self.idx = idx

    def eval(self, p):
        """p: (...,3) array -> P(p)"""
        u = np.asarray(p, float) - self.origin
        x, y, z = u[..., 0], u[..., 1], u[..., 2]
        out = np.zeros(u.shape[:-1])
        for c, (i, j, k) in zip(self.coef, MONO):
            out = out + c * x ** i * y ** j * z ** k
        return out

    def grad(self, p):
        u = np.asarray(p, float) - self.origin
        x, y, z = u[..., 0], u[..., 1], u[..., 2]
        g = np.zeros(u.shape)
        for c, (i, j, k) in zip(self.coef, MONO):
            if i:
                g[..., 0] += c * i * x ** (i - 1) * y ** j * z ** k
            if j:
                g[..., 1] += c * j * x ** i * y ** (j - 1) * z ** k
            if k:
                g[..., 2] += c * k * x ** i * y ** j * z ** (k - 1)
        return g

    def hess(self, p):
        u = np.asarray(p, float) - self.origin
        x, y, z = u[..., 0], u[..., 1], u[..., 2]
        H = np.zeros(u.shape + (3,))
        for c, e in zip(self.coef, MONO):
            for r in range(3):
                for s in range(3):
                    ee = list(e)
                    f = ee[r]
                    if f == 0:
                        continue
                    ee[r] -= 1
                    f2 = ee[s]
                    if f2 == 0:
                        continue
                    ee[s] -= 1
                    H[..., r, s] += c * f * f2 * x ** ee[0] * y ** ee[1] * z ** ee[2]
        return H

    def ray_coeffs(self, c, U):
        """For centre c and directions U (N,3): coefficients (N,4) [t^0..t^3] of P(c + t u)."""
        P0 = self.eval(c)
        g = self.grad(c)
        H = self.hess(c)
        c1 = U @ g
        c2 = 0.5 * np.einsum("ni,ij,nj->n", U, H, U)
        # cubic homogeneous part
        x, y, z = U[:, 0], U[:, 1], U[:, 2]
        c3 = np.zeros(len(U))
        for cc, (i, j, k) in zip(self.coef, MONO):
            if i + j + k == 3:
                c3 += cc * x ** i * y ** j * z ** k
        return np.stack([np.full(len(U), P0), c1, c2, c3], axis=1)


def smallest_pos_root_cubic(C, tmax=np.inf):
    """C: (N,4) coefficients t^0..t^3.  Returns smallest positive real root (inf if none)."""
    N = len(C)
    out = np.full(N, np.inf)
    a3 = C[:, 3]
    scale = np.max(np.abs(C), axis=1)
    ok = np.abs(a3) > 1e-14 * scale
    # companion matrices
    M = np.zeros((N, 3, 3))
    M[:, 1, 0] = 1.0
    M[:, 2, 1] = 1.0
    a3s = np.where(ok, a3, 1.0)
    M[:, 0, 2] = -C[:, 0] / a3s
    M[:, 1, 2] = -C[:, 1] / a3s
    M[:, 2, 2] = -C[:, 2] / a3s
    ev = np.linalg.eigvals(M)
    re, im = ev.real, ev.imag
    real = np.abs(im) <= 1e-7 * (1 + np.abs(re))
    cand = np.where(real & (re > 0), re, np.inf)
    r = cand.min(axis=1)
    out[ok] = r[ok]
    # degenerate (quadratic) rows
    for n in np.nonzero(~ok)[0]:
        rr = np.roots(C[n, ::-1][np.argmax(np.abs(C[n, ::-1]) > 0):])
        rr = rr[(np.abs(rr.imag) < 1e-7 * (1 + np.abs(rr.real))) & (rr.real > 0)].real
        out[n] = rr.min() if len(rr) else np.inf
    return out


def fib_sphere(n):
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    th = np.pi * (1 + 5 ** 0.5) * i
    return np.stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)], axis=1)
