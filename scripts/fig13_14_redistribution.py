#!/usr/bin/env python3
"""Figs. 13-14 of the paper: redistribution size and time against the number of nodes.

Runs deltacast's redistribution-only mode (the paper's Sec. 5 test program: bounding rectangles
exchanged by the random interleaved region assignment, no rendering or compositing) for several
rank counts and image sizes, and puts beside the measured bytes and times the model's eq. 8 size,
eqs. 9-10 times and the routed-link prediction of the virtual Delta mesh.

Usage: scripts/fig13_14_redistribution.py [--quick] [--deltacast PATH] [--out results]
"""

import argparse
import csv
import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402

BYTES_PER_PIXEL = {"float32": 16, "half": 8, "unorm8": 4}


def model_size_bytes(p: int, n: int, bytes_per_pixel: int) -> float:
    """Eq. 8: m = p n^(1/3) (1 - 1/n), in bytes."""
    return p * n ** (1.0 / 3.0) * (1.0 - 1.0 / n) * bytes_per_pixel


def model_time_s(p: int, n: int, bytes_per_pixel: int, c: float, dims: int) -> float:
    """Eqs. 9 (2D mesh) and 10 (3D mesh)."""
    exponent = 1.0 / 6.0 if dims == 2 else 1.0 / 3.0
    return p * bytes_per_pixel * (1.0 - 1.0 / n) / (1.2 * n ** exponent * c)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="ranks up to 64 only (a few minutes)")
    ap.add_argument("--deltacast", type=Path, default=dr.default_binary())
    ap.add_argument("--out", type=Path, default=dr.ROOT / "results")
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--images", default="128,256,512")
    ap.add_argument("--ranks", default=None, help="comma-separated rank counts")
    ap.add_argument("--wire", default="float32", choices=sorted(BYTES_PER_PIXEL),
                    help="pixel format on the wire (if the build supports --wire)")
    args = ap.parse_args()

    ranks = [int(r) for r in (args.ranks or ("8,27,64" if args.quick else "8,27,64,125,216")).split(",")]
    images = [int(s) for s in args.images.split(",")]
    bpp = BYTES_PER_PIXEL[args.wire]
    c = 25e6
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for size in images:
        for n in ranks:
            extra = ["--wire", args.wire] if args.wire != "float32" else []
            report = dr.run_deltacast(args.deltacast, n, [
                "--redistribution-only", "--volume", "gaussian:192", "--image", f"{size}x{size}",
                "--frames", str(args.frames), "--orbit", str(90.0 / args.frames)] + extra)
            frames = report["frames"]
            p = size * size
            rows.append({
                "image": size, "ranks": n, "mesh": report["mesh"],
                "bytes_measured": dr.mean(f["bytes_sent"] for f in frames),
                "bytes_eq8": model_size_bytes(p, n, bpp),
                "time_measured_ms": 1e3 * dr.mean(f["phases"]["redistribute"]["wall_s"]["max"] for f in frames),
                "time_eq9_ms": 1e3 * model_time_s(p, n, bpp, c, 2),
                "time_eq10_ms": 1e3 * model_time_s(p, n, bpp, c, 3),
                "time_formula_measured_m_ms": 1e3 * dr.mean(f["delta_redistribution"]["formula_s"] for f in frames),
                "time_routed_ms": 1e3 * dr.mean(f["delta_redistribution"]["routed_s"] for f in frames),
                "messages": dr.mean(f["messages_sent"] for f in frames),
            })
            print(f"image {size}^2, {n} ranks: {rows[-1]['bytes_measured'] / 1e6:.3f} MB, "
                  f"routed {rows[-1]['time_routed_ms']:.2f} ms", file=sys.stderr)

    stem = args.out / ("fig13_14_redistribution" + ("" if args.wire == "float32" else f"_{args.wire}"))
    with open(f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    cores = os.cpu_count() or 1
    header = [
        f"machine: {dr.machine_line()}",
        f"command: mpirun -np N deltacast --redistribution-only --volume gaussian:192 --image SxS "
        f"--frames {args.frames} --orbit {90.0 / args.frames:g}" + (f" --wire {args.wire}" if args.wire != "float32" else ""),
        f"pixels on the wire: {args.wire}, {bpp} bytes per pixel plus a 32-byte header per fragment",
        "bytes measured: counted by deltacast as sent (mean over frames); eq. 8: p n^(1/3) (1 - 1/n) x bytes per pixel",
        f"time measured: wall clock of the slowest rank's exchange on this machine"
        + (f" (oversubscribed: up to {max(ranks)} ranks on {cores} cores, so it says little about a real mesh)" if max(ranks) > cores else ""),
        "Delta times: c = 25 MB/s; eqs. 9/10 from the model's size, 'formula' = the model's denominator with the measured m, "
        "'routed' = busiest link / c + message overheads on the virtual near-square mesh (mesh_map)",
    ]
    cols = ["image", "ranks", "mesh", "MB measured", "MB eq. 8", "ms measured", "ms eq. 9 (2D)",
            "ms eq. 10 (3D)", "ms formula (measured m)", "ms routed", "messages"]
    table = [[r["image"], r["ranks"], r["mesh"], f"{r['bytes_measured'] / 1e6:.3f}", f"{r['bytes_eq8'] / 1e6:.3f}",
              f"{r['time_measured_ms']:.2f}", f"{r['time_eq9_ms']:.2f}", f"{r['time_eq10_ms']:.2f}",
              f"{r['time_formula_measured_m_ms']:.2f}", f"{r['time_routed_ms']:.2f}", f"{r['messages']:.0f}"]
             for r in rows]

    # The paper's finding: as n grows the size grows and the (model) time falls.
    notes = []
    for size in images:
        sub = [r for r in rows if r["image"] == size]
        grows = all(b["bytes_measured"] > a["bytes_measured"] for a, b in zip(sub, sub[1:]))
        falls = all(b["time_routed_ms"] < a["time_routed_ms"] for a, b in zip(sub, sub[1:]))
        notes.append(f"- {size}^2: measured size grows with n: {'yes' if grows else 'no'}; "
                     f"routed Delta time falls with n: {'yes' if falls else 'no'} "
                     f"(the paper: size grows, time falls, Figs. 13-14)")
    for r in rows:
        if r["ranks"] == 216 and r["image"] == 256:
            notes.append(f"- 6^3 = 216 nodes, 256^2 image ({args.wire}, {bpp} B/px): Delta routed "
                         f"{r['time_routed_ms']:.2f} ms, formula {r['time_formula_measured_m_ms']:.2f} ms, "
                         f"eq. 9 {r['time_eq9_ms']:.2f} ms; the paper measured under 10 ms on the Delta (Sec. 6.1)")
    dr.write_markdown(Path(f"{stem}.md"), "Figs. 13-14: redistribution size and time", header, cols, table, notes)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for size in images:
        sub = [r for r in rows if r["image"] == size]
        n = [r["ranks"] for r in sub]
        line, = ax1.plot(n, [r["bytes_measured"] / 1e6 for r in sub], "o-", label=f"{size}² measured")
        ax1.plot(n, [r["bytes_eq8"] / 1e6 for r in sub], "--", color=line.get_color(), label=f"{size}² eq. 8")
        line, = ax2.plot(n, [r["time_routed_ms"] for r in sub], "o-", label=f"{size}² routed mesh")
        ax2.plot(n, [r["time_eq9_ms"] for r in sub], "--", color=line.get_color(), label=f"{size}² eq. 9")
        ax2.plot(n, [r["time_measured_ms"] for r in sub], ":", marker="x", color=line.get_color(),
                 label=f"{size}² measured here")
    ax1.set(xlabel="nodes n", ylabel="redistribution size (MB per frame)", title="Fig. 13: size")
    ax2.set(xlabel="nodes n", ylabel="redistribution time (ms)", title="Fig. 14: time (Delta model, c = 25 MB/s)",
            yscale="log")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f"{stem}.png", dpi=110)
    print(f"wrote {stem}.csv, {stem}.md, {stem}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
