#!/usr/bin/env python3
"""Figs. 13-14 of the paper: redistribution size and time against the number of nodes.

Runs deltacast's redistribution-only mode (the paper's Sec. 5 test program: bounding rectangles
exchanged by the random interleaved region assignment, no rendering or compositing) for several
rank counts and image sizes, on the simulated Delta (scripts/delta.sh, SimGrid SMPI: the main
time) and under mpirun here (the wall time of this machine, secondary), and puts beside the
measured bytes and times the model's eq. 8 size, eqs. 9-10 times and the routed prediction of the
virtual Delta mesh, split into its terms (busiest link, busiest node channel, software cost per
message). With --compare-region PX every cell is run
again with that fixed region side, to show what the default (--region auto) changes.

Usage: scripts/fig13_14_redistribution.py [--quick] [--wire unorm8] [--compare-region 16]
                                          [--no-host] [--no-simulated] [--deltacast PATH]
                                          [--delta scripts/delta.sh] [--out results]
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


def node_channel_time_s(p: int, n: int, bytes_per_pixel: int, node_c: float) -> float:
    """Eq. 8's m spread evenly, m / n, over one node's own channel (not in the paper)."""
    return model_size_bytes(p, n, bytes_per_pixel) / n / node_c


ATTEMPTS = 3


def cell_options(args, size: int, region: str) -> list:
    extra = ["--wire", args.wire] if args.wire != "float32" else []
    return ["--redistribution-only", "--volume", "gaussian:192", "--image", f"{size}x{size}",
            "--frames", str(args.frames), "--orbit", str(90.0 / args.frames), "--region", region] + extra


def host_report(args, n: int, size: int, region: str):
    """The mpirun run's report, or None when mpirun failed ATTEMPTS times (a loaded machine can fail
    to start a few hundred ranks; the figures do not depend on the attempt, only the wall time does)."""
    for attempt in range(1, ATTEMPTS + 1):
        try:
            return dr.run_deltacast(args.deltacast, n, cell_options(args, size, region))
        except RuntimeError as e:
            print(f"  attempt {attempt} of {ATTEMPTS} at {n} ranks failed: {str(e)[:200]}", file=sys.stderr)
    return None


def run_cell(args, n: int, size: int, region: str):
    """One cell's figures: the simulated Delta's time (SMPI) and this machine's wall time, each
    when run, and the counts and routed predictions (the same in both runs: the program's own).
    None when neither run gave a report."""
    host = None if args.no_host else host_report(args, n, size, region)
    simulated, real_s = (None, float("nan"))
    if not args.no_simulated:
        simulated, real_s = dr.run_simulated(args.delta, n, cell_options(args, size, region))
    report = simulated or host
    if report is None:
        return None
    frames = report["frames"]
    red = [f["delta_redistribution"] for f in frames]

    def exchange_ms(r):
        if r is None:
            return float("nan")
        return 1e3 * dr.mean(f["phases"]["redistribute"]["wall_s"]["max"] for f in r["frames"])

    return {
        "region_px": report["region_px"],
        "regions_per_rank": report["regions_per_rank"],
        "bytes_measured": dr.mean(f["bytes_sent"] for f in frames),
        "messages": dr.mean(f["messages_sent"] for f in frames),
        "time_simulated_ms": exchange_ms(simulated),
        "time_measured_ms": exchange_ms(host),
        "time_formula_measured_m_ms": 1e3 * dr.mean(r["formula_s"] for r in red),
        "time_routed_ms": 1e3 * dr.mean(r["routed_s"] for r in red),
        "link_ms": 1e3 * dr.mean(r["link_s"] for r in red),
        "node_channel_ms": 1e3 * dr.mean(r["node_channel_s"] for r in red),
        "software_ms": 1e3 * dr.mean(r["software_s"] for r in red),
        "busiest_link_kb": dr.mean(r["busiest_link_bytes"] for r in red) / 1e3,
        "busiest_node_kb": dr.mean(r["busiest_node_channel_bytes"] for r in red) / 1e3,
        "simulated_real_s": real_s,
        "mesh": report["mesh"],
        "machine": report["machine"],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="ranks up to 64 only (a few minutes)")
    dr.add_run_arguments(ap)
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--images", default="128,256,512")
    ap.add_argument("--ranks", default=None, help="comma-separated rank counts")
    ap.add_argument("--wire", default="float32", choices=sorted(BYTES_PER_PIXEL),
                    help="pixel format on the wire (if the build supports --wire)")
    ap.add_argument("--compare-region", default=None,
                    help="also run every cell with this fixed --region side")
    args = ap.parse_args()
    args.out = dr.results_folder(args.out, args.quick)
    if args.no_simulated and args.no_host:
        ap.error("--no-simulated and --no-host leave nothing to run")

    ranks = [int(r) for r in (args.ranks or ("8,27,64" if args.quick else "8,27,64,125,216")).split(",")]
    images = [int(s) for s in args.images.split(",")]
    bpp = BYTES_PER_PIXEL[args.wire]
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    compare = []
    machine = None
    failed = []
    for size in images:
        for n in ranks:
            cell = run_cell(args, n, size, "auto")
            if cell is None:
                failed.append(f"{size}^2 at {n} ranks")
                continue
            if cell["time_measured_ms"] != cell["time_measured_ms"] and not args.no_host:
                failed.append(f"{size}^2 at {n} ranks (the wall time only)")
            machine = cell.pop("machine")
            c = machine["link_bytes_per_s"]
            node_c = machine["node_channel_bytes_per_s"]
            p = size * size
            row = {"image": size, "ranks": n, "mesh": cell.pop("mesh"),
                   "bytes_eq8": model_size_bytes(p, n, bpp),
                   "time_eq9_ms": 1e3 * model_time_s(p, n, bpp, c, 2),
                   "time_eq10_ms": 1e3 * model_time_s(p, n, bpp, c, 3),
                   "time_node_channel_eq8_ms": 1e3 * node_channel_time_s(p, n, bpp, node_c)}
            row.update(cell)
            rows.append(row)
            print(f"image {size}^2, {n} ranks: {row['bytes_measured'] / 1e6:.3f} MB, simulated "
                  f"{row['time_simulated_ms']:.2f} ms, routed {row['time_routed_ms']:.2f} ms", file=sys.stderr)
            if args.compare_region:
                other = run_cell(args, n, size, args.compare_region)
                if other is None:
                    failed.append(f"{size}^2 at {n} ranks with --region {args.compare_region}")
                    other = {k: float("nan") for k in cell}
                    other["region_px"] = int(args.compare_region)
                    other["machine"] = other["mesh"] = None
                other.pop("machine")
                other.pop("mesh")
                compare.append({"image": size, "ranks": n, **other})

    stem = args.out / ("fig13_14_redistribution" + ("" if args.wire == "float32" else f"_{args.wire}"))
    with open(f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    cores = os.cpu_count() or 1
    m = machine
    header = [
        f"machine: {dr.machine_line()}",
        f"options: --redistribution-only --volume gaussian:192 --image SxS "
        f"--frames {args.frames} --orbit {90.0 / args.frames:g} --region auto"
        + (f" --wire {args.wire}" if args.wire != "float32" else ""),
        f"pixels on the wire: {args.wire}, {bpp} bytes per pixel plus a 32-byte header per fragment",
        "regions: --region auto (at least 4 per rank, at most 16 px); 'regions/rank' = regions / n",
        "bytes measured: counted by deltacast as sent (mean over frames); eq. 8: p n^(1/3) (1 - 1/n) x bytes per pixel",
        "ms simulated: the slowest node's exchange on the simulated Delta (scripts/delta.sh -np N, SimGrid SMPI: "
        "the mesh, node channels and software costs below, each node sending one message at a time)",
        f"ms here: mpirun -np N on this machine, wall clock of the slowest rank's exchange"
        + (f" (oversubscribed: up to {max(ranks)} ranks on {cores} cores, so it says little about a real mesh)" if max(ranks) > cores else ""),
        f"Delta figures: link c = {m['link_bytes_per_s'] / 1e6:g} MB/s, node channel {m['node_channel_bytes_per_s'] / 1e6:g} MB/s "
        f"each way, {m['message_overhead_s'] * 1e6:g} us per send and {m['receive_overhead_s'] * 1e6:g} us per receive, "
        f"{m['hop_latency_s'] * 1e6:g} us per hop (sources: docs/ARCHITECTURE.md)",
        "eqs. 9/10: the paper's times for eq. 8's size; 'eq. 8 / node' = eq. 8's m / n over one node channel; "
        "'formula' = max(the paper's denominator with the measured m, busiest node channel)",
        "'routed' = max(busiest link / c, busiest node channel) + the busiest node's software cost "
        "(sends and receives) and hop latency, on the virtual near-square mesh (mesh_map); 'link', 'node', "
        "'software' are those three terms",
    ]
    cols = ["image", "ranks", "mesh", "region px", "regions/rank", "MB measured", "MB eq. 8", "over eq. 8",
            "ms simulated", "ms here", "ms eq. 9 (2D)", "ms eq. 10 (3D)", "ms eq. 8 / node", "ms formula", "ms routed",
            "ms link", "ms node", "ms software", "messages"]
    table = [[r["image"], r["ranks"], r["mesh"], r["region_px"], f"{r['regions_per_rank']:.1f}",
              f"{r['bytes_measured'] / 1e6:.3f}", f"{r['bytes_eq8'] / 1e6:.3f}",
              f"{100 * (r['bytes_measured'] / r['bytes_eq8'] - 1):+.0f} %",
              f"{r['time_simulated_ms']:.2f}", f"{r['time_measured_ms']:.2f}", f"{r['time_eq9_ms']:.2f}", f"{r['time_eq10_ms']:.2f}",
              f"{r['time_node_channel_eq8_ms']:.2f}", f"{r['time_formula_measured_m_ms']:.2f}",
              f"{r['time_routed_ms']:.2f}", f"{r['link_ms']:.2f}", f"{r['node_channel_ms']:.2f}",
              f"{r['software_ms']:.2f}", f"{r['messages']:.0f}"]
             for r in rows]

    # The paper's finding: as n grows the size grows and the (model) time falls.
    notes = []
    if failed:
        notes.append(f"- not measured: mpirun failed to start every rank {ATTEMPTS} times on this loaded "
                     f"machine for {', '.join(failed)}")
    if not args.no_simulated:
        notes.append(f"- the simulations took {sum(r['simulated_real_s'] for r in rows) / 60:.1f} min here "
                     f"({max(r['simulated_real_s'] for r in rows):.1f} s for the longest cell, {args.frames} frames)")
    for size in images:
        sub = [r for r in rows if r["image"] == size]
        grows = all(b["bytes_measured"] > a["bytes_measured"] for a, b in zip(sub, sub[1:]))
        falls = all(b["time_routed_ms"] < a["time_routed_ms"] for a, b in zip(sub, sub[1:]))
        first, last = sub[0], sub[-1]
        if not args.no_simulated:
            sim_falls = all(b["time_simulated_ms"] < a["time_simulated_ms"] for a, b in zip(sub, sub[1:]))
            ratio = [r["time_simulated_ms"] / r["time_routed_ms"] for r in sub]
            notes.append(
                f"- {size}^2: simulated Delta time falls at every step: {'yes' if sim_falls else 'no'}, "
                f"{first['time_simulated_ms']:.2f} ms at {first['ranks']} -> {last['time_simulated_ms']:.2f} ms "
                f"at {last['ranks']}; simulated / routed {min(ratio):.2f} to {max(ratio):.2f}")
        notes.append(
            f"- {size}^2: measured size grows with n: {'yes' if grows else 'no'}; routed Delta time falls "
            f"at every step: {'yes' if falls else 'no'}, {first['time_routed_ms']:.2f} ms at {first['ranks']} "
            f"-> {last['time_routed_ms']:.2f} ms at {last['ranks']} (the paper: size grows, time falls, Figs. 13-14). "
            f"Busiest node channel {first['busiest_node_kb']:.1f} -> {last['busiest_node_kb']:.1f} KB, "
            f"busiest link {first['busiest_link_kb']:.1f} -> {last['busiest_link_kb']:.1f} KB, "
            f"software {first['software_ms']:.2f} -> {last['software_ms']:.2f} ms")
        over = [100 * (r["bytes_measured"] / r["bytes_eq8"] - 1) for r in sub]
        close = [r["ranks"] for r, o in zip(sub, over) if abs(o) <= 10]
        notes.append(f"- {size}^2: measured bytes against eq. 8: {min(over):+.0f} % to {max(over):+.0f} %; "
                     f"within 10 % at n = {', '.join(map(str, close)) if close else 'none'}")
    for r in rows:
        if r["ranks"] == 216 and r["image"] == 256:
            notes.append(f"- 6^3 = 216 nodes, 256^2 image ({args.wire}, {bpp} B/px): simulated "
                         f"{r['time_simulated_ms']:.2f} ms, Delta routed "
                         f"{r['time_routed_ms']:.2f} ms, formula {r['time_formula_measured_m_ms']:.2f} ms, "
                         f"eq. 9 {r['time_eq9_ms']:.2f} ms; the paper measured under 10 ms on the Delta (Sec. 6.1)")
    if compare:
        notes += ["", f"The same cells with a fixed --region {args.compare_region} (measured the same way), "
                  "beside the default auto:", "",
                  "| image | ranks | region px (auto / fixed) | regions/rank | MB measured | over eq. 8 | messages "
                  "| ms routed | ms software |", "|---|---|---|---|---|---|---|---|---|"]
        for r, o in zip(rows, compare):
            notes.append(
                f"| {r['image']} | {r['ranks']} | {r['region_px']} / {o['region_px']} | "
                f"{r['regions_per_rank']:.1f} / {o['regions_per_rank']:.1f} | "
                f"{r['bytes_measured'] / 1e6:.3f} / {o['bytes_measured'] / 1e6:.3f} | "
                f"{100 * (r['bytes_measured'] / r['bytes_eq8'] - 1):+.0f} / {100 * (o['bytes_measured'] / r['bytes_eq8'] - 1):+.0f} % | "
                f"{r['messages']:.0f} / {o['messages']:.0f} | {r['time_routed_ms']:.2f} / {o['time_routed_ms']:.2f} | "
                f"{r['software_ms']:.2f} / {o['software_ms']:.2f} |")
        with open(f"{stem}_region{args.compare_region}.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(compare[0].keys()))
            w.writeheader()
            w.writerows(compare)
    dr.write_markdown(Path(f"{stem}.md"), "Figs. 13-14: redistribution size and time", header, cols, table, notes)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for size in images:
        sub = [r for r in rows if r["image"] == size]
        n = [r["ranks"] for r in sub]
        line, = ax1.plot(n, [r["bytes_measured"] / 1e6 for r in sub], "o-", label=f"{size}² measured")
        ax1.plot(n, [r["bytes_eq8"] / 1e6 for r in sub], "--", color=line.get_color(), label=f"{size}² eq. 8")
        if not args.no_simulated:
            line, = ax2.plot(n, [r["time_simulated_ms"] for r in sub], "o-", label=f"{size}² simulated Delta")
            ax2.plot(n, [r["time_routed_ms"] for r in sub], "s-", color=line.get_color(), alpha=0.6,
                     label=f"{size}² routed mesh")
        else:
            line, = ax2.plot(n, [r["time_routed_ms"] for r in sub], "o-", label=f"{size}² routed mesh")
        ax2.plot(n, [r["node_channel_ms"] for r in sub], "-.", color=line.get_color(), alpha=0.6,
                 label=f"{size}² busiest node channel")
        ax2.plot(n, [r["time_eq9_ms"] for r in sub], "--", color=line.get_color(), label=f"{size}² eq. 9")
        ax2.plot(n, [r["time_measured_ms"] for r in sub], ":", marker="x", color=line.get_color(),
                 label=f"{size}² measured here")
    ax1.set(xlabel="nodes n", ylabel="redistribution size (MB per frame)", title="Fig. 13: size")
    ax2.set(xlabel="nodes n", ylabel="redistribution time (ms)", title="Fig. 14: time (Delta model)",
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
