"""workspace_volume.json: volume of W ∩ box for Table IV at identity.

At identity all shell centres have the same height c_z = 60.2, so the slice of W at height z is the
intersection of six planar annuli (centres (c_x, c_y), radii sqrt(rho^2 - (z - 60.2)^2)) with the box
square.  The slice area is computed exactly (up to rounding) by Green's theorem on the boundary arcs /
segments; the z integral is done by adaptive Gauss-Kronrod (scipy quad) and cross-checked with a
composite Gauss-Legendre rule and with a stratified Monte Carlo estimate in 3D."""
import json
import os
import warnings
import numpy as np
from scipy.integrate import quad
import gs_common as g

TWO_PI = 2 * np.pi


def circle_circle_angles(o1, r1, o2, r2):
    d = np.hypot(o2[0] - o1[0], o2[1] - o1[1])
    if d == 0 or d > r1 + r2 or d < abs(r1 - r2):
        return []
    a = (r1 * r1 - r2 * r2 + d * d) / (2 * d)
    h2 = r1 * r1 - a * a
    base = np.arctan2(o2[1] - o1[1], o2[0] - o1[0])
    da = np.arccos(np.clip(a / r1, -1, 1))
    return [base - da, base + da]


def circle_line_angles(o, r, axis, val):
    # line coordinate[axis] = val
    t = (val - o[axis]) / r
    if abs(t) > 1:
        return []
    if axis == 0:  # x = val: cos(th) = t
        a = np.arccos(t)
        return [a, -a]
    a = np.arcsin(t)  # y = val: sin(th) = t
    return [a, np.pi - a]


def slice_area(circles, box):
    """circles: list of (ox, oy, R, s) with s=+1 for 'inside disk', -1 for 'outside disk'.
    box = (x0, x1, y0, y1).  Area of the intersection of all constraints."""
    x0, x1, y0, y1 = box

    def inside(px, py, skip_circle=None, skip_edge=None, tol=0.0):
        if skip_edge != 0 and px < x0:
            return False
        if skip_edge != 1 and px > x1:
            return False
        if skip_edge != 2 and py < y0:
            return False
        if skip_edge != 3 and py > y1:
            return False
        for k, (ox, oy, R, s) in enumerate(circles):
            if k == skip_circle:
                continue
            d2 = (px - ox) ** 2 + (py - oy) ** 2
            if s > 0 and d2 > R * R:
                return False
            if s < 0 and d2 < R * R:
                return False
        return True

    area = 0.0
    for k, (ox, oy, R, s) in enumerate(circles):
        angs = []
        for j, (ox2, oy2, R2, s2) in enumerate(circles):
            if j != k:
                angs += circle_circle_angles((ox, oy), R, (ox2, oy2), R2)
        for axis, val in ((0, x0), (0, x1), (1, y0), (1, y1)):
            angs += circle_line_angles((ox, oy), R, axis, val)
        angs = np.sort(np.mod(np.array(angs, float), TWO_PI)) if angs else np.array([0.0])
        angs = np.append(angs, angs[0] + TWO_PI)
        for t1, t2 in zip(angs[:-1], angs[1:]):
            if t2 - t1 <= 0:
                continue
            tm = 0.5 * (t1 + t2)
            if inside(ox + R * np.cos(tm), oy + R * np.sin(tm), skip_circle=k):
                contrib = 0.5 * (R * R * (t2 - t1) + R * ox * (np.sin(t2) - np.sin(t1))
                                 - R * oy * (np.cos(t2) - np.cos(t1)))
                area += s * contrib
    # box edges, counter-clockwise
    edges = [((x0, y0), (x1, y0), 2), ((x1, y0), (x1, y1), 1), ((x1, y1), (x0, y1), 3), ((x0, y1), (x0, y0), 0)]
    for (pa, pb, eid) in edges:
        ts = [0.0, 1.0]
        for (ox, oy, R, s) in circles:
            # |pa + t (pb-pa) - o|^2 = R^2
            dx, dy = pb[0] - pa[0], pb[1] - pa[1]
            fx, fy = pa[0] - ox, pa[1] - oy
            A = dx * dx + dy * dy
            B = 2 * (fx * dx + fy * dy)
            C = fx * fx + fy * fy - R * R
            disc = B * B - 4 * A * C
            if disc > 0:
                sq = np.sqrt(disc)
                for t in ((-B - sq) / (2 * A), (-B + sq) / (2 * A)):
                    if 0 < t < 1:
                        ts.append(t)
        ts = sorted(ts)
        for t1, t2 in zip(ts[:-1], ts[1:]):
            tm = 0.5 * (t1 + t2)
            px, py = pa[0] + tm * (pb[0] - pa[0]), pa[1] + tm * (pb[1] - pa[1])
            if inside(px, py, skip_edge=eid):
                qa = (pa[0] + t1 * (pb[0] - pa[0]), pa[1] + t1 * (pb[1] - pa[1]))
                qb = (pa[0] + t2 * (pb[0] - pa[0]), pa[1] + t2 * (pb[1] - pa[1]))
                area += 0.5 * (qa[0] * qb[1] - qb[0] * qa[1])
    return area


