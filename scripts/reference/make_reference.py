#!/usr/bin/env python3
"""Regenerate the reference data in data/reference/ (independent Python implementation).

usage:  python3 scripts/reference/make_reference.py [all | axis | det | volume | msfs [ids] | scan | fig2]
requires: numpy, scipy, sympy, mpmath  (pip install -r scripts/reference/requirements.txt)"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def main(argv):
    what = argv[0] if argv else "all"
    rest = argv[1:]
    os.makedirs(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data", "reference"), exist_ok=True)
    jobs = {
        "axis": lambda: __import__("ref_axis").main(),
        "det": lambda: __import__("ref_det").main(),
        "volume": lambda: __import__("ref_volume").main(),
        "fig2": lambda: __import__("ref_fig2").main(),
        "scan": lambda: __import__("ref_msfs_scan").main(),
        "msfs": lambda: __import__("ref_msfs").main(rest or None),
    }
    order = ["axis", "det", "volume", "fig2", "msfs"] if what == "all" else [what]
    for k in order:
        t = time.time()
        print("=== %s" % k, flush=True)
        jobs[k]()
        print("=== %s done in %.0f s" % (k, time.time() - t), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
