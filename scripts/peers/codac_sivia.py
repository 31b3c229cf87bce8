"""Codac 2.1.2 `sivia` on the Table IV workspace at identity: the peer of gough's benchmark.

W = { p : rho_min^2 <= |p + b_i - a_i|^2 <= rho_max^2, i = 1..6 } (Q = I), paved over a box with
Codac's `sivia(x0, f, y, eps)`. Prints one JSON line: seconds (the sivia call only), boundary and
inner box counts, their volumes, and the process's peak resident memory (MB).

    python scripts/peers/codac_sivia.py --eps 2 --box=-150:150,-150:150,400:560

Run by `cargo bench -p gough-cli --bench gough_bench -- --with-codac` (which creates a venv with
codac==2.1.2 under target/ when needed).
"""
import argparse
import json
import os
import resource
import time
import tomllib

import codac

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOT = os.path.join(HERE, "..", "..", "robots", "table4.toml")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--eps", type=float, default=2.0)
    ap.add_argument("--box", default="-150:150,-150:150,400:560")
    a = ap.parse_args()
    with open(ROBOT, "rb") as f:
        legs = tomllib.load(f)["legs"]
    x = codac.VectorVar(3)
    def sq(leg, k):
        return codac.sqr(x[k] + (leg["platform"][k] - leg["base"][k]))

    comps = [sq(leg, 0) + sq(leg, 1) + sq(leg, 2) for leg in legs]
    f = codac.AnalyticFunction([x], codac.vec(*comps))
    y = codac.IntervalVector(
        [codac.Interval(leg["stroke"][0] ** 2, leg["stroke"][1] ** 2) for leg in legs]
    )
    box = [[float(v) for v in r.split(":")] for r in a.box.split(",")]
    x0 = codac.IntervalVector(box)
    t = time.perf_counter()
    p = codac.sivia(x0, f, y, a.eps)
    seconds = time.perf_counter() - t
    bound = p.boxes(codac.PavingInOut.bound)
    inner = p.boxes(codac.PavingInOut.inner)

    def vol(bs):
        return sum(b[0].diam() * b[1].diam() * b[2].diam() for b in bs)

    print(json.dumps({
        "peer": f"codac {codac.__version__} sivia",
        "eps": a.eps,
        "box": a.box,
        "seconds": seconds,
        "boundary": len(bound),
        "inner": len(inner),
        "volume": [vol(inner), vol(inner) + vol(bound)],
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }))


if __name__ == "__main__":
    main()
