#!/usr/bin/env python3
"""Sec. 5 of the paper: twenty random region assignments, and how much the redistribution varies.

The paper ran its redistribution test with twenty different region assignments and saw
variations in redistribution time under 20 %, not repeatable, put down to other users' traffic on
the Delta. This driver runs deltacast's redistribution-only mode (the Sec. 5 test program) with
--assign random and twenty seeds for each rank count, and reports per seed the bytes sent, the
messages, the routed Delta prediction and its terms, and this machine's wall time; then the
spread over the seeds ((max - min) / mean) of each.

Usage: scripts/sec5_assignments.py [--quick] [--ranks 8,27,64] [--image 256] [--seeds 20]
                                   [--wire unorm8] [--deltacast PATH] [--out results]
"""

import argparse
import csv
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402

# What is compared over the seeds: column name, label, scale for the table.
FIGURES = [
    ("bytes_sent", "MB sent", 1e-6),
    ("messages", "messages", 1.0),
    ("routed_ms", "ms routed", 1.0),
    ("link_ms", "ms link", 1.0),
    ("node_channel_ms", "ms node", 1.0),
    ("software_ms", "ms software", 1.0),
    ("formula_ms", "ms formula", 1.0),
    ("measured_ms", "ms measured here", 1.0),
]


def spread(values):
    """(min, mean, max, (max - min) / mean) of a list of numbers."""
    lo, hi, mean = min(values), max(values), statistics.fmean(values)
    return lo, mean, hi, (hi - lo) / mean if mean > 0 else 0.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="8 and 27 ranks only (a few minutes)")
    ap.add_argument("--ranks", default=None, help="comma-separated rank counts (default 8,27,64)")
    ap.add_argument("--image", type=int, default=256)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--wire", default="unorm8", choices=["float32", "half", "unorm8"])
    ap.add_argument("--deltacast", type=Path, default=dr.default_binary())
    ap.add_argument("--out", type=Path, default=None,
                    help="folder for the table, CSV and plot (results/; results/quick/ with --quick)")
    args = ap.parse_args()
    args.out = dr.results_folder(args.out, args.quick)
    if args.seeds < 2:
        ap.error("--seeds: give at least 2 seeds to compare")

    ranks = [int(r) for r in (args.ranks or ("8,27" if args.quick else "8,27,64")).split(",")]
    args.out.mkdir(parents=True, exist_ok=True)
    orbit = 90.0 / args.frames
    rows = []
    region_px = {}
    for n in ranks:
        for seed in range(1, args.seeds + 1):
            report = dr.run_deltacast(args.deltacast, n, [
                "--redistribution-only", "--volume", "gaussian:192", "--image",
                f"{args.image}x{args.image}", "--frames", str(args.frames), "--orbit", str(orbit),
                "--assign", "random", "--seed", str(seed), "--wire", args.wire])
            frames = report["frames"]
            red = [f["delta_redistribution"] for f in frames]
            region_px[n] = (report["region_px"], report["regions_per_rank"], report["mesh"])
            rows.append({
                "ranks": n, "seed": seed,
                "bytes_sent": dr.mean(f["bytes_sent"] for f in frames),
                "messages": dr.mean(f["messages_sent"] for f in frames),
                "routed_ms": 1e3 * dr.mean(r["routed_s"] for r in red),
                "link_ms": 1e3 * dr.mean(r["link_s"] for r in red),
                "node_channel_ms": 1e3 * dr.mean(r["node_channel_s"] for r in red),
                "software_ms": 1e3 * dr.mean(r["software_s"] for r in red),
                "formula_ms": 1e3 * dr.mean(r["formula_s"] for r in red),
                "measured_ms": 1e3 * dr.mean(f["phases"]["redistribute"]["wall_s"]["max"] for f in frames),
            })
            print(f"{n} ranks, seed {seed}: routed {rows[-1]['routed_ms']:.2f} ms", file=sys.stderr)

    stem = args.out / "sec5_assignments"
    with open(f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    cores = os.cpu_count() or 1
    header = [
        f"machine: {dr.machine_line()}",
        f"command: mpirun -np N deltacast --redistribution-only --volume gaussian:192 --image "
        f"{args.image}x{args.image} --frames {args.frames} --orbit {orbit:g} --assign random --seed S "
        f"--wire {args.wire}, S = 1..{args.seeds}; regions --region auto",
        "each figure is the mean over the run's frames; 'spread' = (max - min) / mean over the seeds",
        "routed, link, node, software, formula: the virtual Delta's prediction and its terms "
        "(docs/ARCHITECTURE.md); measured here: wall clock of the slowest rank's exchange"
        + (f" (oversubscribed: up to {max(ranks)} ranks on {cores} cores, so its spread is this "
           "machine's scheduling, not a mesh's)" if max(ranks) > cores else ""),
        "per-seed figures: sec5_assignments.csv",
    ]
    cols = ["ranks", "mesh", "region px", "regions/rank"] + [
        label + " min / mean / max (spread)" for _, label, _ in FIGURES]
    table = []
    notes = []
    for n in ranks:
        sub = [r for r in rows if r["ranks"] == n]
        px, per_rank, mesh = region_px[n]
        cells = [n, mesh, px, f"{per_rank:.1f}"]
        for key, _, scale in FIGURES:
            lo, mean, hi, s = spread([r[key] for r in sub])
            digits = 0 if key == "messages" else (3 if key == "bytes_sent" else 2)
            cells.append(f"{lo * scale:.{digits}f} / {mean * scale:.{digits}f} / {hi * scale:.{digits}f} "
                         f"({100 * s:.1f} %)")
        table.append(cells)
        routed = spread([r["routed_ms"] for r in sub])[3]
        notes.append(f"- {n} ranks: the routed Delta time varies by {100 * routed:.1f} % over "
                     f"{len(sub)} random assignments ({'under' if routed < 0.2 else 'not under'} "
                     f"the paper's 20 %)")
    notes.append("- The paper (Sec. 5) saw variations under 20 % that did not repeat and put them "
                 "down to other users' traffic; the routed model has no other users, so its spread "
                 "is the assignment's alone.")
    dr.write_markdown(Path(f"{stem}.md"), f"Sec. 5: {args.seeds} random region assignments", header, cols,
                      table, notes)
    print(f"wrote {stem}.csv, {stem}.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
