#!/usr/bin/env python3
"""Discrete-event simulation of the distributed paving on N ranks, replaying a recorded run.

Input: the per-slice trace of a distributed run (`GOUGH_MPI_TRACE=FILE mpirun -n 2 gough
workspace ...`): one line per slice with its chunk, boxes, compute time on the rank that ran
it, message sizes, and when it was handed out. From it the simulation takes, per chunk, the
slices' compute costs and sizes, and the lead's serial time between chunks (merging the
outcomes in order, the sink, the work list). It replays them for N = 1 ... 1024 ranks under
two schemes:

- `dynamic`: the implemented one. The lead tops each worker up to a guided depth of slices
  (`unsent / (2 ranks)`, 2 ... 32; 1 when fewer slices than ranks are left) after each
  result, at the start in rounds of one per worker (self-scheduling); it separates a slice
  itself whenever no result is waiting; the chunk ends when every slice is back.
- `static`: each rank gets one contiguous share of the chunk's slices (one message each way).

The chunks follow each other as in the paver: one chunk goes ahead of the merge, which runs
on the lead beside it (between the lead's probes, before its own slices). The lead's merge of each chunk is the traced one (the column
`merge_seconds`), or `--merge-per-box S` per box (`--one-thread SECONDS` derives it as
(one-thread time − compute) / boxes). Chunk k is merged once it is separated and chunk k − 1
is merged; chunk k goes out once chunk k − 1 has been taken for its merge; with `--lead-cores 1` the merge also takes the
lead's core from its own slices (the 2-core machine: the lead's process is bound to one
core). A trace without merge times and without those options is replayed with the lead's
traced time between chunks (the merge that the separation did not hide), which is optimistic
beyond the traced rank count.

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
    out, gaps, links, merges = [], [], [], []
    start, done = {}, {}
    for k in order:
        # The lead's time to merge the chunk (traces since the column exists; empty for a
        # chunk never merged).
        m = chunks[k][0].get("merge_seconds")
        merges.append(float(m) if m not in (None, "") else None)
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
    for a, b in zip(order, order[1:]):
        gaps.append(max(0.0, start[b] - done[a]))
    gaps.append(0.0)
    if any(m is None for m in merges):
        merges = None
    return out, gaps, links, merges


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


def chunk_dynamic(items, n, lat, bw, in_flight, lead_busy=0.0):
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

    held = [0] * n

    def depth():
        if m - nxt < n:
            return 1
        return min(max((m - nxt) // (2 * n), 2), in_flight)

    def fill(w, t, cap):
        # Encoding and posting each send (measured on the lead).
        nonlocal nxt
        while nxt < m and held[w] < min(cap, depth()):
            t += items[nxt]["encode"]
            send(w, nxt, t)
            held[w] += 1
            nxt += 1
        return t

    # At the start in rounds of one slice per worker, then up to the depth after each result.
    for cap in range(1, in_flight + 1):
        for w in range(1, n):
            t_lead = fill(w, t_lead, cap)
    # The lead's core is taken by the merge of earlier chunks for `lead_busy` seconds.
    t_lead += lead_busy
    outstanding = len(events)
    while outstanding or nxt < m:
        if outstanding and (events[0][0] <= t_lead or nxt >= m):
            back, w, i = heapq.heappop(events)
            # Receiving and decoding a result (measured on the lead).
            t_lead = max(t_lead, back) + items[i]["decode"]
            outstanding -= 1
            held[w] -= 1
            before = nxt
            t_lead = fill(w, t_lead, in_flight)
            outstanding += nxt - before
        else:
            t_lead += items[nxt]["cost"]
            nxt += 1
    return t_lead


def chunk_static(items, n, lat, bw, lead_busy=0.0):
    if n == 1:
        return sum(it["cost"] for it in items)
    m = len(items)
    share = [items[r * m // n:(r + 1) * m // n] for r in range(n)]
    t_lead = lead_busy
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


AHEAD = 1


def simulate(chunks, gaps, n, scheme, lat, bw, in_flight, merge_per_box=None, lead_cores=2,
             traced_merges=None):
    def run(items, busy):
        if scheme == "dynamic":
            return chunk_dynamic(items, n, lat, bw, in_flight, busy)
        return chunk_static(items, n, lat, bw, busy)

    if merge_per_box is not None:
        merges = [merge_per_box * sum(it["boxes"] for it in items) for items in chunks]
    elif traced_merges is not None:
        merges = traced_merges
    else:
        # The traced time between chunks, as it was.
        return sum(run(items, 0.0) + gap for items, gap in zip(chunks, gaps))
    if n == 1:
        # One process, one thread: no lookahead, each merge follows its chunk.
        return sum(run(items, 0.0) for items in chunks) + sum(merges)
    sep_done, merge_start, merge_done = 0.0, [], 0.0
    for k, items in enumerate(chunks):
        start = sep_done
        if k >= AHEAD:
            start = max(start, merge_start[k - AHEAD])
        # The merge that runs beside this chunk takes the lead's core when it has one.
        busy = merges[k - 1] if (lead_cores <= 1 and k >= 1) else 0.0
        sep_done = start + run(items, busy)
        merge_start.append(max(sep_done, merge_done))
        merge_done = merge_start[-1] + merges[k]
    return merge_done


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("trace")
    ap.add_argument("--measured", type=float, help="wall time of the traced run (s)")
    ap.add_argument("--traced-ranks", type=int, default=2)
    ap.add_argument("--ranks", default="1,2,4,8,16,32,64,128,256,512,1024")
    ap.add_argument("--in-flight", type=int, default=32,
                    help="most slices a worker holds (the guided depth's cap)")
    ap.add_argument("--merge-per-box", type=float,
                    help="the lead's merge per separated box (s); default: the traced gaps")
    ap.add_argument("--one-thread", type=float,
                    help="elapsed_s of a one-thread run of the same paving: gives --merge-per-box")
    ap.add_argument("--lead-cores", type=int, default=2,
                    help="1: the lead's merge shares the core of its own slices")
    ap.add_argument("--latency", type=float, help="one-way latency (s); default: fitted")
    ap.add_argument("--bandwidth", type=float, help="bytes/s; default: fitted")
    ap.add_argument("--json")
    ap.add_argument("--plot")
    a = ap.parse_args()
    chunks, gaps, links, traced_merges = load(a.trace)
    lat, bw = fit_link(links)
    if a.latency is not None:
        lat = a.latency
    if a.bandwidth is not None:
        bw = a.bandwidth
    ranks = [int(v) for v in a.ranks.split(",")]
    compute = sum(it["cost"] for c in chunks for it in c)
    boxes = sum(it["boxes"] for c in chunks for it in c)
    mpb = a.merge_per_box
    if mpb is None and a.one_thread is not None:
        mpb = max(a.one_thread - compute, 0.0) / boxes
    if mpb is not None:
        serial = mpb * boxes
    elif traced_merges is not None:
        serial = sum(traced_merges)
    else:
        serial = sum(gaps)

    def sim(n, scheme):
        return simulate(chunks, gaps, n, scheme, lat, bw, a.in_flight, mpb, a.lead_cores,
                        traced_merges)

    t1 = sim(1, "dynamic")
    res = {
        "trace": a.trace,
        "chunks": len(chunks),
        "slices": sum(len(c) for c in chunks),
        "compute_s": compute,
        "lead_serial_s": serial,
        "merge_per_box_s": mpb,
        "lead_cores": a.lead_cores,
        "latency_s": lat,
        "bandwidth_bytes_per_s": bw,
        "amdahl_bound": (compute + serial) / serial if serial > 0 else None,
        "rows": [],
    }
    print(f"{res['chunks']} chunks, {res['slices']} slices, {boxes} boxes; compute "
          f"{compute:.3f} s, lead serial {serial:.3f} s"
          + (f" ({mpb * 1e9:.0f} ns per box)" if mpb is not None
             else f" (traced merges, {serial / boxes * 1e9:.0f} ns per box)"
             if traced_merges is not None else " (traced gaps)")
          + f"; link: latency {lat * 1e6:.1f} us, "
          f"bandwidth {bw / 1e9:.2f} GB/s")
    print(f"{'ranks':>6} {'dynamic s':>10} {'speedup':>8} {'static s':>10} {'speedup':>8}")
    for n in ranks:
        td = sim(n, "dynamic")
        ts = sim(n, "static")
        res["rows"].append({"ranks": n, "dynamic_s": td, "static_s": ts,
                            "dynamic_speedup": t1 / td, "static_speedup": t1 / ts})
        print(f"{n:>6} {td:>10.4f} {t1 / td:>8.2f} {ts:>10.4f} {t1 / ts:>8.2f}")
    if a.measured:
        pred = sim(a.traced_ranks, "dynamic")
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
