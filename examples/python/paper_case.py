"""The paper's MSFS case from Python: Table IV robot, identity orientation, centres in
z ∈ [510, 530] over the default region's x, y range, with the certified method and the paper's
Alg. A + B + C; then a workspace slice at z = 520 drawn with matplotlib.

Run (after `pip install ./python matplotlib` at the repository root):

    python examples/python/paper_case.py [--eps 4] [--png paper_case_slice.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")

import gough  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--eps", type=float, default=4.0, help="Alg. A stop width of the paper's method (mm)")
    ap.add_argument("--png", default="paper_case_slice.png", help="output picture")
    a = ap.parse_args()

    robot, q = gough.Robot.table4(), gough.Orientation.identity()
    x, y, _ = gough.default_region(robot, q)
    region = [x, y, (510.0, 530.0)]
    print(f"{robot.name} robot, {q.label} orientation, centre region {region} mm\n")

    cert = gough.msfs(robot, q, region=region, tol=1e-6)
    paper = gough.msfs(robot, q, region=region, method="paper", eps=a.eps)

    def fmt(c):
        return "(" + ", ".join(f"{v:.4f}" for v in c) + ")"

    print(f"{'method':<26} {'radius [mm]':<28} {'centre [mm]':<32} {'time [s]':>8}")
    lo, hi = cert.radius
    print(f"{'certified (tol 1e-6)':<26} {f'[{lo:.7f}, {hi:.7f}]':<28} {fmt(cert.center):<32} {cert.elapsed_s:>8.3f}")
    print(f"{f'paper Alg. A+B+C (eps {a.eps:g})':<26} {f'{paper.radius[0]:.4f}':<28} {fmt(paper.center):<32} {paper.elapsed_s:>8.3f}")
    print(f"\ncertified active constraints: {', '.join(cert.active)}")
    print(f"paper's centre proved in the workspace: {paper.center_in_workspace}")

    ws = gough.workspace(robot, q, eps=2.0)
    lo_v, hi_v = ws.volume
    print(f"\nworkspace paving (default region, eps 2): {ws.counts}, volume in [{lo_v:.6e}, {hi_v:.6e}] mm^3")
    ax = ws.plot_slice(z=520)
    (cx, cy, cz), r = cert.center, cert.radius[0]
    if abs(cz - 520) < r:
        # The certified ball's trace on the plane z = 520.
        rr = (r * r - (cz - 520) ** 2) ** 0.5
        ax.add_patch(matplotlib.patches.Circle((cx, cy), rr, fill=False, color="#1565c0", lw=1.5))
    ax.figure.savefig(a.png, dpi=150, bbox_inches="tight")
    print(f"slice z = 520 written to {a.png}")


if __name__ == "__main__":
    main()
