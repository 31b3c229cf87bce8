"""The MPI scaling simulator (scripts/sim/simulate.py) on synthetic traces whose answers are
known by hand."""

import csv
import json
import pathlib
import subprocess
import sys

SIM = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "sim" / "simulate.py"
COLUMNS = ["chunk", "slice", "rank", "boxes", "seconds", "bytes_sent", "bytes_received",
           "compute_seconds", "t_sent", "encode_seconds", "decode_seconds"]


def trace(path, chunks, slices, cost, merge=None):
    """`chunks` chunks of `slices` slices of 16 boxes, each costing `cost` seconds, no
    message costs, one chunk right after the other; with `merge`, each chunk's traced merge
    time (the column of newer traces)."""
    t = 0.0
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS + (["merge_seconds"] if merge is not None else []))
        for c in range(chunks):
            for s in range(slices):
                row = [c, s, s % 2, 16, cost, 0, 0, cost, t, 0.0, 0.0]
                w.writerow(row + ([merge] if merge is not None else []))
            t += slices * cost / 2


def run(tmp_path, *args):
    out = tmp_path / "sim.json"
    subprocess.run([sys.executable, str(SIM), *map(str, args), "--json", str(out),
                    "--latency", "1e-9", "--bandwidth", "1e12"], check=True,
                   capture_output=True)
    return json.loads(out.read_text())


def test_even_slices_scale_with_the_ranks_until_the_slices_run_out(tmp_path):
    p = tmp_path / "t.csv"
    trace(p, chunks=4, slices=64, cost=1e-3)
    r = run(tmp_path, p, "--ranks", "1,2,4,64,128", "--merge-per-box", 0)
    rows = {x["ranks"]: x for x in r["rows"]}
    # One rank: every slice, one after the other.
    assert abs(rows[1]["dynamic_s"] - 4 * 64 * 1e-3) < 1e-9
    for n in (2, 4, 64):
        # The lead answers results between its own slices: a chunk's tail may cost a slice.
        assert 0.9 * n < rows[n]["dynamic_speedup"] <= n * (1 + 1e-6), rows[n]
        assert abs(rows[n]["static_speedup"] - n) < 1e-3 * n, rows[n]
    # 64 slices per chunk: more ranks than slices do not help.
    assert abs(rows[128]["dynamic_s"] - rows[64]["dynamic_s"]) < 1e-9


def test_the_merge_bounds_the_speedup(tmp_path):
    p = tmp_path / "t.csv"
    trace(p, chunks=8, slices=64, cost=1e-3)
    # Merge: 1 ms per 16 boxes, as much as the separation: one rank takes twice as long, and
    # with many ranks the merge alone (one chunk after the other) remains.
    merge = 1e-3 / 16
    r = run(tmp_path, p, "--ranks", "1,64", "--merge-per-box", merge)
    rows = {x["ranks"]: x for x in r["rows"]}
    total_merge = 8 * 64 * 16 * merge
    assert abs(rows[1]["dynamic_s"] - 2 * 8 * 64 * 1e-3) < 1e-9
    assert rows[64]["dynamic_s"] >= total_merge
    assert rows[64]["dynamic_s"] < total_merge * 1.2
    # On the lead's core, the merge also takes it from the lead's own slices.
    one_core = run(tmp_path, p, "--ranks", "2", "--merge-per-box", merge, "--lead-cores", 1)
    two = run(tmp_path, p, "--ranks", "2", "--merge-per-box", merge)
    assert one_core["rows"][0]["dynamic_s"] > two["rows"][0]["dynamic_s"]


def test_traced_merges_are_the_lead_s_serial_part(tmp_path):
    p = tmp_path / "t.csv"
    trace(p, chunks=8, slices=64, cost=1e-3, merge=0.064)
    r = run(tmp_path, p, "--ranks", "1,64")
    rows = {x["ranks"]: x for x in r["rows"]}
    # As the merge per box above, now from the trace: 64 ms per chunk.
    assert abs(r["lead_serial_s"] - 8 * 0.064) < 1e-9
    assert abs(rows[1]["dynamic_s"] - 2 * 8 * 64 * 1e-3) < 1e-9
    assert 8 * 0.064 <= rows[64]["dynamic_s"] < 8 * 0.064 * 1.2
