#!/usr/bin/env python3
"""Discrete-event simulation of the distributed paving on N ranks, replaying a recorded run.

Input: the per-slice trace of a distributed run (`GOUGH_MPI_TRACE=FILE mpirun -n 2 gough
workspace ...`): one line per slice with its chunk, boxes, compute time on the rank that ran
it, message sizes, and when it was handed out. From it the simulation takes, per chunk, the
slices' compute costs and sizes, and the lead's serial time between chunks (merging the
outcomes in order, the sink, the work list). It replays them for N = 1 ... 1024 ranks under
two schemes:

- `dynamic`: the implemented one. The lead hands each worker `in_flight` slices, then one per
  result (self-scheduling); it separates a slice itself whenever no result is waiting; the
  chunk ends when every slice is back; the lead then merges (serial) and starts the next chunk.
- `static`: each rank gets one contiguous share of the chunk's slices (one message each way).

Messages cost `latency + bytes / bandwidth` (a link model fitted to the trace: the shortest
round trips minus compute and decoding, against the bytes moved); the lead's time to encode
each slice and to receive and decode each result is the one measured. One rank is the
single-process run: compute and the lead's serial part, no messages. The prediction for the
traced number of ranks is checked against the measured wall time of that run (`--measured`,
the paver's `elapsed_s`).

Usage: simulate.py TRACE [--measured SECONDS] [--ranks 1,2,4,...] [--json OUT] [--plot PNG]
"""

import argparse
import csv
import heapq
import json
import sys
from collections import defaultdict


def load(path):
    """Per chunk: its slices (boxes, compute cost, bytes each way, the lead's encode and decode
    times) and the lead's serial time before the next chunk (merge, sink, work list), from a
    trace of a distributed run."""
    rows = list(csv.DictReader(open(path)))
    if not rows:
        sys.exit(f"{path}: empty trace")
    need = {"compute_seconds", "t_sent", "encode_seconds", "decode_seconds"}
    if not need <= set(rows[0]):
        sys.exit(f"{path}: a trace with the columns {sorted(need)} is needed")
    chunks = defaultdict(list)
    for r in rows:
        chunks[int(r["chunk"])].append(r)
    order = sorted(chunks)
    out, gaps, links = [], [], []
    start, done, enc = {}, {}, {}
    for k in order:
        items = []
        for r in sorted(chunks[k], key=lambda r: int(r["slice"])):
            it = {"boxes": int(r["boxes"]), "cost": float(r["compute_seconds"]),
                  "sent": int(r["bytes_sent"]), "recv": int(r["bytes_received"]),
                  "encode": float(r["encode_seconds"]), "decode": float(r["decode_seconds"])}
            items.append(it)
            if r["rank"] != "0":
                links.append((it["sent"] + it["recv"],
                              float(r["seconds"]) - it["cost"] - it["decode"]))
        out.append(items)
        start[k] = min(float(r["t_sent"]) for r in chunks[k])
        done[k] = max(float(r["t_sent"]) + float(r["seconds"]) for r in chunks[k])
        enc[k] = sum(it["encode"] for it in items)
    for a, b in zip(order, order[1:]):
        # The next chunk's slices are all encoded before the first is sent.
        gaps.append(max(0.0, start[b] - done[a] - enc[b]))
    gaps.append(0.0)
    return out, gaps, links