def make_area_fn(rob, box):
    c = g.shell_centres(rob, np.eye(3))
    assert np.all(c[:, 2] == c[0, 2])
    cz = c[0, 2]

    def A(z):
        dz2 = (z - cz) ** 2
        circles = []
        for i in range(6):
            R2 = rob.rmax[i] ** 2 - dz2
            if R2 <= 0:
                return 0.0
            circles.append((c[i, 0], c[i, 1], np.sqrt(R2), +1))
            r2 = rob.rmin[i] ** 2 - dz2
            if r2 > 0:
                circles.append((c[i, 0], c[i, 1], np.sqrt(r2), -1))
        return slice_area(circles, box[:4])

    return A


def mc_volume(rob, box, n_per_cell=64, cells=(40, 40, 40), seed=7):
    """stratified Monte Carlo (one jittered batch per cell) -> value, standard error"""
    rng = np.random.default_rng(seed)
    c = g.shell_centres(rob, np.eye(3))
    x0, x1, y0, y1, z0, z1 = box
    nx, ny, nz = cells
    hx, hy, hz = (x1 - x0) / nx, (y1 - y0) / ny, (z1 - z0) / nz
    fr = np.zeros((nx, ny, nz))
    for iz in range(nz):
        ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
        u = rng.random((nx, ny, n_per_cell, 3))
        px = x0 + (ix[..., None] + u[..., 0]) * hx
        py = y0 + (iy[..., None] + u[..., 1]) * hy
        pz = z0 + (iz + u[..., 2]) * hz
        ok = np.ones(px.shape, bool)
        for i in range(6):
            d2 = (px - c[i, 0]) ** 2 + (py - c[i, 1]) ** 2 + (pz - c[i, 2]) ** 2
            ok &= (d2 >= rob.rmin[i] ** 2) & (d2 <= rob.rmax[i] ** 2)
        fr[:, :, iz] = ok.mean(axis=2)
    cellv = hx * hy * hz
    vol = fr.sum() * cellv
    var = (fr * (1 - fr) / (n_per_cell - 1)).sum() * cellv ** 2
    return vol, np.sqrt(var)


def main():
    warnings.simplefilter("ignore")
    rob = g.table4()
    boxes = [[-150.0, 150.0, -150.0, 150.0, 400.0, 560.0], [-250.0, 250.0, -250.0, 250.0, 400.0, 600.0]]
    results = []
    for box in boxes:
        A = make_area_fn(rob, box)
        z0, z1 = box[4], min(box[5], 60.2 + 504.5)
        v1, e1 = quad(A, z0, z1, limit=2000, epsabs=1e-4, epsrel=1e-10)
        # composite Gauss-Legendre cross-check
        xg, wg = np.polynomial.legendre.leggauss(8)
        edges = np.linspace(z0, z1, 801)
        v2 = 0.0
        for a, b in zip(edges[:-1], edges[1:]):
            zz = 0.5 * (a + b) + 0.5 * (b - a) * xg
            v2 += 0.5 * (b - a) * sum(w * A(q) for w, q in zip(wg, zz))
        vmc, emc = mc_volume(rob, box)
        # brute-force check of a few slice areas on a fine 2D grid
        cc = g.shell_centres(rob, np.eye(3))
        slice_checks = []
        for zq in (z0 + 0.37 * (z1 - z0), z0 + 0.71 * (z1 - z0), z0 + 0.93 * (z1 - z0)):
            n = 3000
            xs = box[0] + (np.arange(n) + 0.5) * (box[1] - box[0]) / n
            ys = box[2] + (np.arange(n) + 0.5) * (box[3] - box[2]) / n
            X, Y = np.meshgrid(xs, ys, indexing="ij")
            ok = np.ones(X.shape, bool)
            for i in range(6):
                d2 = (X - cc[i, 0]) ** 2 + (Y - cc[i, 1]) ** 2 + (zq - cc[i, 2]) ** 2
                ok &= (d2 >= rob.rmin[i] ** 2) & (d2 <= rob.rmax[i] ** 2)
            agrid = ok.sum() * (box[1] - box[0]) * (box[3] - box[2]) / n ** 2
            slice_checks.append({"z": zq, "area_green": A(zq), "area_grid_3000x3000": float(agrid)})
        err = max(e1, abs(v1 - v2), 1e-9 * abs(v1)) * 10
        res = {"robot": "table4", "euler": [0.0, 0.0, 0.0], "box": box, "value": v1, "abs_err": err,
               "quad_err_estimate": e1, "gauss_legendre_800x8": v2,
               "monte_carlo_stratified": {"value": vmc, "std_err": emc, "samples": 40 ** 3 * 64},
               "slice_checks": slice_checks}
        print(json.dumps(res, indent=1))
        assert abs(vmc - v1) < 5 * emc + 1e-3 * v1
        results.append(res)
    out = {"units": "mm^3",
           "method": "z-integral (adaptive Gauss-Kronrod) of exact slice areas (Green's theorem on circular "
                     "arcs of the six annuli clipped by the box square); cross-checked by composite "
                     "Gauss-Legendre and stratified Monte Carlo",
           "cases": results}
    with open(os.path.join(g.DATA, "workspace_volume.json"), "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