def fit_link(links):
    """Latency (s) and bandwidth (bytes/s) from (bytes, round trip − compute) pairs: the
    smallest overheads by size (lower envelope), fitted by least squares."""
    if not links:
        return 2e-6, 5e9
    links = sorted(links)
    n = len(links)
    # Lower envelope: in each of 10 size bins, the 10th percentile of the overhead.
    pts = []
    for i in range(10):
        b = links[i * n // 10:(i + 1) * n // 10]
        if b:
            o = sorted(x[1] for x in b)
            pts.append((sum(x[0] for x in b) / len(b), max(o[len(o) // 10], 0.0)))
    if len(pts) < 2 or max(p[0] for p in pts) == min(p[0] for p in pts):
        return max(pts[0][1] / 2, 1e-7), 5e9
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    slope = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    slope = max(slope, 1e-11)
    lat = max((my - slope * mx) / 2, 1e-7)  # one way
    return lat, 2.0 / slope  # each byte crosses once, in one of the two messages


def chunk_dynamic(items, n, lat, bw, in_flight):
    """Time from the chunk's start until every slice is back (the lead, rank 0, included)."""
    if n == 1:
        return sum(it["cost"] for it in items)
    m = len(items)
    t_lead = 0.0
    worker_free = [0.0] * n
    events = []  # (arrival time at the lead, worker, slice)
    nxt = 0

    def send(w, i, t):
        # The message travels, the worker runs it after what it holds, the result travels
        # back.
        arrive = t + lat + items[i]["sent"] / bw
        start = max(arrive, worker_free[w])
        worker_free[w] = start + items[i]["cost"]
        back = worker_free[w] + lat + items[i]["recv"] / bw
        heapq.heappush(events, (back, w, i))

    # The lead encodes every slice of the chunk first, then posts the sends (both measured,
    # charged at the start of the chunk).
    t_lead = sum(it["encode"] for it in items)
    for _ in range(in_flight):
        for w in range(1, n):
            if nxt < m:
                send(w, nxt, t_lead)
                nxt += 1
    outstanding = len(events)
    while outstanding or nxt < m:
        if outstanding and (events[0][0] <= t_lead or nxt >= m):
            back, w, i = heapq.heappop(events)
            # Receiving and decoding a result (measured on the lead).
            t_lead = max(t_lead, back) + items[i]["decode"]
            outstanding -= 1
            if nxt < m:
                send(w, nxt, t_lead)
                nxt += 1
                outstanding += 1
        else:
            t_lead += items[nxt]["cost"]
            nxt += 1
    return t_lead


def chunk_static(items, n, lat, bw):
    if n == 1:
        return sum(it["cost"] for it in items)
    m = len(items)
    share = [items[r * m // n:(r + 1) * m // n] for r in range(n)]
    t_lead = 0.0
    finish = []
    for r in range(1, n):
        t_lead += sum(it["encode"] for it in share[r])
        arrive = t_lead + lat + sum(it["sent"] for it in share[r]) / bw
        done = arrive + sum(it["cost"] for it in share[r])
        finish.append((done + lat + sum(it["recv"] for it in share[r]) / bw, share[r]))
    t = t_lead + sum(it["cost"] for it in share[0])
    for back, s in sorted(finish, key=lambda x: x[0]):
        t = max(t, back) + sum(it["decode"] for it in s)
    return t


def simulate(chunks, gaps, n, scheme, lat, bw, in_flight):
    total = 0.0
    for items, gap in zip(chunks, gaps):
        if scheme == "dynamic":
            total += chunk_dynamic(items, n, lat, bw, in_flight)
        else:
            total += chunk_static(items, n, lat, bw)
        total += gap
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("trace")
    ap.add_argument("--measured", type=float, help="wall time of the traced run (s)")
    ap.add_argument("--traced-ranks", type=int, default=2)
    ap.add_argument("--ranks", default="1,2,4,8,16,32,64,128,256,512,1024")
    ap.add_argument("--in-flight", type=int, default=2)
    ap.add_argument("--latency", type=float, help="one-way latency (s); default: fitted")
    ap.add_argument("--bandwidth", type=float, help="bytes/s; default: fitted")
    ap.add_argument("--json")
    ap.add_argument("--plot")
    a = ap.parse_args()
    chunks, gaps, links = load(a.trace)
    lat, bw = fit_link(links)
    if a.latency is not None:
        lat = a.latency
    if a.bandwidth is not None:
        bw = a.bandwidth
    ranks = [int(v) for v in a.ranks.split(",")]
    compute = sum(it["cost"] for c in chunks for it in c)
    serial = sum(gaps)
    t1 = simulate(chunks, gaps, 1, "dynamic", lat, bw, a.in_flight)
    res = {
        "trace": a.trace,
        "chunks": len(chunks),
        "slices": sum(len(c) for c in chunks),
        "compute_s": compute,
        "lead_serial_s": serial,
        "latency_s": lat,
        "bandwidth_bytes_per_s": bw,
        "amdahl_bound": (compute + serial) / serial if serial > 0 else None,
        "rows": [],
    }
    print(f"{res['chunks']} chunks, {res['slices']} slices; compute {compute:.3f} s, "
          f"lead serial {serial:.3f} s; link: latency {lat * 1e6:.1f} us, "
          f"bandwidth {bw / 1e9:.2f} GB/s")
    print(f"{'ranks':>6} {'dynamic s':>10} {'speedup':>8} {'static s':>10} {'speedup':>8}")
    for n in ranks:
        td = simulate(chunks, gaps, n, "dynamic", lat, bw, a.in_flight)
        ts = simulate(chunks, gaps, n, "static", lat, bw, a.in_flight)
        res["rows"].append({"ranks": n, "dynamic_s": td, "static_s": ts,
                            "dynamic_speedup": t1 / td, "static_speedup": t1 / ts})
        print(f"{n:>6} {td:>10.4f} {t1 / td:>8.2f} {ts:>10.4f} {t1 / ts:>8.2f}")
    if a.measured:
        pred = simulate(chunks, gaps, a.traced_ranks, "dynamic", lat, bw, a.in_flight)
        res["check"] = {"ranks": a.traced_ranks, "measured_s": a.measured, "predicted_s": pred,
                        "error": pred / a.measured - 1}
        print(f"check: {a.traced_ranks} ranks measured {a.measured:.3f} s, predicted "
              f"{pred:.3f} s ({100 * (pred / a.measured - 1):+.1f} %)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        xs = [r["ranks"] for r in res["rows"]]
        ax.plot(xs, [r["dynamic_speedup"] for r in res["rows"]], "o-", color="#0072B2",
                label="self-scheduled slices (implemented)")
        ax.plot(xs, [r["static_speedup"] for r in res["rows"]], "s--", color="#D55E00",
                label="static split")
        ax.plot(xs, xs, ":", color="#999999", label="linear")
        if res["amdahl_bound"]:
            ax.axhline(res["amdahl_bound"], color="#009E73", lw=1,
                       label=f"lead's serial part bound ({res['amdahl_bound']:.1f}\u00d7)")
        if a.measured:
            ax.plot([a.traced_ranks], [t1 / a.measured], "k*", ms=10, label="measured")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log", base=2)
        ax.set_xlabel("ranks")
        ax.set_ylabel("predicted speedup over one rank")
        ax.legend(fontsize=8)
        ax.grid(True, which="both", lw=0.3)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=150)


if __name__ == "__main__":
    main()
